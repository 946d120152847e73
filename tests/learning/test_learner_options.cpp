// LearnerOptions::IsValid (ranges from visit(), kappa_min <= kappa_max) and the learner refusing
// invalid options at construction.
#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"
#include "learning/learner.h"

namespace graspcue::learning {
namespace {

std::string error_of(const LearnerOptions& o) {
  std::string error;
  if (o.IsValid(&error)) return "";
  return error;
}

TEST(LearnerOptions, DefaultsAreValid) { EXPECT_EQ(error_of(LearnerOptions{}), ""); }

TEST(LearnerOptions, RangesComeFromVisit) {
  LearnerOptions o;
  o.kmax = 0;
  EXPECT_EQ(error_of(o), "learning.kmax: 0 is below 1");
  o = {};
  o.error_threshold_deg = 200;
  EXPECT_EQ(error_of(o), "learning.error_threshold_deg: 200 is above 180");
}

TEST(LearnerOptions, KappaMinNotAboveKappaMax) {
  LearnerOptions o;
  o.kappa_min = 600;  // in its own range (<= 1e4), above kappa_max = 500
  EXPECT_EQ(error_of(o), "learning.kappa_min: 600 is above learning.kappa_max = 500");
}

TEST(LearnerOptions, LearnerRefusesInvalidOptions) {
  LearnerOptions o;
  o.kappa_min = 600;
  try {
    Learner learner(o);
    FAIL() << "constructed";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "learning.kappa_min: 600 is above learning.kappa_max = 500");
  }
  o = {};
  o.em_passes = 0;
  EXPECT_THROW(FingerModel(2, o), BadInput);
}

}  // namespace
}  // namespace graspcue::learning
