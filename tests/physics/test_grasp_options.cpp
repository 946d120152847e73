// GraspOptions::IsValid (ranges from visit(), cross-field rules) and run_grasp refusing invalid
// options before any simulation.
#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"
#include "core/object.h"
#include "physics/grasp.h"
#include "physics/hand_sim.h"

namespace graspcue::physics {
namespace {

std::string error_of(const GraspOptions& o) {
  std::string error;
  if (o.IsValid(&error)) return "";
  return error;
}

TEST(GraspOptions, DefaultsAreValid) { EXPECT_EQ(error_of(GraspOptions{}), ""); }

TEST(GraspOptions, RangesComeFromVisit) {
  GraspOptions o;
  o.max_probes = 0;
  EXPECT_EQ(error_of(o), "grasp.max_probes: 0 is below 1");
  o = {};
  o.lift_m = 0.6;
  EXPECT_EQ(error_of(o), "grasp.lift_m: 0.6 is above 0.5");
  o = {};
  o.time_step_s = 0.01;  // above the largest allowed step of 1/480 s
  EXPECT_EQ(error_of(o).rfind("grasp.time_step_s: 0.01 is above 0.00208333", 0), 0u) << error_of(o);
}

TEST(GraspOptions, CrossFieldRules) {
  GraspOptions o;
  o.min_step_m = 0.02;  // in its own range (<= 0.05), above max_step_m = 0.01
  EXPECT_EQ(error_of(o), "grasp.min_step_m: 0.02 is above grasp.max_step_m = 0.01");
  o.max_step_m = 0.02;  // equal is fine
  EXPECT_EQ(error_of(o), "");
  o = {};
  o.approach_speed_mps = 0.2;
  EXPECT_EQ(error_of(o), "grasp.approach_speed_mps: 0.2 is above grasp.close_speed_mps = 0.15");
}

// The hand's configured set-up: the opening within the hand's reach and outside the fingertip,
// the fingertip capsule above the table.
TEST(GraspOptions, OpeningAndFingertipHeight) {
  GraspOptions o;
  o.open_radius_m = kHandReachM + 0.01;
  EXPECT_EQ(error_of(o), "grasp.open_radius_m: 0.16 is above 0.15");
  o = {};
  o.open_radius_m = kHandReachM;  // the widest the hand opens
  EXPECT_EQ(error_of(o), "");
  o.open_radius_m = 0.02;
  o.fingertip_radius_m = 0.025;  // both in range, but the tip would start inside the palm axis
  EXPECT_EQ(error_of(o),
            "grasp.open_radius_m: 0.02 does not exceed grasp.fingertip_radius_m = 0.025");
  o = {};
  o.tip_height_m = 0.01;  // the capsule (1 cm half segment + 5 mm radius) would reach below z = 0
  EXPECT_EQ(error_of(o),
            "grasp.tip_height_m: 0.01 puts the fingertips into the table (at least "
            "grasp.fingertip_length_m / 2 + grasp.fingertip_radius_m = 0.015)");
  o.tip_height_m = 0.015;  // just clear
  EXPECT_EQ(error_of(o), "");
  o.tip_height_m = 0.6;
  EXPECT_EQ(error_of(o), "grasp.tip_height_m: 0.6 is above 0.5");
  // The palm's underside: the tips' height + the finger length - the palm's 5 mm half thickness.
  EXPECT_NEAR(palm_underside_m(GraspOptions{}), 0.02 + 0.06 - 0.005, 1e-12);
}

TEST(GraspOptions, RunGraspRefusesInvalidOptions) {
  GraspRequest req;
  req.object = make_builtin_object("box");
  req.fingers = 2;
  GraspOptions o;
  o.min_step_m = 0.02;
  try {
    run_grasp(req, o);
    FAIL() << "ran";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "grasp.min_step_m: 0.02 is above grasp.max_step_m = 0.01");
  }
  o = {};
  o.solver_iterations = 0;
  EXPECT_THROW(run_grasp(req, o), BadInput);
  EXPECT_THROW(run_grasp_profiled(req, o, nullptr), BadInput);
}

}  // namespace
}  // namespace graspcue::physics
