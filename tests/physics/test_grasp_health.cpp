// Health checks inside real grasps (docs/physics.md, "Health checks"): normal grasps of box,
// triangle and cylinder at several seeds pass every check with a wide margin; a fault injected
// through the test hook (a non-finite or runaway velocity, a teleport into or off the table) makes
// exactly the matching check fire right after the step the fault began, and such a grasp is never
// scored (stable false, mu0 empty) although the same grasp without the fault is. Also the explicit
// object surface: a prebuilt one gives the same result as one built for the call, and one built
// from another object is rejected.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/object.h"
#include "physics/grasp.h"

namespace graspcue::physics {
namespace {

GraspRequest request(const std::string& name, int fingers, double orientation_deg,
                     uint64_t seed = 1) {
  GraspRequest req;
  req.object = make_builtin_object(name);
  req.fingers = fingers;
  req.initial_orientation_deg = orientation_deg;
  req.seed = seed;
  return req;
}

TEST(GraspHealth, NormalGraspsPassEveryCheckWithAWideMargin) {
  const HealthLimits limits;
  HealthPeaks worst;
  for (const char* name : {"box", "triangle", "cylinder"}) {
    for (int fingers : {2, 3}) {
      for (uint64_t seed : {1u, 2u, 3u}) {
        const GraspResult r = run_grasp(request(name, fingers, 17.0 + 40.0 * seed, seed), {});
        SCOPED_TRACE(std::string(name) + "/" + std::to_string(fingers) + " seed " +
                     std::to_string(seed));
        EXPECT_EQ(r.health_check, HealthCheck::kNone);
        EXPECT_EQ(r.health_warning, "");
        EXPECT_EQ(r.health_step, -1);
        EXPECT_GT(r.sim_steps, 100);
        const HealthPeaks& p = r.health_peaks;
        // The peaks were really measured: the fingers closed and the arm lifted the object (the
        // lift's minimum-jerk peak is 1.875 x 5 cm / 0.25 s = 0.375 m/s), a probe after the
        // first swings a finger round (up to grasp.azimuth_speed_dps = 6.3 rad/s).
        EXPECT_GT(p.joint_speed_mps, 0.3);
        if (r.stable) {
          EXPECT_GT(p.object_speed_mps, 0.3);
        }
        if (r.probes > 1) {
          EXPECT_GT(p.joint_angular_speed_radps, 1.0);
        }
        worst.object_speed_mps = std::max(worst.object_speed_mps, p.object_speed_mps);
        worst.object_angular_speed_radps =
            std::max(worst.object_angular_speed_radps, p.object_angular_speed_radps);
        worst.joint_speed_mps = std::max(worst.joint_speed_mps, p.joint_speed_mps);
        worst.joint_angular_speed_radps =
            std::max(worst.joint_angular_speed_radps, p.joint_angular_speed_radps);
        worst.penetration_m = std::max(worst.penetration_m, p.penetration_m);
      }
    }
  }
  std::printf("peaks: object %.4f m/s %.4f rad/s, joints %.4f m/s %.4f rad/s, penetration %.6f m\n",
              worst.object_speed_mps, worst.object_angular_speed_radps, worst.joint_speed_mps,
              worst.joint_angular_speed_radps, worst.penetration_m);
  // Every bound lies at least 5x beyond what these grasps produce.
  EXPECT_LT(worst.object_speed_mps, limits.max_speed_mps / 5);
  EXPECT_LT(worst.joint_speed_mps, limits.max_speed_mps / 5);
  EXPECT_LT(worst.object_angular_speed_radps, limits.max_angular_speed_radps / 5);
  EXPECT_LT(worst.joint_angular_speed_radps, limits.max_angular_speed_radps / 5);
  EXPECT_LT(worst.penetration_m, limits.max_penetration_m / 5);
}

// The fault comes during the first closing (the fingers are still open), before any contact.
constexpr int64_t kFaultStep = 40;

GraspResult with_fault(const SimFault& fault, const std::string& name = "box") {
  GraspRequest req = request(name, 2, 0.0);  // a converged start: 1-2 probes, stable
  req.fault = fault;
  req.fault->at_step = kFaultStep;
  return run_grasp(req, {});
}

void expect_not_scored(const GraspResult& r, HealthCheck check, const std::string& prefix) {
  EXPECT_EQ(r.health_check, check);
  EXPECT_EQ(r.health_step, kFaultStep + 1);  // checked right after the step the fault began
  EXPECT_EQ(r.health_warning.rfind(prefix, 0), 0u) << r.health_warning;
  EXPECT_FALSE(r.stable);
  EXPECT_FALSE(r.mu0.has_value());
}

TEST(GraspHealth, ExtrudedBuiltinsGraspWithoutWarnings) {
  for (const char* name : {"l_block", "t_block", "hammer", "arc"}) {
    GraspOptions options;
    // The hammer reaches 10.4 cm from its footprint's centroid, where the hand is centred.
    if (std::string(name) == "hammer") options.open_radius_m = 0.12;
    for (const auto& [fingers, start] : {std::pair<int, double>{2, 17.0}, {3, 61.0}}) {
      const GraspResult r = run_grasp(request(name, fingers, start), options);
      SCOPED_TRACE(std::string(name) + "/" + std::to_string(fingers));
      EXPECT_EQ(r.health_warning, "");
      EXPECT_EQ(r.health_check, HealthCheck::kNone);
      EXPECT_GE(r.probes, 1);
      EXPECT_GT(r.sim_steps, 100);
    }
  }
}

TEST(GraspHealth, WithoutAFaultTheSameGraspIsScored) {
  const GraspResult r = run_grasp(request("box", 2, 0.0), {});
  EXPECT_EQ(r.health_check, HealthCheck::kNone);
  EXPECT_TRUE(r.stable);
  ASSERT_TRUE(r.mu0.has_value());
  EXPECT_LT(*r.mu0, 0.1);
  // A fault scheduled after the trial's last step changes nothing.
  GraspRequest late = request("box", 2, 0.0);
  late.fault = SimFault{};
  late.fault->at_step = r.sim_steps + 10;
  late.fault->object_velocity = Eigen::Vector3d(100, 0, 0);
  const GraspResult same = run_grasp(late, {});
  EXPECT_EQ(same.sim_steps, r.sim_steps);
  EXPECT_EQ(same.final_orientation_deg, r.final_orientation_deg);
  EXPECT_EQ(same.mu0, r.mu0);
  EXPECT_EQ(same.health_check, HealthCheck::kNone);
}

TEST(GraspHealth, NonFiniteVelocityStopsTheGraspAtOnce) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    SimFault f;
    f.object_velocity = Eigen::Vector3d(0, bad, 0);
    const GraspResult r = with_fault(f);
    expect_not_scored(r, HealthCheck::kNonFinite, "non_finite at step 41: object ");
    EXPECT_EQ(r.sim_steps, kFaultStep + 1);  // stopped early
    EXPECT_EQ(r.probes, 0);                  // the first probe never finished
  }
  SimFault spin;
  spin.object_angular_velocity = Eigen::Vector3d(0, 0, std::numeric_limits<double>::quiet_NaN());
  expect_not_scored(with_fault(spin), HealthCheck::kNonFinite, "non_finite at step 41: object ");
}

