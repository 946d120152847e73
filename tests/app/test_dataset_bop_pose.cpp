// The BOP pieces of app/lib/dataset_bop.cpp with known answers: the model frame of the built-ins,
// cam_R_m2c / cam_t_m2c for hand-computed poses under the straight-down and a tilted camera, and
// cam_K.
#include <gtest/gtest.h>

#include <cmath>

#include "app/lib/dataset.h"
#include "core/object.h"
#include "render/renderer.h"

namespace graspcue::app {
namespace {

TEST(BopPose, ModelOriginIsTheBoundingBoxCentre) {
  // Box 80 x 50 x 40 mm centred on its axis: the origin moves up by half its height.
  const Eigen::Vector3d box = bop_model_origin(*make_builtin_object("box"));
  EXPECT_NEAR(box.x(), 0.0, 1e-12);
  EXPECT_NEAR(box.y(), 0.0, 1e-12);
  EXPECT_NEAR(box.z(), 0.02, 1e-12);
  // Triangle, 60 mm sides, centroid at the origin and a vertex on +x (circumradius r): x spans
  // [-r/2, r], so the box centre is at r/4.
  const double r = 0.06 / std::sqrt(3.0);
  const Eigen::Vector3d tri = bop_model_origin(*make_builtin_object("triangle"));
  EXPECT_NEAR(tri.x(), r / 4, 1e-12);
  EXPECT_NEAR(tri.y(), 0.0, 1e-12);
}

TEST(BopPose, StraightDownCameraByHand) {
  const render::RenderOptions o;  // 1 m up, f = 1000 px, principal point (160, 120)
  const render::Camera cam(o);
  // Yaw 90: model x -> world y -> camera -y (image up); model y -> world -x -> camera -x;
  // model z -> world up -> camera -z.
  const BopPose p = bop_model_to_camera(cam, *make_builtin_object("box"), {0.01, 0.02, 90.0});
  const double expected_r[9] = {0, -1, 0, -1, 0, 0, 0, 0, -1};
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(p.r[k], expected_r[k], 1e-12) << k;
  // The model origin, 20 mm above (0.01, 0.02): camera (10, -20, 980) mm.
  EXPECT_NEAR(p.t_mm[0], 10.0, 1e-9);
  EXPECT_NEAR(p.t_mm[1], -20.0, 1e-9);
  EXPECT_NEAR(p.t_mm[2], 980.0, 1e-9);
  // The triangle's origin sits r/4 along the model x axis, turned to world +y by the yaw.
  const double r = 60.0 / std::sqrt(3.0);
  const BopPose q = bop_model_to_camera(cam, *make_builtin_object("triangle"), {0.01, 0.02, 90.0});
  EXPECT_NEAR(q.t_mm[0], 10.0, 1e-9);
  EXPECT_NEAR(q.t_mm[1], -(20.0 + r / 4), 1e-9);
  const auto k = camera_matrix(cam);
  EXPECT_EQ(k, (std::array<double, 9>{1000, 0, 160, 0, 1000, 120, 0, 0, 1}));
}

TEST(BopPose, TiltedCameraByHand) {
  // Tilt 30, yaw 0: the camera sits at (0, -sin 30, cos 30) m looking at the origin; a box at
  // the origin (yaw 0) has its model origin at world (0, 0, 0.02): along the axis it is
  // 1000 - 20 cos 30 mm away, and 20 sin 30 mm towards image up (camera -y).
  const render::RenderOptions o;
  const render::Camera cam = render::Camera::looking_at_table(o, 30.0, 0.0);
  const BopPose p = bop_model_to_camera(cam, *make_builtin_object("box"), {0.0, 0.0, 0.0});
  const double c = std::cos(30.0 * M_PI / 180), s = std::sin(30.0 * M_PI / 180);
  EXPECT_NEAR(p.t_mm[0], 0.0, 1e-9);
  EXPECT_NEAR(p.t_mm[1], -20.0 * s, 1e-9);
  EXPECT_NEAR(p.t_mm[2], 1000.0 - 20.0 * c, 1e-9);
  // Model z (world up) in the camera: (0, -s, -c); model x (world x) = image right.
  EXPECT_NEAR(p.r[2], 0.0, 1e-12);
  EXPECT_NEAR(p.r[5], -s, 1e-12);
  EXPECT_NEAR(p.r[8], -c, 1e-12);
  EXPECT_NEAR(p.r[0], 1.0, 1e-12);
}

}  // namespace
}  // namespace graspcue::app
