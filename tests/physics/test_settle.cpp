// The settling drop of a scene whose objects may touch (physics/settle.h): known outcomes from the
// geometry. A lone object lands where it was placed, upright; two boxes placed 1 mm into each
// other end apart, side by side; two boxes placed face to face stay; the result is a pure function
// of its input.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/object.h"
#include "physics/object_surface.h"
#include "physics/settle.h"

namespace graspcue::physics {
namespace {

struct Built {
  ObjectPtr object;
  std::shared_ptr<const ObjectSurface> surface;
};
Built built(const std::string& name) {
  Built b{make_builtin_object(name), nullptr};
  b.surface = build_object_surface(*b.object);
  return b;
}

TEST(Settle, ALoneObjectLandsUprightWhereItWasPlaced) {
  for (const std::string name : {"box", "triangle", "cylinder", "l_block", "hammer"}) {
    const Built b = built(name);
    const Pose2D placed{0.03, -0.02, 37.0};
    const SettleOutcome out = settle_on_table({{b.object.get(), b.surface.get(), placed}}, {});
    ASSERT_EQ(out.poses.size(), 1u);
    EXPECT_NEAR(out.poses[0].x, placed.x, 1e-4) << name;
    EXPECT_NEAR(out.poses[0].y, placed.y, 1e-4) << name;
    EXPECT_NEAR(out.poses[0].yaw_deg, placed.yaw_deg, 0.1) << name;
    EXPECT_LT(out.max_tilt_deg, 0.1) << name;
    EXPECT_LT(out.max_height_m, 5e-4) << name;  // resting on its base
    EXPECT_LT(out.max_speed_mps, 1e-3) << name;
  }
}

// Box 80 mm long along its x axis: centres 79 mm apart overlap by 1 mm, 80 mm apart touch.
TEST(Settle, BoxesPlacedIntoEachOtherEndSideBySideAndTouchingOnesStay) {
  const Built b = built("box");
  for (const double gap : {-0.001, 0.0}) {
    const std::vector<SettleObject> objects = {
        {b.object.get(), b.surface.get(), {0.0, 0.0, 0.0}},
        {b.object.get(), b.surface.get(), {0.08 + gap, 0.0, 0.0}}};
    const SettleOutcome out = settle_on_table(objects, {});
    const double apart = out.poses[1].x - out.poses[0].x;
    EXPECT_GT(apart, 0.08 - 3e-4) << "placed " << gap;
    EXPECT_LT(apart, 0.08 + 2e-3) << "placed " << gap;
    EXPECT_LT(out.max_tilt_deg, 0.5) << "placed " << gap;
    EXPECT_LT(out.max_speed_mps, 0.01) << "placed " << gap;
    if (gap == 0.0) {
      EXPECT_LT(out.max_shift_m, 2e-4);
    }
    const SettleOutcome again = settle_on_table(objects, {});
    EXPECT_EQ(again.poses[1].x, out.poses[1].x);
    EXPECT_EQ(again.poses[1].yaw_deg, out.poses[1].yaw_deg);
  }
}

TEST(Settle, AnObjectWithoutItsSurfaceIsRefused) {
  const Built b = built("box");
  EXPECT_THROW(settle_on_table({{b.object.get(), nullptr, {}}}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace graspcue::physics
