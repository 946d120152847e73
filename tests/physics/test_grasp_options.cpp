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
