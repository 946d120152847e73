// The footprint planes of an object's BVH (render/embree_scene.h): which planes each built-in
// gets, that every vertex lies within each plane by at least its margin while some vertex touches
// it (so the planes hold the mesh, and tightly), that no ray Embree finds a hit on is turned away
// by them, and that rays leaving the triangle's slanted sides outwards are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "core/object.h"
#include "render/embree_scene.h"

namespace graspcue::render::detail {
namespace {

// Each plane's largest n . v over the vertices lies kFootprintMarginM below its c (within the
// float rounding of c and n).
void expect_tight(const ObjectModel& object, const FootprintPlanes& planes) {
  for (int k = 0; k < planes.count; ++k) {
    EXPECT_NEAR(std::hypot(planes.nx[k], planes.ny[k]), 1.0, 1e-6) << object.name;
    double support = -std::numeric_limits<double>::infinity();
    for (const auto& v : object.mesh.vertices) {
      support =
          std::max(support, planes.nx[k] * static_cast<double>(static_cast<float>(v.x())) +
                                planes.ny[k] * static_cast<double>(static_cast<float>(v.y())));
    }
    EXPECT_GE(planes.c[k] - support, kFootprintMarginM) << object.name << " plane " << k;
    EXPECT_LT(planes.c[k] - support, kFootprintMarginM + 1e-8) << object.name << " plane " << k;
  }
}

TEST(FootprintPlanes, TheBoxNeedsNoneBeyondItsBoundingBox) {
  for (const char* name : {"box", "cube"}) {
    const ObjectPtr object = make_builtin_object(name);
    EXPECT_EQ(footprint_planes(object->mesh).count, 0) << name;
  }
}

// The equilateral triangle (a vertex on +x): its edges' outward normals point at 60, 180 and 300
// degrees; the one at 180 is a side of the box, so two planes remain, r / 2 from the centroid.
TEST(FootprintPlanes, TheTriangleGetsItsTwoSlantedEdges) {
  const ObjectPtr object = make_builtin_object("triangle");
  const FootprintPlanes planes = footprint_planes(object->mesh);
  ASSERT_EQ(planes.count, 2);
  const double r = 0.06 / std::sqrt(3.0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(planes.nx[k], 0.5, 1e-6);
    EXPECT_NEAR(std::abs(planes.ny[k]), std::sqrt(3.0) / 2.0, 1e-6);
    EXPECT_NEAR(planes.c[k], r / 2.0 + kFootprintMarginM, 1e-7);
  }
  EXPECT_LT(planes.ny[0] * planes.ny[1], 0.0f);
  expect_tight(*object, planes);
}

// The 64-gon's hull has more than eight edges: the four diagonal cuts, each touching the vertex at
// 45 degrees (and its mirror images), at the circumradius.
TEST(FootprintPlanes, TheCylinderGetsTheOctagonsDiagonals) {
  const ObjectPtr object = make_builtin_object("cylinder");
  const FootprintPlanes planes = footprint_planes(object->mesh);
  ASSERT_EQ(planes.count, 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(std::abs(planes.nx[k]), std::sqrt(0.5), 1e-7);
    EXPECT_NEAR(std::abs(planes.ny[k]), std::sqrt(0.5), 1e-7);
    EXPECT_NEAR(planes.c[k], 0.025 + kFootprintMarginM, 1e-7);
  }
  expect_tight(*object, planes);
}

// The L's hull has five edges, one of them the diagonal across its inner corner.
TEST(FootprintPlanes, TheLGetsTheDiagonalAcrossItsInnerCorner) {
  const ObjectPtr object = make_builtin_object("l_block");
  const FootprintPlanes planes = footprint_planes(object->mesh);
  ASSERT_EQ(planes.count, 1);
  EXPECT_NEAR(planes.nx[0], std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(planes.ny[0], std::sqrt(0.5), 1e-6);
  expect_tight(*object, planes);
}

// Rays aimed at points of the mesh: on its triangles, at its vertices and on its edges, from
// everywhere around it (above, level with it, grazing). Every ray Embree hits passes the planes,
// its hit inside the clipped interval.
TEST(FootprintPlanes, NoRayThatHitsTheMeshIsTurnedAway) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (const std::string& name : builtin_object_names()) {
    const ObjectPtr object = make_builtin_object(name);
    const TriangleMesh& mesh = object->mesh;
    const ObjectBvh bvh(mesh);
    const FootprintPlanes& planes = bvh.footprint();
    int hits = 0;
    for (int i = 0; i < 20000; ++i) {
      const auto& tri = mesh.triangles[rng() % mesh.triangles.size()];
      float a = u(rng), b = u(rng);
      if (i % 4 == 1) a = b = 0.0f;  // a vertex
      if (i % 4 == 2) b = 0.0f;      // an edge
      if (a + b > 1.0f) {
        a = 1.0f - a;
        b = 1.0f - b;
      }
      const Eigen::Vector3d target = (1.0 - a - b) * mesh.vertices[tri[0]] +
                                     a * mesh.vertices[tri[1]] + b * mesh.vertices[tri[2]];
      // Origins on a sphere of 0.3 m about the object, from straight above to level with the table.
      const float az = 6.2831853f * u(rng), el = 1.5707963f * u(rng);
      const float o[3] = {0.3f * std::cos(el) * std::cos(az), 0.3f * std::cos(el) * std::sin(az),
                          0.3f * std::sin(el) + 0.02f};
      float d[3] = {static_cast<float>(target.x()) - o[0], static_cast<float>(target.y()) - o[1],
                    static_cast<float>(target.z()) - o[2]};
      const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (float& c : d) c /= len;
      RayHit hit;
      if (!bvh.intersect(o, d, 0.0f, std::numeric_limits<float>::infinity(), &hit)) continue;
      ++hits;
      float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
      ASSERT_TRUE(planes.clip(o, d, &t0, &t1)) << name << " ray " << i;
      EXPECT_LE(t0, hit.t) << name << " ray " << i;
      EXPECT_GE(t1, hit.t) << name << " ray " << i;
    }
    EXPECT_GT(hits, 15000) << name;
  }
}

// A ray leaving one of the triangle's slanted sides outwards starts 10 um above it (the tracer's
// offset), beyond the planes' margin: whatever its direction into the half-space outside, the
// planes turn it away before Embree.
TEST(FootprintPlanes, RaysLeavingTheTrianglesSlantedSidesAreTurnedAway) {
  const ObjectPtr object = make_builtin_object("triangle");
  const ObjectBvh bvh(object->mesh);
  const FootprintPlanes& planes = bvh.footprint();
  ASSERT_EQ(planes.count, 2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const double r = 0.06 / std::sqrt(3.0);
  for (int k = 0; k < 2; ++k) {
    const float n[2] = {planes.nx[k], planes.ny[k]};
    // The side's end points: the vertex on +x and the vertex on the same side of the x axis.
    const Eigen::Vector2d p0(r, 0.0), p1(-r / 2, n[1] > 0 ? 0.03 : -0.03);
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector2d s = p0 + u(rng) * (p1 - p0);
      const float o[3] = {static_cast<float>(s.x()) + 1e-5f * n[0],
                          static_cast<float>(s.y()) + 1e-5f * n[1], 0.04f * u(rng)};
      // Any direction with a positive component along the outward normal.
      float d[3] = {2.0f * u(rng) - 1.0f, 2.0f * u(rng) - 1.0f, 2.0f * u(rng) - 1.0f};
      const float along = d[0] * n[0] + d[1] * n[1];
      if (along <= 0.01f) continue;
      float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
      EXPECT_FALSE(planes.clip(o, d, &t0, &t1)) << "side " << k << " ray " << i;
    }
  }
}

}  // namespace
}  // namespace graspcue::render::detail
