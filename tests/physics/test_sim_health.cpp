// The simulation's health checks (docs/physics.md, "Health checks") on states built by hand: a
// healthy resting state passes; each check fires on a state that violates it just beyond its
// bound and stays quiet just inside it; the order of the checks; the one-line description.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "physics/sim_health.h"

namespace graspcue::physics {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A box resting on the table under an open hand: centre of mass 2 cm up, nothing moving, a
// 0.1 mm contact with the table.
HealthSample resting() {
  HealthSample s;
  s.object_position = Eigen::Vector3d(0.01, -0.02, 0.02);
  for (int j = 0; j < kHandJoints; ++j) {
    // x, y, z and the radial joints are prismatic; yaw and the azimuths revolute.
    s.joints[j].prismatic = j < 3 || (j >= 5 && (j - 5) % 2 == 0);
    s.joints[j].position = s.joints[j].prismatic ? 0.05 : 1.0;
  }
  s.min_contact_distance_m = -0.0001;
  return s;
}

TEST(SimHealth, RestingStateIsHealthy) {
  const HealthIssue i = check_state(resting());
  EXPECT_EQ(i.check, HealthCheck::kNone);
  EXPECT_EQ(describe_health_issue(i, 10), "");
}

TEST(SimHealth, EveryNonFiniteComponentFires) {
  for (double bad : {kNan, kInf, -kInf}) {
    for (int k = 0; k < 3; ++k) {
      HealthSample s = resting();
      s.object_position[k] = bad;
      EXPECT_EQ(check_state(s).check, HealthCheck::kNonFinite);
      s = resting();
      s.object_velocity[k] = bad;
      const HealthIssue i = check_state(s);
      EXPECT_EQ(i.check, HealthCheck::kNonFinite);
      EXPECT_STREQ(i.quantity, "object velocity");
      s = resting();
      s.object_angular_velocity[k] = bad;
      EXPECT_EQ(check_state(s).check, HealthCheck::kNonFinite);
    }
    HealthSample s = resting();
    s.object_orientation[3] = bad;
    EXPECT_EQ(check_state(s).check, HealthCheck::kNonFinite);
    for (int j = 0; j < kHandJoints; ++j) {
      s = resting();
      s.joints[j].position = bad;
      HealthIssue i = check_state(s);
      EXPECT_EQ(i.check, HealthCheck::kNonFinite);
      EXPECT_EQ(i.joint, j);
      s = resting();
      s.joints[j].velocity = bad;
      i = check_state(s);
      EXPECT_EQ(i.check, HealthCheck::kNonFinite);
      EXPECT_STREQ(i.quantity, "joint velocity");
    }
    s = resting();
    s.min_contact_distance_m = bad;
    EXPECT_EQ(check_state(s).check, HealthCheck::kNonFinite);
  }
}

TEST(SimHealth, RunawaySpeedsFireJustBeyondTheirBounds) {
  const HealthLimits lim;
  // Speed is the norm of the velocity: (3, 4, 0) scaled to just inside / outside the bound.
  const Eigen::Vector3d dir(0.6, 0.8, 0);
  HealthSample s = resting();
  s.object_velocity = dir * lim.max_speed_mps * 0.999;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
  s.object_velocity = dir * lim.max_speed_mps * 1.001;
  HealthIssue i = check_state(s);
  EXPECT_EQ(i.check, HealthCheck::kRunaway);
  EXPECT_STREQ(i.quantity, "object speed");
  EXPECT_NEAR(i.value, lim.max_speed_mps * 1.001, 1e-9);
  EXPECT_EQ(i.bound, lim.max_speed_mps);

  s = resting();
  s.object_angular_velocity = dir * lim.max_angular_speed_radps * 0.999;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
  s.object_angular_velocity = -dir * lim.max_angular_speed_radps * 1.001;
  i = check_state(s);
  EXPECT_EQ(i.check, HealthCheck::kRunaway);
  EXPECT_STREQ(i.quantity, "object angular speed");

  // A prismatic joint is bounded by the linear bound, a revolute one by the angular bound: a
  // speed between the two passes on a revolute joint and fails on a prismatic one.
  const double between = 2 * lim.max_speed_mps;
  ASSERT_LT(between, lim.max_angular_speed_radps);
  for (int j = 0; j < kHandJoints; ++j) {
    s = resting();
    s.joints[j].velocity = -between;
    i = check_state(s);
    if (s.joints[j].prismatic) {
      EXPECT_EQ(i.check, HealthCheck::kRunaway) << j;
      EXPECT_EQ(i.joint, j);
      EXPECT_DOUBLE_EQ(i.value, between);
    } else {
      EXPECT_EQ(i.check, HealthCheck::kNone) << j;
    }
  }
}

TEST(SimHealth, DeepPenetrationFiresBeyondItsBound) {
  const HealthLimits lim;
  HealthSample s = resting();
  s.min_contact_distance_m = -0.999 * lim.max_penetration_m;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
  s.min_contact_distance_m = -1.001 * lim.max_penetration_m;
  const HealthIssue i = check_state(s);
  EXPECT_EQ(i.check, HealthCheck::kPenetration);
  EXPECT_NEAR(i.value, 1.001 * lim.max_penetration_m, 1e-12);
  // Separated contacts (positive distances) are not a penetration at all.
  s.min_contact_distance_m = 0.01;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
}

TEST(SimHealth, LeavingTheTableFiresBelowTheTopAndBeyondTheEdgesUnlessHeld) {
  const HealthLimits lim;
  HealthSample s = resting();
  s.object_position.z() = -1e-4;  // the centre of mass sank through the top
  HealthIssue i = check_state(s);
  EXPECT_EQ(i.check, HealthCheck::kLeftTable);
  EXPECT_DOUBLE_EQ(i.value, -1e-4);
  s.held = true;  // held or not, below the table is wrong
  EXPECT_EQ(check_state(s).check, HealthCheck::kLeftTable);

  for (int axis = 0; axis < 2; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      s = resting();
      s.object_position[axis] = sign * 0.999 * lim.table_half_extent_m;
      EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
      s.object_position[axis] = sign * 1.001 * lim.table_half_extent_m;
      i = check_state(s);
      EXPECT_EQ(i.check, HealthCheck::kLeftTable);
      EXPECT_NEAR(i.value, 1.001 * lim.table_half_extent_m, 1e-12);
      s.held = true;  // a held object may be carried beyond the edge
      EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
    }
  }
}

