#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/object.h"
#include "core/polygon.h"

namespace graspcue {
namespace {

double mesh_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  }
  return v;
}

TEST(Object, BuiltinsHaveDocumentedSizesVolumesAndSymmetry) {
  auto box = make_builtin_object("box");
  EXPECT_NEAR(mesh_volume(box->mesh), 0.08 * 0.05 * 0.04, 1e-12);
  EXPECT_EQ(box->symmetry_period_deg, 180.0);
  auto cube = make_builtin_object("cube");
  EXPECT_NEAR(mesh_volume(cube->mesh), 0.05 * 0.05 * 0.05, 1e-12);
  EXPECT_EQ(cube->symmetry_period_deg, 90.0);
  auto tri = make_builtin_object("triangle");
  EXPECT_NEAR(mesh_volume(tri->mesh), std::sqrt(3.0) / 4 * 0.06 * 0.06 * 0.04, 1e-12);
  EXPECT_EQ(tri->symmetry_period_deg, 120.0);
  // Side length of the triangle is 6 cm.
  EXPECT_NEAR((tri->mesh.vertices[0] - tri->mesh.vertices[1]).norm(), 0.06, 1e-12);
  auto cyl = make_builtin_object("cylinder");
  // 64-gon inscribed in the 2.5 cm circle: area (n / 2) r^2 sin(2 pi / n).
  EXPECT_NEAR(mesh_volume(cyl->mesh),
              32 * 0.025 * 0.025 * std::sin(2 * 3.14159265358979 / 64) * 0.04, 1e-15);
  EXPECT_EQ(cyl->symmetry_period_deg, 0.0);
  for (const auto& name : builtin_object_names()) {
    auto o = make_builtin_object(name);
    EXPECT_GT(mesh_volume(o->mesh), 0.0) << name << ": outward (counterclockwise) faces";
    double zmin = 1, zmax = -1;
    for (const auto& v : o->mesh.vertices) {
      zmin = std::min(zmin, v.z());
      zmax = std::max(zmax, v.z());
    }
    EXPECT_EQ(zmin, 0.0) << name;
    EXPECT_NEAR(zmax, o->height(), 1e-12) << name;
    // Painted wood throughout, except the hammer's head (four times as dense, below).
    if (name != "hammer") {
      EXPECT_NEAR(o->mass_kg, 600.0 * mesh_volume(o->mesh), 0.02 * o->mass_kg) << name;
    }
  }
}

// Every edge of a closed, consistently oriented mesh is used exactly once in each direction.
void expect_closed(const TriangleMesh& m, const std::string& name) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    if (count != 1 || back == directed.end() || back->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << name << ": edges used other than once each way";
}

double parts_area(const ObjectModel& o) {
  double a = 0;
  for (const auto& p : o.parts) a += polygon_signed_area(p.polygon);
  return a;
}

TEST(ExtrudedObject, LBlockIsTwoArmsAroundItsCentroid) {
  const auto o = make_builtin_object("l_block");
  EXPECT_EQ(o->kind, ShapeKind::kPrism);
  const double area = 2 * 8 * 3e-4 - 3 * 3e-4;  // 39 cm^2
  EXPECT_NEAR(polygon_signed_area(o->footprint), area, 1e-15);
  EXPECT_NEAR(parts_area(*o), area, 1e-15);
  EXPECT_NEAR(mesh_volume(o->mesh), area * 0.04, 1e-15);
  EXPECT_NEAR(o->mass_kg, 600 * area * 0.04, 1e-12);
  EXPECT_NEAR((o->size - Eigen::Vector3d(0.08, 0.08, 0.04)).norm(), 0.0, 1e-15);
  ASSERT_EQ(o->parts.size(), 2u);
  // Origin at the footprint's centroid: the corner lies at minus the centroid in the corner's
  // frame, (24 * 4 + 15 * 1.5) / 39 cm along each axis; just outside the inner corner (3, 3).
  const double c = (24 * 4 + 15 * 1.5) / 39 * 0.01;
  EXPECT_NEAR(polygon_centroid(o->footprint).norm(), 0.0, 1e-15);
  EXPECT_NEAR((o->footprint[0] - Eigen::Vector2d(-c, -c)).norm(), 0.0, 1e-15);
  EXPECT_GT(c, 0.03);
  EXPECT_EQ(o->symmetry_period_deg, 360.0);
  expect_closed(o->mesh, "l_block");
}

