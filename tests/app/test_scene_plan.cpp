// The scene plan's test outliers and the training streams of the learning-curve keys
// (app/lib/scene_plan.h, app/lib/run_plan.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/lib/run_plan.h"
#include "app/lib/scene_plan.h"
#include "core/angles.h"

namespace graspcue::app {
namespace {

ExperimentConfig boxes(int per_fold) {
  ExperimentConfig c;
  c.scene.objects = {"box"};
  c.scene.trials_per_object = per_fold;
  return c;
}

TEST(ScenePlan, TestOutliersAreTheConfiguredShareTurnedTwentyToFortyDegrees) {
  ExperimentConfig c = boxes(2000);
  const std::vector<Scene> plain = plan_scenes(c);
  c.crossval.test_outliers = 0.2;
  const std::vector<Scene> turned = plan_scenes(c);
  ASSERT_EQ(plain.size(), turned.size());
  int outliers = 0, negative = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    // The outliers change nothing else: the same objects and imaged poses.
    EXPECT_EQ(plain[i].object_index, turned[i].object_index);
    EXPECT_EQ(plain[i].pose.yaw_deg, turned[i].pose.yaw_deg);
    EXPECT_EQ(plain[i].test_turn_deg, 0.0);
    const double turn = turned[i].test_turn_deg;
    if (turn == 0) {
      EXPECT_EQ(test_pose(turned[i]).yaw_deg, turned[i].pose.yaw_deg);
      continue;
    }
    ++outliers;
    negative += turn < 0;
    EXPECT_GE(std::fabs(turn), 20.0);
    EXPECT_LE(std::fabs(turn), 40.0);
    EXPECT_NEAR(dist_deg(test_pose(turned[i]).yaw_deg, turned[i].pose.yaw_deg), std::fabs(turn),
                1e-9);
    EXPECT_EQ(test_pose(turned[i]).x, turned[i].pose.x);
  }
  // 4000 Bernoulli(0.2) draws: sd 25 around 800; half of them either way: sd 14 around 400.
  EXPECT_NEAR(outliers, 800, 100);
  EXPECT_NEAR(negative, outliers / 2, 60);
}

TEST(RunPlan, TrainingStreamIsTheFirstScenesOfTheOtherFoldsRepeatedPerPass) {
  ExperimentConfig c = boxes(5);
  c.crossval.folds = 3;
  const std::vector<Scene> scenes = plan_scenes(c);  // folds of 5: 0-4, 5-9, 10-14
  auto scenes_of = [](const std::vector<StreamPosition>& s) {
    std::vector<int> v;
    for (const StreamPosition& p : s) v.push_back(p.scene);
    return v;
  };
  std::vector<StreamPosition> all = training_stream(c, scenes, 1);
  EXPECT_EQ(scenes_of(all), (std::vector<int>{0, 1, 2, 3, 4, 10, 11, 12, 13, 14}));
  c.crossval.train_scenes = 7;
  c.crossval.train_passes = 2;
  const std::vector<StreamPosition> cut = training_stream(c, scenes, 1);
  EXPECT_EQ(scenes_of(cut), (std::vector<int>{0, 1, 2, 3, 4, 10, 11, 0, 1, 2, 3, 4, 10, 11}));
  for (size_t i = 0; i < cut.size(); ++i) EXPECT_EQ(cut[i].pass, i < 7 ? 0 : 1);
  // A limit above the stream's length is the whole stream.
  c.crossval.train_scenes = 100;
  c.crossval.train_passes = 1;
  EXPECT_EQ(scenes_of(training_stream(c, scenes, 0)),
            (std::vector<int>{5, 6, 7, 8, 9, 10, 11, 12, 13, 14}));
  Unit u;
  u.kind = UnitKind::kTrain;
  u.fold = 0;
  c.crossval.train_scenes = 4;
  c.crossval.train_passes = 3;
  // 4 scenes x 3 passes, each grasped with both finger counts (grasp.fingers = "choose").
  EXPECT_EQ(unit_grasp_count(c, scenes, u), 24);
}

}  // namespace
}  // namespace graspcue::app