TEST(SimHealth, TheFirstFailedCheckInOrderIsReported) {
  HealthSample s = resting();
  s.object_position = Eigen::Vector3d(2, 0, -1);   // left the table
  s.min_contact_distance_m = -0.1;                 // deep
  s.object_velocity = Eigen::Vector3d(100, 0, 0);  // runaway
  EXPECT_EQ(check_state(s).check, HealthCheck::kRunaway);
  s.joints[4].velocity = kNan;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNonFinite);
  s = resting();
  s.object_position = Eigen::Vector3d(2, 0, -1);
  s.min_contact_distance_m = -0.1;
  EXPECT_EQ(check_state(s).check, HealthCheck::kPenetration);
}

TEST(SimHealth, LimitsAreHonoured) {
  HealthSample s = resting();
  s.object_velocity = Eigen::Vector3d(0, 0, 0.5);
  HealthLimits tight;
  tight.max_speed_mps = 0.4;
  EXPECT_EQ(check_state(s).check, HealthCheck::kNone);
  EXPECT_EQ(check_state(s, tight).check, HealthCheck::kRunaway);
}

TEST(SimHealth, DescriptionNamesCheckStepQuantityAndValue) {
  HealthSample s = resting();
  s.object_velocity = Eigen::Vector3d(0, 12.5, 0);
  EXPECT_EQ(describe_health_issue(check_state(s), 812),
            "runaway at step 812: object speed 12.5 m/s exceeds 5 m/s");
  s = resting();
  s.joints[7].velocity = kNan;
  EXPECT_EQ(describe_health_issue(check_state(s), 3),
            "non_finite at step 3: joint velocity 7 is nan");
  s = resting();
  s.object_position.z() = -0.25;
  EXPECT_EQ(describe_health_issue(check_state(s), 40),
            "left_table at step 40: object height above the table -0.25 m is below 0");
  s = resting();
  s.min_contact_distance_m = -0.0125;
  EXPECT_EQ(describe_health_issue(check_state(s), 41),
            "penetration at step 41: contact penetration 0.0125 m exceeds 0.01 m");
}

TEST(SimHealth, PeaksFollowTheLargestValues) {
  HealthPeaks p;
  HealthSample s = resting();
  s.object_velocity = Eigen::Vector3d(0, 0.3, 0.4);
  s.joints[5].velocity = -0.2;  // radial (prismatic)
  s.joints[3].velocity = 2.0;   // yaw (revolute)
  s.min_contact_distance_m = -0.0007;
  update_peaks(s, &p);
  s = resting();
  s.object_angular_velocity = Eigen::Vector3d(0, 0, -3);
  s.object_velocity = Eigen::Vector3d(kNan, 0, 0);  // ignored by the peaks
  update_peaks(s, &p);
  EXPECT_DOUBLE_EQ(p.object_speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(p.object_angular_speed_radps, 3.0);
  EXPECT_DOUBLE_EQ(p.joint_speed_mps, 0.2);
  EXPECT_DOUBLE_EQ(p.joint_angular_speed_radps, 2.0);
  EXPECT_DOUBLE_EQ(p.penetration_m, 0.0007);
}

}  // namespace
}  // namespace graspcue::physics