TEST(ExtrudedObject, TBlockIsABarOnAStem) {
  const auto o = make_builtin_object("t_block");
  const double area = 8 * 2.5e-4 + 6 * 2.5e-4;  // 35 cm^2
  EXPECT_NEAR(polygon_signed_area(o->footprint), area, 1e-15);
  EXPECT_NEAR(parts_area(*o), area, 1e-15);
  EXPECT_NEAR(mesh_volume(o->mesh), area * 0.04, 1e-15);
  EXPECT_NEAR(o->mass_kg, 600 * area * 0.04, 1e-12);
  EXPECT_NEAR((o->size - Eigen::Vector3d(0.08, 0.085, 0.04)).norm(), 0.0, 1e-15);
  // The stem's bottom edge lies (20 * 7.25 + 15 * 3) / 35 cm below the centroid.
  EXPECT_NEAR(o->footprint[0].y(), -(20 * 7.25 + 15 * 3) / 35 * 0.01, 1e-15);
  EXPECT_NEAR(o->footprint[0].x(), -0.0125, 1e-15);
  expect_closed(o->mesh, "t_block");
}

TEST(ExtrudedObject, HammerCentreOfMassLiesTowardsTheHead) {
  const auto o = make_builtin_object("hammer");
  ASSERT_EQ(o->parts.size(), 2u);
  const double h = 0.02;
  const double handle = 14 * 2e-4, head = 3 * 6e-4;  // areas, m^2
  const double m_handle = 600 * handle * h, m_head = 2400 * head * h;
  EXPECT_NEAR(o->mass_kg, m_handle + m_head, 1e-12);
  EXPECT_NEAR(mesh_volume(o->mesh), (handle + head) * h, 1e-15);
  // Along the handle from its free end: footprint centroid and centre of mass of the two boxes.
  const double centroid = (handle * 0.07 + head * 0.155) / (handle + head);
  const double com = (m_handle * 0.07 + m_head * 0.155) / (m_handle + m_head);
  const MassProperties mp = prism_mass_properties(o->parts, h);
  EXPECT_NEAR(mp.mass_kg, o->mass_kg, 1e-15);
  EXPECT_NEAR(mp.centre_of_mass.x(), com - centroid, 1e-12);  // 2.79 cm towards the head
  EXPECT_NEAR(mp.centre_of_mass.y(), 0.0, 1e-15);
  EXPECT_NEAR(mp.centre_of_mass.z(), h / 2, 1e-15);
  EXPECT_NEAR(o->footprint[0].x(), -centroid, 1e-15);
  EXPECT_NEAR((o->size - Eigen::Vector3d(0.17, 0.06, 0.02)).norm(), 0.0, 1e-15);
  expect_closed(o->mesh, "hammer");
}

TEST(ExtrudedObject, ArcIsAFaithfulRingSectorWithItsCentroidNearTheInnerEdge) {
  const auto o = make_builtin_object("arc");
  const double r1 = 0.04, r2 = 0.065, sweep = 100 * 3.14159265358979 / 180;
  // 20 chords of 5 degrees: the polygon's area is 20 * (r2^2 - r1^2) sin(5 deg) / 2, 0.13 %
  // below the ring sector's (r2^2 - r1^2) sweep / 2.
  const double exact = (r2 * r2 - r1 * r1) * sweep / 2;
  const double chords = 20 * (r2 * r2 - r1 * r1) * std::sin(sweep / 20) / 2;
  EXPECT_NEAR(polygon_signed_area(o->footprint), chords, 1e-15);
  EXPECT_NEAR(parts_area(*o), chords, 1e-15);
  EXPECT_NEAR(chords / exact, 1.0, 1.5e-3);
  EXPECT_NEAR(mesh_volume(o->mesh), chords * 0.02, 1e-15);
  EXPECT_EQ(o->parts.size(), 20u);
  // The sector's centroid lies 2/3 (r2^3 - r1^3) / (r2^2 - r1^2) sin(a) / a from the ring's
  // centre (a the half sweep): 4.69 cm, 6.9 mm outside the inner radius. The ring's centre is
  // at (0, -d) in the object frame: the middle of the inner edge is at (0, r1 - d).
  const double a = sweep / 2;
  const double d = 2.0 / 3 * (r2 * r2 * r2 - r1 * r1 * r1) / (r2 * r2 - r1 * r1) * std::sin(a) / a;
  // The outline runs along the outer edge (21 vertices), then back along the inner one: vertex
  // 31 is the inner edge's at 90 degrees.
  const Eigen::Vector2d inner_mid = o->footprint[31];
  EXPECT_NEAR(inner_mid.x(), 0.0, 1e-12);
  EXPECT_NEAR(inner_mid.y(), r1 - d, 5e-5);  // within the chords' error
  EXPECT_NEAR(d - r1, 0.0069, 2e-4);
  expect_closed(o->mesh, "arc");
}

