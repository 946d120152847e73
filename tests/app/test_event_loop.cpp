// The event loop in-process (no binary spawned): run_experiment on a few scenes with cheap
// rendering. Checks cross-validation separation (against the scene plan, not against what the loop
// says of itself), that training grows the model, and determinism across job counts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "app/lib/config.h"
#include "app/lib/experiment.h"
#include "app/lib/records.h"
#include "app/lib/scene_plan.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/log.h"

namespace graspcue::app {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("graspcue_loop_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// Box only, 2 fingers, 6 scenes per fold, 48 x 36 pixels at 1 sample: a few seconds.
ExperimentConfig small_config() {
  ExperimentConfig c;
  c.scene.objects = {"box"};
  c.scene.trials_per_object = 6;
  c.render.width = 96;
  c.render.height = 72;
  c.render.spp = 1;
  c.fingers.value = 2;
  c.compare.controllers = {Controller::kVision, Controller::kNative2};
  return c;
}

struct RunOutput {
  RunSummary summary;
  std::string trials_csv, results_json;
  std::vector<TrialRecord> records;
};

RunOutput run(const ExperimentConfig& c, const std::string& name, int jobs) {
  RunOptions o;
  o.out_dir = fresh_dir(name);
  o.jobs = jobs;
  RunOutput r;
  r.summary = run_experiment(c, config_to_toml(c), o);
  r.trials_csv = read_file(o.out_dir / "trials.csv", "test");
  r.results_json = read_file(o.out_dir / "results.json", "test");
  std::istringstream in(r.trials_csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) r.records.push_back(parse_trials_csv_row(line, "trials.csv"));
  fs::remove_all(o.out_dir);
  return r;
}

TEST(EventLoop, CrossvalSeparatesFoldsLearnsAndIsDeterministic) {
  set_log_level(LogLevel::kError);
  const ExperimentConfig c = small_config();
  const RunOutput a = run(c, "a", 1);
  ASSERT_TRUE(a.summary.complete);
  const std::vector<Scene> scenes = plan_scenes(c);
  ASSERT_EQ(scenes.size(), 12u);
  std::map<int, int> fold_of;
  for (const Scene& s : scenes) fold_of[s.index] = s.fold;

  // Every scene is trained on by the other fold only, and tested once per controller in its own.
  std::map<std::string, int> seen;
  for (const TrialRecord& r : a.records) {
    ASSERT_TRUE(fold_of.count(r.trial)) << r.trial;
    if (r.phase == "train") {
      EXPECT_NE(fold_of[r.trial], r.fold)
          << "fold " << r.fold << " trained on its test scene " << r.trial;
      EXPECT_EQ(r.controller, "vision");
    } else {
      EXPECT_EQ(fold_of[r.trial], r.fold) << "scene " << r.trial << " tested in the wrong fold";
    }
    ++seen[r.phase + "/" + r.controller + "/" + std::to_string(r.trial)];
  }
  for (const Scene& s : scenes) {
    const std::string k = std::to_string(s.index);
    EXPECT_EQ(seen["train/vision/" + k], 1) << k;
    EXPECT_EQ(seen["test/vision/" + k], 1) << k;
    EXPECT_EQ(seen["test/native2/" + k], 1) << k;
  }
  EXPECT_EQ(a.records.size(), 36u);

  // Learning: the training stream of a fold sees the model grow. Its first grasp starts from an
  // empty model (nothing can fire), and the learner asks for features on a miss, so the model of
  // a later training grasp holds features.
  for (int fold : {0, 1}) {
    int first_features = -1, last_features = -1;
    for (const TrialRecord& r : a.records) {
      if (r.phase != "train" || r.fold != fold) continue;
      if (first_features < 0) first_features = r.model_features;
      last_features = r.model_features;
    }
    EXPECT_EQ(first_features, 0) << fold;
    EXPECT_GT(last_features, 0) << fold;
  }

  // Determinism: another job count gives the same bytes.
  const RunOutput b = run(c, "b", 2);
  EXPECT_EQ(a.trials_csv, b.trials_csv);
  EXPECT_EQ(a.results_json, b.results_json);
}

// Scoring and learning on a cylinder (docs/evaluation.md, docs/learning.md "A grasp without a
// recommendation"): every orientation is optimal, so cylinder rows carry no prediction fields and
// null statistics, the pool names only the box; the box's errors are the distance from the start to
// its nearest face normal (object yaw + k 90: closed form, independent of the oracle's scan); no
// cylinder grasp creates a feature, while box grasps do.
TEST(EventLoop, CylindersAreNotScoredAndTeachNothingWhileBoxesAre) {
  ExperimentConfig c = small_config();
  c.scene.objects = {"box", "cylinder"};
  c.scene.trials_per_object = 5;
  c.render.width = 320;  // 1 mm pixels: servoing within a millimetre of the cylinder's axis
  c.render.height = 240;
  c.compare.controllers = {Controller::kVision};
  const RunOutput a = run(c, "cyl", 2);
  int cylinder_rows = 0, box_rows = 0, box_new_features = 0;
  for (const TrialRecord& r : a.records) {
    if (r.object == "cylinder") {
      ++cylinder_rows;
      EXPECT_TRUE(r.oracle_all_optimal) << r.trial;
      EXPECT_FALSE(r.error_deg.has_value());
      EXPECT_FALSE(r.correct.has_value());
      EXPECT_FALSE(r.correction_deg.has_value());
      if (r.phase == "train") {
        EXPECT_FALSE(r.new_features) << r.trial;
      }
      continue;
    }
    ++box_rows;
    ASSERT_TRUE(r.error_deg.has_value()) << r.trial;
    double nearest = 180;
    for (int k = 0; k < 4; ++k) {
      nearest = std::min(nearest, dist_deg(r.initial_orientation_deg, r.object_yaw_deg + 90.0 * k));
    }
    EXPECT_NEAR(*r.error_deg, nearest, 0.05) << r.trial;
    EXPECT_EQ(*r.correct, *r.error_deg < c.learning.error_threshold_deg);
    if (r.phase == "train") box_new_features += r.new_features;
  }
  EXPECT_EQ(cylinder_rows, 20);  // 5 scenes x 2 folds, each trained on and tested once
  EXPECT_EQ(box_rows, 20);
  EXPECT_GT(box_new_features, 0);
  const nlohmann::json j = nlohmann::json::parse(a.results_json);
  EXPECT_TRUE(j["summary"]["per_object"]["cylinder"].is_null());
  EXPECT_EQ(j["summary"]["pooled_objects"], nlohmann::json::array({"box"}));
  EXPECT_EQ(j["summary"]["test_trials"], 10);
}

// The learning-curve keys (docs/evaluation.md, "The paper's claims"): with train_scenes = 3 and
// two passes each fold's stream is its first 3 training scenes twice, the second pass with draws
// of its own; the first pass is exactly the run with one pass (a second pass only comes after).
TEST(EventLoop, TrainingPassesRepeatTheFirstScenesOfTheStream) {
  set_log_level(LogLevel::kError);
  ExperimentConfig one = small_config();
  one.compare.controllers = {Controller::kVision};
  one.crossval.train_scenes = 3;
  ExperimentConfig two = one;
  two.crossval.train_passes = 2;
  const RunOutput a = run(one, "pass1", 2);
  const RunOutput b = run(two, "pass2", 2);
  const std::vector<Scene> scenes = plan_scenes(one);
  for (int fold : {0, 1}) {
    // The scenes the fold may train on, in order, and the first three of them.
    std::vector<int> first;
    for (const Scene& s : scenes) {
      if (s.fold != fold && first.size() < 3) first.push_back(s.index);
    }
    std::map<int, std::vector<int>> by_pass;
    std::vector<std::string> pass1_rows;
    for (const TrialRecord& r : b.records) {
      if (r.phase != "train" || r.fold != fold) continue;
      by_pass[r.train_pass].push_back(r.trial);
      if (r.train_pass == 1) pass1_rows.push_back(trials_csv_row(r));
    }
    EXPECT_EQ(by_pass[1], first) << fold;
    EXPECT_EQ(by_pass[2], first) << fold;
    EXPECT_EQ(by_pass.size(), 2u);
    std::vector<std::string> single_rows;
    for (const TrialRecord& r : a.records) {
      if (r.phase == "train" && r.fold == fold) single_rows.push_back(trials_csv_row(r));
    }
    EXPECT_EQ(pass1_rows, single_rows) << fold;
  }
  // Every test scene is still tested once; test rows carry no pass.
  int tests = 0;
  for (const TrialRecord& r : b.records) {
    if (r.phase == "test") {
      ++tests;
      EXPECT_EQ(r.train_pass, 0);
    }
  }
  EXPECT_EQ(tests, 12);
  // A second pass grasps again with its own draws: its rows are not copies of the first pass's
  // (the training-signal noise alone differs).
  two.training.training_signal_noise_deg = 2.0;
  const RunOutput c = run(two, "pass2noise", 2);
  std::map<int, std::map<int, double>> recorded;  // pass -> scene -> recorded theta_H
  for (const TrialRecord& r : c.records) {
    if (r.phase == "train" && r.fold == 0)
      recorded[r.train_pass][r.trial] = *r.recorded_orientation_deg;
  }
  int differ = 0;
  for (const auto& [scene, deg] : recorded[1]) differ += recorded[2].at(scene) != deg;
  EXPECT_GT(differ, 0);
}

// Test-set outliers (crossval.test_outliers = 1): every test grasp meets the object turned by
// 20-40 degrees from the imaged pose; the rows say so and record the turned pose, and the oracle
// scores against it, so a box prediction read from the image is off by 20-40 degrees whenever the
// prediction was within a few degrees of the imaged pose's optimum (yaw + k 90 there). Training
// grasps see the imaged pose.
TEST(EventLoop, TestOutliersAreGraspedTurnedAndScoredAgainstTheTurnedPose) {
  set_log_level(LogLevel::kError);
  ExperimentConfig c = small_config();
  c.compare.controllers = {Controller::kVision, Controller::kNative2};
  c.crossval.test_outliers = 1.0;
  const RunOutput a = run(c, "testout", 2);
  std::map<int, Scene> scene_of;
  for (const Scene& s : plan_scenes(c)) scene_of[s.index] = s;
  int near_imaged = 0;
  for (const TrialRecord& r : a.records) {
    const Scene& s = scene_of.at(r.trial);
    ASSERT_GE(std::fabs(s.test_turn_deg), 20.0);
    ASSERT_LE(std::fabs(s.test_turn_deg), 40.0);
    if (r.phase == "train") {
      EXPECT_FALSE(r.outlier);
      EXPECT_NEAR(r.object_yaw_deg, s.pose.yaw_deg, 1e-3);
      continue;
    }
    EXPECT_TRUE(r.outlier) << r.trial;
    EXPECT_LT(dist_deg(r.object_yaw_deg, s.pose.yaw_deg + s.test_turn_deg), 1e-3) << r.trial;
    if (r.controller != "vision" || !r.error_deg) continue;
    double to_imaged = 180, to_turned = 180;
    for (int k = 0; k < 4; ++k) {
      to_imaged =
          std::min(to_imaged, dist_deg(r.initial_orientation_deg, s.pose.yaw_deg + 90.0 * k));
      to_turned =
          std::min(to_turned, dist_deg(r.initial_orientation_deg, r.object_yaw_deg + 90.0 * k));
    }
    EXPECT_NEAR(*r.error_deg, to_turned, 0.05) << r.trial;
    if (to_imaged < 5) {
      ++near_imaged;
      EXPECT_GT(*r.error_deg, 15.0) << r.trial;
    }
  }
  EXPECT_GT(near_imaged, 0) << "no prediction was near the imaged optimum: the check is empty";
  const nlohmann::json j = nlohmann::json::parse(a.results_json);
  EXPECT_EQ(j["summary"]["per_object"]["box"]["outliers"], 12);
}

}  // namespace
}  // namespace graspcue::app
