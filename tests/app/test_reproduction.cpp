// The paper's section 5 claims on longer runs (label "slow"; scripts/reproduce.sh runs them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using graspcue::testing::run_binary;
using graspcue::testing::slurp;

// Every claim is checked on an evaluation seed (docs/evaluation.md): no default was chosen on it.
constexpr const char* kEvaluationSeed = "seed=101";

struct RunOutput {
  nlohmann::json results;
  std::vector<std::map<std::string, std::string>> rows;  // trials.csv by column name
};

// Splits a trials.csv line (no field of these runs holds a comma or a quote).
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream in(line);
  std::string x;
  while (std::getline(in, x, ',')) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

// The runs share their path-traced images through one render cache, as scripts/reproduce.sh's
// runs of a seed do (a run's results do not depend on it: docs/rendering.md, "The render cache").
const fs::path& render_cache() {
  static const graspcue::testing::TempDir dir("graspcue_repro_cache_");
  return dir.path;
}

// No claim here reads a grasp's stability, so the grasps end at their last probe
// (grasp.hold_test = false: every other result is the same; docs/physics.md).
RunOutput run_with_rows(const std::string& name, const std::vector<std::string>& sets) {
  const fs::path out =
      fs::temp_directory_path() / ("graspcue_repro_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::vector<std::string> args = {"experiment",
                                   "--out",
                                   out.string(),
                                   "--jobs",
                                   "2",
                                   "--render-cache",
                                   render_cache().string(),
                                   "--set",
                                   kEvaluationSeed,
                                   "--set",
                                   "grasp.hold_test=false"};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  auto r = run_binary(args);
  EXPECT_EQ(r.code, 0) << r.err;
  RunOutput run;
  run.results = nlohmann::json::parse(slurp(out / "results.json"));
  std::stringstream csv(slurp(out / "trials.csv"));
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = split(line);
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    run.rows.push_back(row);
  }
  fs::remove_all(out);
  return run;
}

nlohmann::json run(const std::string& name, const std::vector<std::string>& sets) {
  return run_with_rows(name, sets).results;
}