TEST(GraspHealth, RunawayVelocityIsReported) {
  SimFault f;
  f.object_velocity = Eigen::Vector3d(20, 0, 0);
  const GraspResult r = with_fault(f);
  expect_not_scored(r, HealthCheck::kRunaway, "runaway at step 41: object speed ");
  EXPECT_GT(r.sim_steps, kFaultStep + 1);  // reported, the (finite) trial went on
  SimFault spin;
  spin.object_angular_velocity = Eigen::Vector3d(0, 0, 500);
  expect_not_scored(with_fault(spin, "cylinder"), HealthCheck::kRunaway,
                    "runaway at step 41: object angular speed ");
}

TEST(GraspHealth, TeleportIntoTheTableIsADeepPenetration) {
  // The box's centre of mass is 2 cm up: 1.5 cm down is deep inside the table (the bound is
  // 1 cm), still above its top.
  SimFault f;
  f.object_translation = Eigen::Vector3d(0, 0, -0.015);
  const GraspResult r = with_fault(f);
  expect_not_scored(r, HealthCheck::kPenetration, "penetration at step 41: contact penetration ");
}

TEST(GraspHealth, TeleportOffTheTableOrThroughItLeavesTheTable) {
  SimFault off;
  off.object_translation = Eigen::Vector3d(0, -0.6, 0);  // beyond the edge at y = -0.5
  expect_not_scored(with_fault(off), HealthCheck::kLeftTable, "left_table at step 41: object ");
  SimFault through;
  through.object_translation = Eigen::Vector3d(0, 0, -0.2);  // below the table's slab
  expect_not_scored(with_fault(through), HealthCheck::kLeftTable,
                    "left_table at step 41: object height above the table ");
}

TEST(ObjectSurfaceRequest, PrebuiltSurfaceGivesTheSameResultAndMustMatchTheObject) {
  GraspRequest req = request("triangle", 3, 41.0);
  const GraspResult built_here = run_grasp(req, {});
  req.surface = build_object_surface(*req.object);
  const GraspResult prebuilt = run_grasp(req, {});
  EXPECT_EQ(prebuilt.sim_steps, built_here.sim_steps);
  EXPECT_EQ(prebuilt.probes, built_here.probes);
  EXPECT_EQ(prebuilt.final_orientation_deg, built_here.final_orientation_deg);
  EXPECT_EQ(prebuilt.mu0, built_here.mu0);
  ASSERT_EQ(prebuilt.contacts.size(), built_here.contacts.size());
  for (size_t i = 0; i < prebuilt.contacts.size(); ++i) {
    EXPECT_EQ(prebuilt.contacts[i].position, built_here.contacts[i].position);
  }
  req.surface = build_object_surface(*make_builtin_object("box"));
  EXPECT_THROW(run_grasp(req, {}), std::invalid_argument);
}

}  // namespace
}  // namespace graspcue::physics
