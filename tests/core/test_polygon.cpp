// Plane polygons (core/polygon.h): area, centroid and second moments against closed forms, the
// validation of configured footprints, ear clipping and the convex decomposition.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/polygon.h"

namespace graspcue {
namespace {

Polygon2 rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// The L of the built-in l_block, in metres: two 8 x 3 cm arms from a common corner.
const Polygon2 kL = {{0, 0}, {0.08, 0}, {0.08, 0.03}, {0.03, 0.03}, {0.03, 0.08}, {0, 0.08}};

// A comb: a 10 cm spine along the bottom with four 1 x 4 cm teeth; many reflex corners.
Polygon2 comb() {
  Polygon2 p = {{0.0, 0.0}, {0.07, 0.0}};
  for (int k = 3; k >= 0; --k) {
    const double x = 0.02 * k;
    p.emplace_back(x + 0.01, 0.01);
    p.emplace_back(x + 0.01, 0.05);
    p.emplace_back(x, 0.05);
    if (k > 0) p.emplace_back(x, 0.01);
  }
  return p;
}

std::string problem(const Polygon2& p) { return polygon_problem(p); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Polygon, RectangleAreaCentroidAndSecondMomentsAreTheClosedForms) {
  const double a = 0.08, b = 0.03;
  const Polygon2 r = rect(0, 0, a, b);
  EXPECT_NEAR(polygon_signed_area(r), a * b, 1e-15);
  EXPECT_NEAR((polygon_centroid(r) - Eigen::Vector2d(a / 2, b / 2)).norm(), 0.0, 1e-15);
  const Eigen::Vector3d s = polygon_second_moments(r);
  EXPECT_NEAR(s.x(), a * a * a * b / 3, 1e-15);  // integral of x^2
  EXPECT_NEAR(s.y(), a * b * b * b / 3, 1e-15);  // integral of y^2
  EXPECT_NEAR(s.z(), a * a * b * b / 4, 1e-15);  // integral of x y
  const Polygon2 clockwise(r.rbegin(), r.rend());
  EXPECT_NEAR(polygon_signed_area(clockwise), -a * b, 1e-15);
}

TEST(Polygon, LAreaAndCentroidFromItsTwoBars) {
  // 2 * 8 * 3 - 3 * 3 = 39 cm^2; the centroid is the area-weighted mean of the 8 x 3 arm (4, 1.5)
  // and the 3 x 5 rest (1.5, 5.5), on the diagonal by symmetry.
  EXPECT_NEAR(polygon_signed_area(kL), 39e-4, 1e-15);
  const double c = (24 * 4 + 15 * 1.5) / 39 * 0.01;
  EXPECT_NEAR((polygon_centroid(kL) - Eigen::Vector2d(c, c)).norm(), 0.0, 1e-15);
  EXPECT_FALSE(polygon_is_convex(kL));
  EXPECT_TRUE(polygon_is_convex(rect(0, 0, 1, 1)));
}

TEST(Polygon, EarClippingTilesThePolygonWithCounterclockwiseTriangles) {
  for (const Polygon2& p : {kL, comb(), rect(0, 0, 0.05, 0.02)}) {
    const auto tris = triangulate_polygon(p);
    ASSERT_EQ(tris.size(), p.size() - 2);
    double area = 0;
    for (const auto& t : tris) {
      const double a = polygon_signed_area({p[t[0]], p[t[1]], p[t[2]]});
      EXPECT_GT(a, 0.0);
      area += a;
    }
    EXPECT_NEAR(area, polygon_signed_area(p), 1e-15);
  }
}

TEST(Polygon, ConvexDecompositionGivesConvexPiecesThatTileIt) {
  // The L splits into two pieces; the comb's four teeth need at least four.
  for (const auto& [p, most] : {std::pair<Polygon2, size_t>{kL, 2}, {comb(), 6}}) {
    const auto pieces = convex_decomposition(p);
    EXPECT_LE(pieces.size(), most);
    EXPECT_GE(pieces.size(), p == kL ? 2u : 4u);
    double area = 0;
    for (const auto& piece : pieces) {
      Polygon2 q;
      for (int i : piece) q.push_back(p[static_cast<size_t>(i)]);
      EXPECT_TRUE(polygon_is_convex(q));
      area += polygon_signed_area(q);
    }
    EXPECT_NEAR(area, polygon_signed_area(p), 1e-15);
  }
  const Polygon2 square = rect(0, 0, 0.05, 0.05);
  ASSERT_EQ(convex_decomposition(square).size(), 1u);
  EXPECT_EQ(convex_decomposition(square)[0].size(), 4u);
}

TEST(Polygon, CollinearVerticesAreDropped) {
  const Polygon2 p = {{0, 0}, {0.02, 0}, {0.04, 0}, {0.04, 0.03}, {0, 0.03}, {0, 0.015}};
  const Polygon2 q = drop_collinear_vertices(p);
  EXPECT_EQ(q.size(), 4u);
  EXPECT_NEAR(polygon_signed_area(q), polygon_signed_area(p), 1e-15);
}

// The hull of the L's corners and of the comb's is the polygon's bounding shape: the L's hull is
// its corners less the reflex one, the comb's its bounding rectangle; inner, repeated and collinear
// points are not corners of it.
TEST(Polygon, ConvexHullKeepsOnlyTheOuterCornersCounterclockwise) {
  const Polygon2 l_hull = convex_hull(kL);
  ASSERT_EQ(l_hull.size(), 5u);
  EXPECT_TRUE(polygon_is_convex(l_hull));
  // The L less the triangle (0.08, 0.03), (0.03, 0.03), (0.03, 0.08) cut off by the reflex corner.
  EXPECT_NEAR(polygon_signed_area(l_hull), 0.08 * 0.08 - 0.5 * 0.05 * 0.05, 1e-15);
  for (const auto& v : l_hull) EXPECT_FALSE(v.x() == 0.03 && v.y() == 0.03);
  Polygon2 points = comb();
  points.push_back({0.035, 0.02});   // inside
  points.push_back(points.front());  // repeated
  points.push_back({0.0, 0.025});    // on the left edge
  const Polygon2 comb_hull = convex_hull(points);
  ASSERT_EQ(comb_hull.size(), 4u);
  EXPECT_NEAR(polygon_signed_area(comb_hull), 0.07 * 0.05, 1e-15);
  EXPECT_EQ(convex_hull({{0.0, 0.0}, {1.0, 1.0}, {0.0, 0.0}}).size(), 2u);
}

TEST(PolygonValidation, GoodFootprintsPass) {
  EXPECT_EQ(problem(kL), "");
  EXPECT_EQ(problem(comb()), "");
  EXPECT_EQ(problem({{0, 0}, {0.06, 0}, {0, 0.06}}), "");
}

TEST(PolygonValidation, EachProblemIsNamed) {
  EXPECT_TRUE(contains(problem({{0, 0}, {0.05, 0}}), "needs at least 3 vertices, got 2"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(contains(problem({{0, 0}, {0.05, 0}, {nan, 0.05}}), "non-finite vertex 2"));
  EXPECT_TRUE(contains(problem({{0, 0}, {inf, 0}, {0, 0.05}}), "non-finite vertex 1"));
  // A bow tie: edges 0 and 2 cross.
  const std::string bow = problem({{0, 0}, {0.05, 0.05}, {0.05, 0}, {0, 0.05}});
  EXPECT_TRUE(contains(bow, "is not simple")) << bow;
  EXPECT_TRUE(contains(bow, "edge 0")) << bow;
  // A spike that doubles back along its edge.
  EXPECT_TRUE(
      contains(problem({{0, 0}, {0.05, 0}, {0.05, 0.05}, {0.05, 0.02}, {0, 0.05}}), "not simple"));
  // Touching itself at a vertex: not simple either.
  EXPECT_TRUE(
      contains(problem({{0, 0}, {0.06, 0}, {0.03, 0.03}, {0.06, 0.06}, {0, 0.06}, {0.03, 0.03}}),
               "not simple"));
  const Polygon2 cw(kL.rbegin(), kL.rend());
  EXPECT_TRUE(contains(problem(cw), "is clockwise")) << problem(cw);
  EXPECT_TRUE(contains(problem(rect(0, 0, 0.3, 0.05)), "beyond the hand's reach"))
      << problem(rect(0, 0, 0.3, 0.05));
  EXPECT_TRUE(contains(problem(rect(0, 0, 0.05, 0.002)), "wide along y"));
  EXPECT_TRUE(contains(problem({{0, 0}, {0.05, 0}, {0.05, 0.00001}, {0, 0.05}}), "only"));
  Polygon2 many;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * 3.14159265358979 * i / 300;
    many.emplace_back(0.05 * std::cos(a), 0.05 * std::sin(a));
  }
  EXPECT_TRUE(contains(problem(many), "300 vertices"));
}

TEST(PolygonValidation, SpecChecksHeightDensityAndName) {
  PolygonSpec spec;
  spec.name = "wedge";
  spec.vertices = {{0, 0}, {0.06, 0}, {0, 0.06}};
  EXPECT_EQ(polygon_spec_problem(spec), "");
  PolygonSpec s = spec;
  s.height_m = 0;
  EXPECT_EQ(polygon_spec_problem(s).rfind("height: ", 0), 0u);
  s = spec;
  s.height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(polygon_spec_problem(s).rfind("height: ", 0), 0u);
  s = spec;
  s.density_kg_m3 = -5;
  EXPECT_EQ(polygon_spec_problem(s).rfind("density: ", 0), 0u);
  s = spec;
  s.name = "a/b.obj";
  EXPECT_EQ(polygon_spec_problem(s).rfind("name: ", 0), 0u);
  s = spec;
  s.vertices.pop_back();
  EXPECT_EQ(polygon_spec_problem(s).rfind("polygon: needs at least 3", 0), 0u);
}

}  // namespace
}  // namespace graspcue
