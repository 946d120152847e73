// Visual servoing needs the object's centre from the image alone within about 1 mm
// (docs/physics.md, "Centring"): segment by differencing against the empty table rendered with the
// same seed, take the region's centroid, map it to the table, compare with the pose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/image.h"
#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {

TEST(Centroid, DifferencingFindsTheCentreWithinOneMillimetre) {
  RenderOptions o = testing::fast_options(4);  // default noise (4 grey levels) and blur
  const Renderer r(o);
  // Centre and the rim of the experiment's pose jitter (scene.pose_jitter_m = 0.02).
  const Pose2D poses[] = {{0, 0, 0}, {0.02, 0, 30}, {-0.014, 0.014, 75}, {0.0, -0.02, -40}};
  double worst = 0;
  uint64_t trial = 0;
  for (const char* name : {"box", "triangle", "cylinder"}) {
    const auto obj = make_builtin_object(name);
    for (const auto& pose : poses) {
      ++trial;
      const ImageF img = to_grey(r.render({obj, pose}, 21, trial).rgb);
      const ImageF empty = to_grey(r.render({nullptr, pose}, 21, trial).rgb);
      // The experiment's defaults (app/lib/observation.h): 0.35 of the 99th percentile, at least 6.
      const auto c = testing::segment_by_difference(img, empty, 0.35, 6.0);
      ASSERT_GT(c.pixels, 1000) << name;
      double x, y;
      r.camera().pixel_to_table(c.col, c.row, &x, &y);
      const double err_mm = 1000.0 * std::hypot(x - pose.x, y - pose.y);
      // Nearly all of that error is perspective: the camera sees mostly the top face, whose centre
      // (at h = 0.04 m) maps to the table point pose / (1 - h) (a 4.2% push outwards, 0.83 mm at
      // 20 mm). What remains is what the shadow and noise do to the segmentation.
      const double h = obj->height();
      const double residual_mm = 1000.0 * std::hypot(x - pose.x / (1 - h), y - pose.y / (1 - h));
      std::printf(
          "%-8s pose (%+.3f, %+.3f, %5.0f): centroid error %.2f mm, beyond perspective "
          "%.2f mm (%d px)\n",
          name, pose.x, pose.y, pose.yaw_deg, err_mm, residual_mm, c.pixels);
      worst = std::max(worst, err_mm);
      EXPECT_LT(err_mm, 1.0) << name << " at " << pose.x << "," << pose.y << "," << pose.yaw_deg;
      EXPECT_LT(residual_mm, 0.3) << name << " at " << pose.x << "," << pose.y << ","
                                  << pose.yaw_deg;
    }
  }
  std::printf("worst centroid error %.2f mm\n", worst);
}

}  // namespace
}  // namespace graspcue::render
