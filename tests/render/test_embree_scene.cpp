// The footprint planes of an object's BVH (render/embree_scene.h): which planes each built-in
// gets, and that every vertex lies within each plane by at least its margin while some vertex
// touches it (so the planes hold the mesh, and tightly).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

}  // namespace
}  // namespace graspcue::render::detail
