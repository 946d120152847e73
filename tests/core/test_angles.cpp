#include <gtest/gtest.h>

#include "core/angles.h"

namespace graspcue {
namespace {

TEST(Angles, WrapToPeriod) {
  EXPECT_DOUBLE_EQ(wrap_deg(370.0), 10.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-10.0), 350.0);
  EXPECT_DOUBLE_EQ(wrap_deg(360.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-720.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_deg(190.0, 180.0), 10.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-1e-18), 0.0);  // never returns the period itself
  EXPECT_LT(wrap_deg(-1e-14), 360.0);
}

TEST(Angles, SignedWrapAndDifferences) {
  EXPECT_DOUBLE_EQ(wrap_signed_deg(190.0), -170.0);
  EXPECT_DOUBLE_EQ(wrap_signed_deg(-190.0), 170.0);
  EXPECT_DOUBLE_EQ(diff_deg(10.0, 350.0), 20.0);
  EXPECT_DOUBLE_EQ(diff_deg(350.0, 10.0), -20.0);
  EXPECT_DOUBLE_EQ(dist_deg(10.0, 350.0), 20.0);
  EXPECT_DOUBLE_EQ(dist_deg(0.0, 180.0), 180.0);
  // Modulo a symmetry period: a box (180) turned by 179 degrees is 1 degree away.
  EXPECT_NEAR(dist_deg(0.0, 179.0, 180.0), 1.0, 1e-12);
  EXPECT_NEAR(dist_deg(5.0, 125.0, 120.0), 0.0, 1e-12);
  EXPECT_NEAR(dist_deg(0.0, 45.0, 90.0), 45.0, 1e-12);
}

TEST(Angles, RadiansRoundTrip) {
  EXPECT_NEAR(rad_to_deg(deg_to_rad(123.4)), 123.4, 1e-12);
  EXPECT_NEAR(wrap_rad(-kPi / 2), 1.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_signed_rad(1.5 * kPi), -kPi / 2, 1e-12);
}

}  // namespace
}  // namespace graspcue