TEST(ExtrudedObject, BoxInertiaIsTheClosedForm) {
  // One 8 x 5 cm part, 4 cm tall: I = m/12 (b^2 + c^2) about each axis through the centre.
  const std::vector<PrismPart> box = {
      {{{-0.04, -0.025}, {0.04, -0.025}, {0.04, 0.025}, {-0.04, 0.025}}, 600}};
  const MassProperties mp = prism_mass_properties(box, 0.04);
  const double m = 600 * 0.08 * 0.05 * 0.04;
  EXPECT_NEAR(mp.mass_kg, m, 1e-15);
  EXPECT_NEAR(mp.inertia_kg_m2(0, 0), m / 12 * (0.05 * 0.05 + 0.04 * 0.04), 1e-15);
  EXPECT_NEAR(mp.inertia_kg_m2(1, 1), m / 12 * (0.08 * 0.08 + 0.04 * 0.04), 1e-15);
  EXPECT_NEAR(mp.inertia_kg_m2(2, 2), m / 12 * (0.08 * 0.08 + 0.05 * 0.05), 1e-15);
  EXPECT_NEAR((mp.inertia_kg_m2 - Eigen::Matrix3d(mp.inertia_kg_m2.diagonal().asDiagonal())).norm(),
              0.0, 1e-15);
  // The L's products of inertia do not vanish: it is symmetric about its diagonal only.
  const auto l = make_builtin_object("l_block");
  const MassProperties ml = prism_mass_properties(l->parts, 0.04);
  EXPECT_GT(std::abs(ml.inertia_kg_m2(0, 1)), 1e-6);
  EXPECT_NEAR(ml.inertia_kg_m2(0, 0), ml.inertia_kg_m2(1, 1), 1e-15);
}

TEST(ExtrudedObject, ConfiguredPolygonIsCentredDecomposedAndValidated) {
  PolygonSpec spec;
  spec.name = "polygon0";
  // A U: 6 x 4 cm with a 2 x 2 cm notch from the top, given away from the origin.
  spec.vertices = {{0.1, 0.1},   {0.16, 0.1},  {0.16, 0.14}, {0.14, 0.14},
                   {0.14, 0.12}, {0.12, 0.12}, {0.12, 0.14}, {0.1, 0.14}};
  spec.height_m = 0.03;
  spec.density_kg_m3 = 800;
  const auto o = make_polygon_object(spec, "scene.objects[0]");
  EXPECT_EQ(o->name, "polygon0");
  EXPECT_EQ(o->kind, ShapeKind::kPrism);
  const double area = 0.06 * 0.04 - 0.02 * 0.02;
  EXPECT_NEAR(mesh_volume(o->mesh), area * 0.03, 1e-15);
  EXPECT_NEAR(o->mass_kg, 800 * area * 0.03, 1e-12);
  EXPECT_NEAR(polygon_centroid(o->footprint).norm(), 0.0, 1e-15);
  EXPECT_GE(o->parts.size(), 3u);
  for (const auto& p : o->parts) {
    EXPECT_TRUE(polygon_is_convex(p.polygon));
    EXPECT_EQ(p.density_kg_m3, 800);
  }
  EXPECT_NEAR(parts_area(*o), area, 1e-15);
  expect_closed(o->mesh, "U");
  spec.vertices = {spec.vertices.rbegin(), spec.vertices.rend()};
  try {
    make_polygon_object(spec, "scene.objects[2]");
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("scene.objects[2].polygon: is clockwise", 0), 0u)
        << e.what();
  }
}

TEST(Object, UnknownNameIsBadInputNamingTheFlag) {
  try {
    make_builtin_object("boxx", "--object");
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("--object"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("boxx"), std::string::npos);
  }
}

TEST(Object, SymmetricError) {
  EXPECT_NEAR(symmetric_error_deg(10, 185, 180), 5.0, 1e-12);
  EXPECT_NEAR(symmetric_error_deg(10, 250, 120), 0.0, 1e-12);
  EXPECT_EQ(symmetric_error_deg(10, 250, 0), 0.0);  // cylinder: every orientation is equivalent
  EXPECT_NEAR(symmetric_error_deg(10, 250, 360), 120.0, 1e-12);
}

TEST(Object, ParsePose) {
  Pose2D p = parse_pose("0.01,-0.02,30");
  EXPECT_DOUBLE_EQ(p.x, 0.01);
  EXPECT_DOUBLE_EQ(p.y, -0.02);
  EXPECT_DOUBLE_EQ(p.yaw_deg, 30);
  for (const char* bad :
       {"", "1,2", "1,2,3,4", "a,b,c", "0,0,nan", "0,0,inf", "5,0,0", "0,,0", "0.1x,0,0"}) {
    EXPECT_THROW(parse_pose(bad), BadInput) << bad;
  }
}

TEST(Object, PosePointRotatesCounterclockwise) {
  Pose2D p{0.1, 0.2, 90.0};
  Eigen::Vector3d q = pose_point(p, {0.01, 0.0, 0.03});
  EXPECT_NEAR(q.x(), 0.1, 1e-12);
  EXPECT_NEAR(q.y(), 0.21, 1e-12);
  EXPECT_NEAR(q.z(), 0.03, 1e-12);
}

}  // namespace
}  // namespace graspcue