// Box or prism with 2 fingers, vision only, 20 scenes per fold: the claims' small runs
// (scripts/reproduce.sh, function claims).
std::vector<std::string> small(const std::string& object, std::vector<std::string> more) {
  std::vector<std::string> sets = {"scene.objects=[\"" + object + "\"]", "grasp.fingers=2",
                                   "compare.controllers=[\"vision\"]",
                                   "scene.trials_per_object=20"};
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

double median_error(const nlohmann::json& results, const std::string& object) {
  return results["summary"]["per_object"][object]["median_error_deg"].get<double>();
}

// Fig. 8, left end: one object class, a little noise in the training signal: the test error is
// on the order of the training signal's variation.
TEST(Reproduction, OneObjectLittleNoiseErrorIsOnTheOrderOfTheTrainingSpread) {
  const double noise = 3.0;
  nlohmann::json j = run("fig8", {"scene.objects=[\"box\"]", "scene.trials_per_object=40",
                                  "grasp.fingers=2", "compare.controllers=[\"vision\"]",
                                  "learning.training_signal_noise_deg=" + std::to_string(noise)});
  const auto& s = j["summary"];
  EXPECT_GT(s["test_correct_rate"].get<double>(), 0.8) << s.dump();
  EXPECT_LT(s["test_median_error_deg"].get<double>(), 2.0 * noise) << s.dump();
}

// Fig. 8 with outliers: 20% of the training signal replaced by random orientations degrades the
// correct rate gracefully (KSD prefers features that work for the majority).
TEST(Reproduction, OutliersDegradeGracefully) {
  nlohmann::json clean = run("clean", {"scene.objects=[\"box\"]", "scene.trials_per_object=40",
                                       "grasp.fingers=2", "compare.controllers=[\"vision\"]"});
  nlohmann::json noisy =
      run("outliers", {"scene.objects=[\"box\"]", "scene.trials_per_object=40", "grasp.fingers=2",
                       "compare.controllers=[\"vision\"]", "learning.outlier_fraction=0.2"});
  const double c = clean["summary"]["test_correct_rate"].get<double>();
  const double o = noisy["summary"]["test_correct_rate"].get<double>();
  EXPECT_GT(o, 0.6) << noisy["summary"].dump();
  EXPECT_GT(o, c - 0.3) << "clean " << c << ", 20% outliers " << o;
}

// Fig. 9: neither native controller alone grasps both boxes and triangles well; following the
// visual recommendation (orientation and finger count) the grasp quality is consistently high on
// both, single-probe grasps become far more common, and grasps over 20 probes practically vanish.
TEST(Reproduction, VisionGuidedGraspsAreConsistentlyGoodOnBoxesAndTriangles) {
  nlohmann::json j =
      run("fig9", {"scene.objects=[\"box\",\"triangle\"]", "scene.trials_per_object=40"});
  const auto& c = j["controllers"];
  for (const char* obj : {"box", "triangle"}) {
    const auto& v = c["vision"]["per_object"][obj];
    const auto& n2 = c["native2"]["per_object"][obj];
    const auto& n3 = c["native3"]["per_object"][obj];
    const double worst_native =
        std::max(n2["mu0_median"].get<double>(), n3["mu0_median"].get<double>());
    EXPECT_GT(worst_native, 0.5) << obj << ": one native controller fails on each object";
    EXPECT_LT(v["mu0_median"].get<double>(), 0.1) << obj << " " << v.dump();
    EXPECT_GT(v["single_probe_fraction"].get<double>(),
              2 * std::max(n2["single_probe_fraction"].get<double>(),
                           n3["single_probe_fraction"].get<double>()))
        << obj;
    EXPECT_LE(v["over20_fraction"].get<double>(), 0.05) << obj;
  }
  // Pooled over both objects, vision beats each native controller on median mu0.
  for (const char* n : {"native2", "native3"}) {
    EXPECT_LT(c["vision"]["mu0_median"].get<double>(), c[n]["mu0_median"].get<double>()) << n;
  }
}

// docs/reproduction.md, "The error threshold t_e": on the prism with 2 fingers (optima 60 degrees
// apart) a threshold of 30 degrees calls every prediction correct, so nothing is learned and the
// test predictions are as good as random (median about 15 degrees); a threshold above the
// training noise but low (5 degrees) learns predictions within a few degrees.
TEST(Reproduction, ALowErrorThresholdAboveTheTrainingNoisePredictsBetter) {
  const double low = median_error(
      run("te5", small("triangle",
                       {"learning.training_signal_noise_deg=2", "learning.error_threshold_deg=5"})),
      "triangle");
  const double high =
      median_error(run("te30", small("triangle", {"learning.training_signal_noise_deg=2",
                                                  "learning.error_threshold_deg=30"})),
                   "triangle");
  EXPECT_LT(low, 4.0);
  EXPECT_GT(high, 10.0);
}

// docs/reproduction.md, "Outliers in the test set": with a fifth of the test objects turned after
// the image, most poor recommendations fall on them, and the others stay correct.
TEST(Reproduction, MostPoorRecommendationsOnANoisyTestSetFallOnOutliers) {
  const nlohmann::json j =
      run("testout", {"scene.objects=[\"box\"]", "grasp.fingers=2",
                      "compare.controllers=[\"vision\"]", "scene.trials_per_object=40",
                      "learning.training_signal_noise_deg=2", "crossval.test_outliers=0.2"});
  const auto& box = j["summary"]["per_object"]["box"];
  EXPECT_GT(box["outliers"].get<int>(), 5) << box.dump();
  ASSERT_FALSE(box["poor_on_outliers"].is_null()) << box.dump();
  EXPECT_GT(box["poor_on_outliers"].get<double>(), 0.5) << box.dump();
}

// docs/reproduction.md, "A single pass": on 20 training scenes per fold a second pass over the
// same scenes asks for new features far less often than the first (the set was learned in one
// pass) and does not change the test error by more than a degree.
TEST(Reproduction, TheTrainingSetIsLearnedInASinglePass) {
  const std::vector<std::string> base = {"learning.training_signal_noise_deg=2",
                                         "crossval.train_scenes=20"};
  std::vector<std::string> two = base;
  two.push_back("crossval.train_passes=2");
  const RunOutput once = run_with_rows("pass1", small("box", base));
  const RunOutput twice = run_with_rows("pass2", small("box", two));
  int asked[3] = {0, 0, 0}, grasps[3] = {0, 0, 0};
  for (const auto& r : twice.rows) {
    if (r.at("phase") != "train") continue;
    const int pass = std::stoi(r.at("train_pass"));
    ASSERT_TRUE(pass == 1 || pass == 2);
    ++grasps[pass];
    asked[pass] += r.at("new_features") == "1";
  }
  ASSERT_EQ(grasps[1], 40);
  ASSERT_EQ(grasps[2], 40);
  EXPECT_GT(asked[1], 0);
  EXPECT_LT(asked[2], 0.5 * asked[1]) << asked[1] << " then " << asked[2];
  EXPECT_LT(std::fabs(median_error(twice.results, "box") - median_error(once.results, "box")), 1.0);
}

// docs/reproduction.md, "Image noise": servoing stays within a millimetre of the object's true
// centre at every noise level, while the predictions get worse with strong noise (the median
// error at 32 grey levels is above the one at the default 4).
TEST(Reproduction, StrongImageNoiseWorsensPredictionsButNotCentring) {
  double error[2] = {0, 0};
  const char* levels[2] = {"render.noise=4", "render.noise=32"};
  for (int k = 0; k < 2; ++k) {
    const RunOutput r =
        run_with_rows(std::string("noise") + std::to_string(k),
                      small("box", {"learning.training_signal_noise_deg=2", levels[k]}));
    std::vector<double> centring;
    for (const auto& row : r.rows) {
      if (row.at("phase") == "test") centring.push_back(std::stod(row.at("hand_center_error_m")));
    }
    ASSERT_FALSE(centring.empty());
    std::nth_element(centring.begin(), centring.begin() + centring.size() / 2, centring.end());
    EXPECT_LT(centring[centring.size() / 2], 0.001) << levels[k];
    error[k] = median_error(r.results, "box");
  }
  EXPECT_GT(error[1], error[0]);
}

// Scenes of three objects (docs/reproduction.md, "Scenes with several objects"; the run of
// scripts/clutter.sh, without the hold test): the box is predicted as well as alone and the
// recommendation still saves probes; the hand's centring error grows with the distance from the
// image centre at about the top face's parallax (4 cm / 96 cm); the triangle, always the last
// grasp of its scene here, never meets a neighbour; almost every grasp starts.
TEST(Reproduction, InClutterTheBoxIsStillPredictedAndCentringFollowsTheParallax) {
  const RunOutput r =
      run_with_rows("clutter", {"scene.objects_per_scene=3", "scene.trials_per_object=8"});
  const auto& per_object = r.results["summary"]["per_object"];
  EXPECT_GE(per_object["box"]["correct_rate"].get<double>(), 0.9);
  EXPECT_FALSE(per_object["cylinder"].is_null()) << "off its axis the cylinder is scored";
  std::map<std::string, std::vector<int>> box_probes;  // controller -> probes
  std::vector<double> ratio;
  int grasps = 0, never_started = 0;
  for (const auto& row : r.rows) {
    if (row.at("phase") != "test") continue;
    ++grasps;
    const int probes = std::stoi(row.at("probes")), blocked = std::stoi(row.at("blocked_descents"));
    never_started += blocked > 0 && probes == blocked;
    if (row.at("object") == "box") box_probes[row.at("controller")].push_back(probes);
    if (row.at("object") == "triangle") {
      EXPECT_EQ(blocked, 0) << "trial " << row.at("trial");
    }
    const double from_centre =
        std::hypot(std::stod(row.at("object_x_m")), std::stod(row.at("object_y_m")));
    if (from_centre > 0.03) ratio.push_back(std::stod(row.at("hand_center_error_m")) / from_centre);
  }
  auto single_share = [](const std::vector<int>& v) {
    return static_cast<double>(std::count(v.begin(), v.end(), 1)) / static_cast<double>(v.size());
  };
  ASSERT_FALSE(box_probes["vision"].empty());
  ASSERT_FALSE(box_probes["native2"].empty());
  EXPECT_GT(single_share(box_probes["vision"]), single_share(box_probes["native2"]) + 0.3);
  ASSERT_FALSE(ratio.empty());
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  EXPECT_GT(ratio[ratio.size() / 2], 0.03);
  EXPECT_LT(ratio[ratio.size() / 2], 0.05);
  EXPECT_LE(never_started, grasps / 50);
}

}  // namespace
