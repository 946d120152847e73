// Visual servoing needs the object's centre from the image alone within about 1 mm (DESIGN.md section
// 3, "Centring matters"): segment by differencing against the empty table rendered with the same
// seed, take the region's centroid, map it to the table, compare with the pose.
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
  RenderOptions o = testing::fast_options(8);  // default noise (4 grey levels) and blur
  const Renderer r(o);
  const Pose2D poses[] = {{0, 0, 0},           {0.02, 0, 30},       {-0.014, 0.014, 75},
                          {0.0, -0.02, -40},   {0.014, -0.014, 10}, {-0.02, 0.0, 137}};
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
      std::printf("%-8s pose (%+.3f, %+.3f, %5.0f): centroid error %.2f mm (%d px)\n", name,
                  pose.x, pose.y, pose.yaw_deg, err_mm, c.pixels);
      worst = std::max(worst, err_mm);
      EXPECT_LT(err_mm, 1.0) << name << " at " << pose.x << "," << pose.y << "," << pose.yaw_deg;
    }
  }
  std::printf("worst centroid error %.2f mm\n", worst);
}

}  // namespace
}  // namespace graspcue::render
