// The score stage (docs/evaluation.md): a prediction is scored against the oracle's best
// orientations, never against where the controller happened to stop.
#include <gtest/gtest.h>

#include "app/trial/score.h"
#include "core/object.h"
#include "physics/object_surface.h"

namespace graspcue::trial {
namespace {

TrialScene scene_of(const char* object, const Pose2D& pose) {
  TrialScene s;
  s.object = make_builtin_object(object);
  s.pose = pose;
  s.surface = physics::build_object_surface(*s.object);
  return s;
}

TEST(Score, APredictionTwoDegreesOffScoresTwoDegreesNotTheControllersCorrection) {
  // The case: box at yaw 10, start 12; the controller stops at 12.2 (mu0 below target
  // after one probe), so start-to-final says 0.2 degrees. The oracle's optimum is 10.
  const TrialScene scene = scene_of("box", {0.01, 0.0, 10.0});
  Observation obs;
  obs.hand_center_xy = Eigen::Vector2d(0.0105, 0.0004);
  Decision d;
  d.fingers = 2;
  d.start_deg = 12.0;
  physics::GraspResult g;
  g.final_orientation_deg = 12.2;
  const Score s = score_prediction(scene, obs, d, g, physics::GraspOptions{}, 15.0);
  ASSERT_TRUE(s.error_deg.has_value());
  EXPECT_NEAR(*s.error_deg, 2.0, 0.02);
  EXPECT_EQ(s.correct, std::optional<bool>(true));
  ASSERT_TRUE(s.correction_deg.has_value());
  EXPECT_NEAR(*s.correction_deg, 0.2, 1e-9);
  EXPECT_EQ(s.optima, 4);
  // 20 degrees off is beyond t_e = 15 whatever the controller did.
  d.start_deg = 120.0;
  g.final_orientation_deg = 100.0;
  const Score far = score_prediction(scene, obs, d, g, physics::GraspOptions{}, 15.0);
  EXPECT_NEAR(*far.error_deg, 20.0, 0.02);
  EXPECT_EQ(far.correct, std::optional<bool>(false));
}

TEST(Score, ACylinderHasNothingToPredict) {
  const TrialScene scene = scene_of("cylinder", {0.0, 0.01, 0.0});
  Observation obs;
  obs.hand_center_xy = Eigen::Vector2d(0.0003, 0.0102);
  Decision d;
  d.fingers = 2;
  d.start_deg = 77.0;
  physics::GraspResult g;
  g.final_orientation_deg = 80.0;
  const Score s = score_prediction(scene, obs, d, g, physics::GraspOptions{}, 15.0);
  EXPECT_TRUE(s.all_optimal);
  EXPECT_FALSE(s.error_deg.has_value());
  EXPECT_FALSE(s.correct.has_value());
  EXPECT_FALSE(s.correction_deg.has_value());
}

}  // namespace
}  // namespace graspcue::trial
