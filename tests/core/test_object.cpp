#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/object.h"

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
    EXPECT_NEAR(o->mass_kg, 600.0 * mesh_volume(o->mesh), 0.02 * o->mass_kg) << name;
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
