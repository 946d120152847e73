// The event loop end to end on small configurations: outputs, cross-validation separation,
// learning, determinism across --jobs, resume after interruption, shards and merge.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "../support/run_binary.h"
#include "core/angles.h"
#include "core/sha256.h"

namespace {
namespace fs = std::filesystem;
using graspcue::testing::ProcessResult;
using graspcue::testing::run_binary;
using graspcue::testing::slurp;

fs::path fresh_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("graspcue_exp_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string h;
    while (std::getline(ss, h, ',')) header.push_back(h);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::stringstream ss(line);
    std::string v;
    size_t i = 0;
    while (i < header.size()) {
      if (!std::getline(ss, v, ',')) v.clear();
      row[header[i++]] = v;
    }
    rows.push_back(row);
  }
  return rows;
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The rows of a report data file, as numbers.
std::vector<std::vector<double>> numeric_rows(const fs::path& p) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string v;
    while (std::getline(ss, v, ',')) row.push_back(std::stod(v));
    rows.push_back(row);
  }
  return rows;
}

// The data files STEM_CONTROLLER.csv of a Fig. 9 plot, by controller.
std::map<std::string, std::vector<std::vector<double>>> controller_files(const fs::path& plots,
                                                                         const std::string& stem) {
  std::map<std::string, std::vector<std::vector<double>>> files;
  for (const auto& e : fs::directory_iterator(plots)) {
    const std::string name = e.path().filename().string();
    const std::string prefix = stem + "_";
    if (name.rfind(prefix, 0) != 0 || e.path().extension() != ".csv") continue;
    files[name.substr(prefix.size(), name.size() - prefix.size() - 4)] = numeric_rows(e.path());
  }
  return files;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Fig. 6 draws, per drawn feature of fold 0's models, the ECDFs of 1 - s_f (floored at 1e-6) over
// the feature's labelled observations, split by stored error < t_e: recomputed here from the
// learner's saved state.
void check_fig6_against_model(const fs::path& out, double t_e) {
  const auto state =
      nlohmann::json::parse(slurp(out / ".state" / "train-fold0.json"))["learner"]["models"];
  const std::string gp = slurp(out / "plots" / "report.gp");
  int drawn = 0;
  for (const auto& entry : fs::directory_iterator(out / "plots")) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = "_correct.csv";
    if (name.rfind("fig6_f", 0) != 0 || name.size() < suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    ++drawn;
    const std::string tag = name.substr(5, name.size() - 5 - suffix.size());  // f<fingers>_<id>
    const int fingers = std::stoi(tag.substr(1, tag.find('_') - 1));
    const int id = std::stoi(tag.substr(tag.find('_') + 1));
    const nlohmann::json* feature = nullptr;
    for (const auto& m : state) {
      if (m["fingers"] != fingers) continue;
      for (const auto& f : m["features"]) {
        if (f["id"] == id) feature = &f;
      }
    }
    ASSERT_NE(feature, nullptr) << tag;
    std::map<bool, std::vector<double>> expected;  // correct -> 1 - s
    const auto& obs = (*feature)["observations"];
    for (size_t i = 0; i < obs["strength"].size(); ++i) {
      if (obs["stored_error_deg"][i].is_null()) continue;
      const bool correct = obs["stored_error_deg"][i].get<double>() < t_e;
      expected[correct].push_back(std::max(1.0 - obs["strength"][i].get<double>(), 1e-6));
    }
    for (const bool correct : {true, false}) {
      const fs::path file =
          out / "plots" / ("fig6_" + tag + (correct ? "_correct" : "_false") + ".csv");
      std::vector<std::pair<double, double>> rows;
      for (const auto& row : numeric_rows(file)) {
        ASSERT_EQ(row.size(), 2u) << file;
        rows.push_back({row[0], row[1]});
      }
      // The first and last rows are the axis ends: (left edge, 0) and (1, 1 or 0).
      ASSERT_GE(rows.size(), 2u) << file;
      EXPECT_EQ(rows.front().second, 0.0) << file;
      EXPECT_EQ(rows.back().first, 1.0) << file;
      std::vector<double> got;
      for (size_t i = 1; i + 1 < rows.size(); ++i) {
        EXPECT_GT(rows[i].first, 0.0) << file;
        EXPECT_LE(rows[i].first, 1.0) << file;
        EXPECT_LT(rows.front().first, rows[i].first)
            << file << ": the axis starts left of the data";
        EXPECT_NEAR(rows[i].second, double(i) / (rows.size() - 2), 1e-5) << file;
        got.push_back(rows[i].first);
      }
      std::vector<double> want = expected[correct];
      std::sort(want.begin(), want.end());
      ASSERT_EQ(got.size(), want.size()) << file;
      for (size_t i = 0; i < want.size(); ++i) {
        EXPECT_NEAR(got[i], want[i], 1e-5 * want[i]) << file << " row " << i;
      }
    }
    // The dashed line is at 1 - t_f, on a log x axis.
    const size_t block = gp.find("set output 'fig6_" + tag + ".svg.tmp'");
    ASSERT_NE(block, std::string::npos) << tag;
    const size_t arrow = gp.find("set arrow 1 from ", block);
    ASSERT_NE(arrow, std::string::npos);
    const double t_f = (*feature)["threshold"].get<double>();
    EXPECT_NEAR(std::stod(gp.substr(arrow + 17)), std::max(1.0 - t_f, 1e-6),
                1e-5 * std::max(1.0 - t_f, 1e-6))
        << tag;
    EXPECT_LT(gp.find("set logscale x", block), arrow) << tag;
    EXPECT_LT(gp.find("set xlabel '1 - s_f (log scale)'", block), arrow) << tag;
  }
  EXPECT_GT(drawn, 0) << "no Fig. 6 drawn";
}

// One object, fingers fixed to 2: training and test of both folds.
const std::vector<std::string> kLearnSet = {
    "--set", "scene.objects=[\"box\"]",
    "--set", "scene.trials_per_object=16",
    "--set", "render.spp=2",
    "--set", "grasp.fingers=2",
    "--set", "compare.controllers=[\"vision\",\"native2\"]"};

std::vector<std::string> with(std::vector<std::string> base, const std::vector<std::string>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

TEST(Experiment, CrossValidationWritesEveryOutputSeparatesFoldsAndLearns) {
  const fs::path out = fresh_dir("learn");
  ProcessResult r =
      run_binary(with({"experiment", "--out", out.string(), "--json", "--jobs", "2"}, kLearnSet));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"config.toml", "manifest.json", "trials.csv", "results.json", "report.html",
                        "progress.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // The report shows an example image with the recommending feature drawn on it.
  EXPECT_TRUE(fs::exists(out / "plots" / "example_box.png"));
  EXPECT_NE(slurp(out / "report.html").find("plots/example_box.png"), std::string::npos);
  EXPECT_EQ(slurp(out / "report.html").find("several objects"), std::string::npos);
  check_fig6_against_model(out, 15.0);  // t_e: learning.error_threshold_deg's default
  // The manifest's hashes match the files.
  const auto manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  ASSERT_TRUE(manifest["files"].contains("trials.csv"));
  for (auto it = manifest["files"].begin(); it != manifest["files"].end(); ++it) {
    EXPECT_EQ(graspcue::sha256_hex(slurp(out / it.key())), it->get<std::string>()) << it.key();
  }
  const auto rows = read_csv(out / "trials.csv");
  // 2 folds x 16 scenes: each fold trains on the other fold's 16 scenes; every scene is tested
  // once by vision and once by native2.
  int train = 0, test_vision = 0, test_native = 0;
  std::map<int, std::set<std::string>> train_scenes, test_scenes;
  for (const auto& row : rows) {
    const int fold = std::stoi(row.at("fold"));
    if (row.at("phase") == "train") {
      ++train;
      train_scenes[fold].insert(row.at("trial"));
    } else if (row.at("controller") == "vision") {
      ++test_vision;
      test_scenes[fold].insert(row.at("trial"));
    } else {
      ++test_native;
    }
  }
  EXPECT_EQ(train, 32);
  EXPECT_EQ(test_vision, 32);
  EXPECT_EQ(test_native, 32);
  for (int fold : {0, 1}) {
    ASSERT_EQ(test_scenes[fold].size(), 16u);
    for (const std::string& s : test_scenes[fold]) {
      EXPECT_EQ(train_scenes[fold].count(s), 0u)
          << "fold " << fold << " learned from test scene " << s;
    }
  }
  // The learner of each fold holds exactly its training grasps, none of the test grasps.
  for (int fold : {0, 1}) {
    const auto state = nlohmann::json::parse(
        slurp(out / ".state" / ("train-fold" + std::to_string(fold) + ".json")));
    for (const auto& model : state["learner"]["models"]) {
      if (model["fingers"] == 2) {
        EXPECT_EQ(model["instances"]["theta_hand_deg"].size(), 16u) << "fold " << fold;
      }
    }
  }
  // It learns: most test predictions on the box are within t_e (15 deg) of the final grasp. By
  // chance (random start) a box grasp is within 15 deg of one of its four stable orientations
  // (every 90 deg) a third of the time.
  const auto results = nlohmann::json::parse(slurp(out / "results.json"));
  const double rate = results["summary"]["test_correct_rate"].get<double>();
  EXPECT_GT(rate, 0.6) << results["summary"].dump();
  EXPECT_LT(results["summary"]["test_median_error_deg"].get<double>(), 15.0);
  EXPECT_EQ(results["schema"], 1);
  EXPECT_EQ(results["kind"], "crossval");
  ASSERT_EQ(results["folds"].size(), 2u);
  for (const char* k : {"mu0_median", "mu0_p90", "probes_median", "single_probe_fraction",
                        "over20_fraction", "trials", "per_object"}) {
    EXPECT_TRUE(results["controllers"]["vision"].contains(k)) << k;
  }
  fs::remove_all(out);
}

const std::vector<std::string> kSmall = {"--set", "scene.objects=[\"box\",\"triangle\"]",
                                         "--set", "scene.trials_per_object=3",
                                         "--set", "render.spp=2",
                                         "--set", "render.width=160",
                                         "--set", "render.height=120",
                                         "--set", "render.view_width_m=0.16"};

// `features --model`: the learned model's recommendation on a new image of the box (rendered at
// (1 cm, -0.5 cm, 25 deg)). Its orientation is the recommending feature's match orientation plus
// its mode's offset, read from the model file; the configuration's hand position lies on the table
// near the box (within 3 cm of its centre: metres, not pixels, and the feature frame turned the
// right way) and projects inside the image.
void check_features_recommend_from_the_model(const fs::path& out) {
  const fs::path model = out / ".state" / "train-fold0.json";
  ASSERT_TRUE(fs::exists(model));
  const fs::path image = out / "box25.png";
  ASSERT_EQ(run_binary({"-q", "render", "--object", "box", "--pose", "0.01,-0.005,25", "--out",
                        image.string()})
                .code,
            0);
  const ProcessResult r = run_binary({"features", "--image", image.string(), "--model",
                                      model.string(), "--fingers", "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j.at("recommendation").is_null()) << r.out;
  const auto& rec = j.at("recommendation");
  const auto learner = nlohmann::json::parse(slurp(model)).at("learner");
  const nlohmann::json* feature = nullptr;
  for (const auto& m : learner.at("models")) {
    if (m.at("fingers") != 2) continue;
    for (const auto& f : m.at("features")) {
      if (f.at("id") == rec.at("feature_id")) feature = &f;
    }
  }
  ASSERT_NE(feature, nullptr);
  const double mu = (*feature)["mixture"]["components"][rec.at("mode").get<int>()]["mu_deg"];
  const double expected = std::fmod(rec.at("orientation_deg").get<double>() + mu, 360.0);
  EXPECT_NEAR(rec.at("theta_hand_deg").get<double>(), expected, 1e-6);
  ASSERT_FALSE(rec.at("configuration").is_null()) << r.out;
  const auto& c = rec.at("configuration");
  EXPECT_LT(
      std::hypot(c["hand_xy_m"][0].get<double>() - 0.01, c["hand_xy_m"][1].get<double>() + 0.005),
      0.03);
  EXPECT_EQ(c.at("finger_azimuths_deg").size(), 2u);
  EXPECT_GE(c["hand_px"][0].get<double>(), 0.0);
  EXPECT_LT(c["hand_px"][0].get<double>(), 320.0);
  EXPECT_GE(c["hand_px"][1].get<double>(), 0.0);
  EXPECT_LT(c["hand_px"][1].get<double>(), 240.0);
}

// learning.recommend = "configuration" (docs/learning.md, "The configuration"): a vision grasp
// whose recommendation has a configuration starts from its hand position (held to the region's
// extent); with the wrist and the lift test off the hand never moves, so it ends there, and every
// recommended configuration is written to trials.csv. With "orientation" the hand stays on the
// servoing centre.
TEST(Experiment, TheRecommendedConfigurationIsWhereTheHandStarts) {
  for (const std::string what : {"configuration", "orientation"}) {
    const fs::path out = fresh_dir("recommend-" + what);
    // Anchored at the matches, so that the recommended positions lie away from the centre (at
    // the region they are the centre itself on the box: the test below).
    ProcessResult r = run_binary(with(
        {"experiment", "--out", out.string(), "--jobs", "2", "--set",
         "learning.recommend=\"" + what + "\"", "--set", "learning.configuration_anchor=\"match\""},
        kLearnSet));
    ASSERT_EQ(r.code, 0) << r.err;
    int with_configuration = 0;
    for (const auto& row : read_csv(out / "trials.csv")) {
      const std::string& rx = row.at("recommended_offset_x_m");
      const double fx = std::stod(row.at("final_offset_x_m"));
      const double fy = std::stod(row.at("final_offset_y_m"));
      // Training grasps start on the servoing centre either way (the position they record is
      // the controller's own, docs/learning.md); on the box nothing moves the hand from there.
      if (rx.empty() || what == "orientation" || row.at("controller") != "vision" ||
          row.at("phase") == "train") {
        EXPECT_EQ(fx, 0.0) << row.at("trial");
        EXPECT_EQ(fy, 0.0) << row.at("trial");
        // The oracle's placement scores only azimuths a grasp started from.
        EXPECT_TRUE(row.at("best_azimuth_0_deg").empty()) << row.at("trial");
        continue;
      }
      ++with_configuration;
      EXPECT_FALSE(row.at("recommended_azimuth_0_deg").empty());
      // The oracle's finger placement (docs/evaluation.md) on the box with two fingers, the hand
      // at its centre of mass: across a pair of parallel faces, the thumb on a face normal
      // (object yaw + k 90) and finger 1 opposite, where mu0 is already 0.
      ASSERT_FALSE(row.at("best_azimuth_0_deg").empty()) << row.at("trial");
      EXPECT_TRUE(row.at("best_azimuth_2_deg").empty());
      const double b0 = std::stod(row.at("best_azimuth_0_deg"));
      const double b1 = std::stod(row.at("best_azimuth_1_deg"));
      EXPECT_NEAR(graspcue::dist_deg(b0, std::stod(row.at("object_yaw_deg")), 90.0), 0.0, 0.05)
          << row.at("trial");
      EXPECT_NEAR(graspcue::dist_deg(b1, b0 + 180.0, 360.0), 0.0, 1e-3) << row.at("trial");
      const double rxv = std::stod(rx), ryv = std::stod(row.at("recommended_offset_y_m"));
      // The hand started at the recommendation, or on the line to it at the region's extent.
      const double along = (fx * rxv + fy * ryv) / std::max(1e-12, std::hypot(rxv, ryv));
      EXPECT_NEAR(std::hypot(fx, fy), along, 2e-6) << row.at("trial");
      EXPECT_LE(std::hypot(fx, fy), std::hypot(rxv, ryv) + 2e-6) << row.at("trial");
    }
    if (what == "configuration") {
      EXPECT_GT(with_configuration, 0);
      // The report's example image draws the recommended hand (its caption says where).
      EXPECT_NE(slurp(out / "report.html").find("White: the recommended hand"), std::string::npos);
      check_features_recommend_from_the_model(out);
    }
  }
}

// learning.configuration_anchor = "region" (docs/learning.md, "The configuration"): a record is
// the final hand position relative to the servoing centre, turned by theta_f. On the box nothing
// moves a training grasp's hand from the centre (no wrist step or lift test is asked for), so
// every record is the zero offset, and every recommended position is the servoing centre itself,
// where the hand then stays.
TEST(Experiment, ARegionAnchoredRecommendationOnTheBoxIsTheServoingCentre) {
  const fs::path out = fresh_dir("recommend-region");
  ProcessResult r = run_binary(with(
      {"experiment", "--out", out.string(), "--jobs", "2", "--set",
       "learning.recommend=\"configuration\"", "--set", "learning.configuration_anchor=\"region\""},
      kLearnSet));
  ASSERT_EQ(r.code, 0) << r.err;
  int recommended = 0;
  for (const auto& row : read_csv(out / "trials.csv")) {
    if (row.at("controller") != "vision" || row.at("recommended_offset_x_m").empty()) continue;
    ++recommended;
    EXPECT_LT(std::hypot(std::stod(row.at("recommended_offset_x_m")),
                         std::stod(row.at("recommended_offset_y_m"))),
              1e-9)
        << row.at("trial");
    EXPECT_LT(
        std::hypot(std::stod(row.at("final_offset_x_m")), std::stod(row.at("final_offset_y_m"))),
        1e-9)
        << row.at("trial");
  }
  EXPECT_GT(recommended, 10);
  // `features --model` anchors the same way when it is given the empty table to segment on: the
  // recommended position is the servoing centre, near the box's centre; without the empty table
  // there is no region and so no configuration, only the orientation.
  const fs::path model = out / ".state" / "train-fold0.json";
  const fs::path image = out / "box25.png", empty = out / "empty.png";
  for (const auto& [path, extra] : {std::pair<fs::path, const char*>{image, nullptr},
                                    std::pair<fs::path, const char*>{empty, "--empty-table"}}) {
    std::vector<std::string> args = {"-q",     "render",         "--object", "box",
                                     "--pose", "0.01,-0.005,25", "--out",    path.string()};
    if (extra) args.push_back(extra);
    ASSERT_EQ(run_binary(args).code, 0);
  }
  const std::vector<std::string> ask = {
      "features", "--image", image.string(), "--model", model.string(), "--fingers", "2", "--json"};
  ProcessResult bare = run_binary(ask);
  ASSERT_EQ(bare.code, 0) << bare.err;
  const auto jb = nlohmann::json::parse(bare.out);
  ASSERT_FALSE(jb.at("recommendation").is_null()) << bare.out;
  EXPECT_TRUE(jb["recommendation"].at("configuration").is_null()) << bare.out;
  EXPECT_FALSE(jb.contains("servo_xy_m"));
  ProcessResult seg = run_binary(with(ask, {"--empty", empty.string()}));
  ASSERT_EQ(seg.code, 0) << seg.err;
  const auto js = nlohmann::json::parse(seg.out);
  const auto& servo = js.at("servo_xy_m");
  ASSERT_FALSE(servo.is_null()) << seg.out;
  EXPECT_LT(std::hypot(servo[0].get<double>() - 0.01, servo[1].get<double>() + 0.005), 0.002);
  ASSERT_FALSE(js["recommendation"].at("configuration").is_null()) << seg.out;
  const auto& hand = js["recommendation"]["configuration"]["hand_xy_m"];
  // The records hold where the arm ended, read back from the simulation in single precision:
  // within a micrometre of the centre.
  EXPECT_NEAR(hand[0].get<double>(), servo[0].get<double>(), 1e-6);
  EXPECT_NEAR(hand[1].get<double>(), servo[1].get<double>(), 1e-6);
}

// The oracle's best hand position in trials.csv (docs/evaluation.md): the point under the centre
// of mass. Known answers: the box's is its pose, so its offset's length is the servoing error
// (hand_center_error_m); the hammer's lies 2.794 cm from its pose along the handle (13.12 cm from
// the handle's end against the footprint's centroid at 10.326 cm, tests/physics/test_grasp.cpp),
// so its offset's length is that within the servoing error.
TEST(Experiment, TheBestHandPositionIsThePointUnderTheCentreOfMass) {
  const fs::path out = fresh_dir("best-offset");
  ProcessResult r = run_binary({"experiment", "--out", out.string(), "--jobs", "2", "--set",
                                "scene.objects=[\"box\",\"hammer\"]", "--set",
                                "scene.trials_per_object=2", "--set", "render.spp=2", "--set",
                                "grasp.fingers=2", "--set", "compare.controllers=[\"native2\"]"});
  ASSERT_EQ(r.code, 0) << r.err;
  const double hammer_com_m = 0.1312 - 0.10326;
  int box = 0, hammer = 0;
  for (const auto& row : read_csv(out / "trials.csv")) {
    ASSERT_FALSE(row.at("best_offset_x_m").empty());
    const double best =
        std::hypot(std::stod(row.at("best_offset_x_m")), std::stod(row.at("best_offset_y_m")));
    const double servo_error = std::stod(row.at("hand_center_error_m"));
    if (row.at("object") == "box") {
      ++box;
      EXPECT_NEAR(best, servo_error, 2e-6) << row.at("trial");
    } else {
      ++hammer;
      EXPECT_LE(std::fabs(best - hammer_com_m), servo_error + 2e-6) << row.at("trial");
    }
  }
  EXPECT_GT(box, 0);
  EXPECT_GT(hammer, 0);
  fs::remove_all(out);
}

TEST(Experiment, JobsDoNotChangeResultsAndRerunsAreIdentical) {
  const fs::path a = fresh_dir("jobs1"), b = fresh_dir("jobs2"), c = fresh_dir("jobsdefault");
  ProcessResult r1 =
      run_binary(with({"experiment", "--out", a.string(), "--jobs", "1", "--json"}, kSmall));
  ASSERT_EQ(r1.code, 0) << r1.err;
  EXPECT_EQ(nlohmann::json::parse(r1.out)["jobs"], 1);
  ASSERT_EQ(run_binary(with({"experiment", "--out", b.string(), "--jobs", "2"}, kSmall)).code, 0);
  // Without --jobs: one worker per core.
  ProcessResult rd = run_binary(with({"experiment", "--out", c.string(), "--json"}, kSmall));
  ASSERT_EQ(rd.code, 0) << rd.err;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_EQ(nlohmann::json::parse(rd.out)["jobs"], cores);
  for (const char* f : {"trials.csv", "results.json", "config.toml", "report.html"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
    EXPECT_EQ(slurp(a / f), slurp(c / f)) << f << " (default --jobs)";
  }
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

// The render cache (docs/rendering.md, "The render cache"): runs that share it give the bytes of
// a run without it; the second run traces nothing, and a run with other sensor noise reads the
// same path-traced images.
TEST(Experiment, ARenderCacheSharedBetweenRunsChangesNoByte) {
  const fs::path plain = fresh_dir("cache_plain"), first = fresh_dir("cache_first"),
                 second = fresh_dir("cache_second"), cache = fresh_dir("cache_dir");
  ASSERT_EQ(run_binary(with({"experiment", "--out", plain.string(), "--jobs", "2"}, kSmall)).code,
            0);
  auto cached_run = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"experiment", "--out",          out.string(),   "--jobs",
                                     "2",          "--render-cache", cache.string(), "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    ProcessResult r = run_binary(with(args, kSmall));
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out)["render_cache"];
  };
  const nlohmann::json cold = cached_run(first, {});
  EXPECT_GT(cold["misses"].get<int>(), 0);
  const nlohmann::json warm = cached_run(second, {});
  EXPECT_EQ(warm["misses"], 0);
  EXPECT_GT(warm["hits"].get<int>(), 0);
  for (const char* f : {"trials.csv", "results.json", "config.toml", "report.html"}) {
    EXPECT_EQ(slurp(plain / f), slurp(first / f)) << f;
    EXPECT_EQ(slurp(plain / f), slurp(second / f)) << f;
  }
  // Other sensor noise: the same entries, the bytes of an uncached run with that noise.
  const fs::path noisy_plain = fresh_dir("cache_noisy_plain"), noisy = fresh_dir("cache_noisy");
  ASSERT_EQ(
      run_binary(
          with({"experiment", "--out", noisy_plain.string(), "--set", "render.noise=12"}, kSmall))
          .code,
      0);
  const nlohmann::json other_noise = cached_run(noisy, {"--set", "render.noise=12"});
  EXPECT_EQ(other_noise["misses"], 0);
  EXPECT_EQ(slurp(noisy_plain / "trials.csv"), slurp(noisy / "trials.csv"));
  for (const fs::path& d : {plain, first, second, cache, noisy_plain, noisy}) fs::remove_all(d);
}

// Fig. 9: box plots grouped by object (each object's name one tic), one colour and one legend
// entry per controller, and the histograms per controller pooled over the objects; the numbers
// drawn are recomputed from trials.csv.
TEST(Experiment, ReportFig9GroupsByObjectAndNamesEachControllerOnce) {
  const fs::path out = fresh_dir("fig9");
  ProcessResult r = run_binary(with({"experiment", "--out", out.string(), "--jobs", "2"}, kSmall));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> controllers = {"native2", "native3", "vision"};  // the default
  const std::vector<std::string> objects = {"box", "triangle"};
  const std::string html = slurp(out / "report.html");
  for (const char* fig : {"fig9_mu0", "fig9_probes", "fig9_hist_mu0", "fig9_hist_probes"}) {
    const fs::path svg = out / "plots" / (std::string(fig) + ".svg");
    ASSERT_TRUE(fs::exists(svg)) << svg;
    EXPECT_NE(html.find(std::string("plots/") + fig + ".svg"), std::string::npos) << fig;
    const std::string text = slurp(svg);
    for (const std::string& c : controllers) {
      EXPECT_EQ(count_of(text, ">" + c + "</tspan>"), 1u) << fig << ": legend entry " << c;
    }
    // Box plots: one tic per object.
    if (std::string(fig).find("hist") == std::string::npos) {
      for (const std::string& o : objects) {
        EXPECT_EQ(count_of(text, ">" + o + "</tspan>"), 1u) << fig << ": tic " << o;
      }
    }
  }
  EXPECT_NE(html.find("Fig. 9 (paper&#39;s view): histograms of mu0"), std::string::npos);
  EXPECT_NE(html.find("Fig. 9 (paper&#39;s view): histograms of probes"), std::string::npos);
  EXPECT_NE(html.find("pooled over the objects box, triangle"), std::string::npos);
  // What the figures count: per controller and object the grasps without a sim_warning, vision's
  // on the test folds.
  std::map<std::string, std::map<std::string, std::vector<double>>> probes, mu0;
  for (const auto& row : read_csv(out / "trials.csv")) {
    if (!row.at("sim_warning").empty()) continue;
    if (row.at("controller") == "vision" && row.at("phase") != "test") continue;
    probes[row.at("controller")][row.at("object")].push_back(std::stod(row.at("probes")));
    if (!row.at("mu0").empty()) {
      mu0[row.at("controller")][row.at("object")].push_back(std::stod(row.at("mu0")));
    }
  }
  for (const auto& [fig, values] :
       {std::pair{"fig9_probes", &probes}, std::pair{"fig9_mu0", &mu0}}) {
    const auto blocks = controller_files(out / "plots", fig);
    ASSERT_EQ(blocks.size(), controllers.size()) << fig;
    for (const std::string& c : controllers) {
      ASSERT_TRUE(blocks.count(c)) << fig << " " << c;
      std::set<size_t> groups;
      for (const auto& row : blocks.at(c)) {
        ASSERT_EQ(row.size(), 6u) << fig << " " << c;
        // A controller with no value at all keeps its legend entry through one row left of the
        // axis.
        if (row[0] < -1) {
          for (const std::string& o : objects) EXPECT_TRUE((*values)[c][o].empty()) << fig << c;
          continue;
        }
        // Each box sits within its object's group around the object's tic at 0, 1, ...
        const size_t g = static_cast<size_t>(std::lround(row[0]));
        ASSERT_LT(g, objects.size()) << fig << " " << c;
        EXPECT_LT(std::fabs(row[0] - g), 0.45) << fig << " " << c;
        groups.insert(g);
        const auto& v = (*values)[c][objects[g]];
        ASSERT_FALSE(v.empty()) << fig << " " << c << " " << objects[g];
        EXPECT_NEAR(row[3], median_of(v), 5e-5) << fig << " " << c << " " << objects[g];
        EXPECT_LE(row[1], row[2]);
        EXPECT_LE(row[2], row[3]);
        EXPECT_LE(row[3], row[4]);
        EXPECT_LE(row[4], row[5]);
      }
      // One box per object that has values, so each controller's boxes line up the same way.
      size_t with_values = 0;
      for (const std::string& o : objects) with_values += !(*values)[c][o].empty();
      EXPECT_EQ(groups.size(), with_values) << fig << " " << c;
    }
  }
  for (const auto& [fig, values] :
       {std::pair{"fig9_hist_probes", &probes}, std::pair{"fig9_hist_mu0", &mu0}}) {
    const auto blocks = controller_files(out / "plots", fig);
    ASSERT_EQ(blocks.size(), controllers.size()) << fig;
    for (const std::string& c : controllers) {
      size_t total = 0, counted = 0;
      for (const std::string& o : objects) total += (*values)[c][o].size();
      ASSERT_TRUE(blocks.count(c)) << fig << " " << c;
      for (const auto& row : blocks.at(c)) {
        ASSERT_EQ(row.size(), 3u) << fig << " " << c;
        counted += static_cast<size_t>(row[1]);
      }
      EXPECT_EQ(counted, total) << fig << " " << c << ": pooled over both objects";
    }
  }
  fs::remove_all(out);
}

TEST(Experiment, RefusesAnotherConfigurationOrALiveRunAndResumes) {
  const fs::path out = fresh_dir("refuse");
  ASSERT_EQ(run_binary(with({"experiment", "--out", out.string()}, kSmall)).code, 0);
  const std::string trials = slurp(out / "trials.csv"), results = slurp(out / "results.json");
  // Same folder, other configuration: refused, nothing changed.
  ProcessResult other = run_binary(
      with(with({"experiment", "--out", out.string(), "--resume"}, kSmall), {"--set", "seed=2"}));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("different configuration"), std::string::npos) << other.err;
  // Same configuration without --resume: refused.
  EXPECT_EQ(run_binary(with({"experiment", "--out", out.string()}, kSmall)).code, 2);
  // Lose the second half of the journal, cut inside a record (a torn write), and the final files;
  // --resume drops the torn record and redoes exactly the lost units.
  {
    const fs::path journal = out / ".state" / "journal";
    const std::string text = slurp(journal);
    ASSERT_GT(text.size(), 100u);
    fs::resize_file(journal, text.size() / 2 + 7);
  }
  fs::remove(out / "trials.csv");
  fs::remove(out / "results.json");
  ProcessResult resumed =
      run_binary(with({"experiment", "--out", out.string(), "--resume", "--json"}, kSmall));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(slurp(out / "trials.csv"), trials);
  EXPECT_EQ(slurp(out / "results.json"), results);
  const auto j = nlohmann::json::parse(resumed.out);
  EXPECT_GT(j["grasps_run"].get<int>(), 0);
  EXPECT_LT(j["grasps_run"].get<int>(), j["grasps"].get<int>());
  fs::remove_all(out);
}

// With two training passes (a checkpoint may fall in either) and test outliers.
TEST(Experiment, SurvivesSigkillAtRandomMomentsAndResumesByteIdentical) {
  const fs::path ref = fresh_dir("killref"), out = fresh_dir("kill");
  const std::vector<std::string> config =
      with(kSmall, {"--set", "crossval.train_passes=2", "--set", "crossval.test_outliers=0.3"});
  ASSERT_EQ(run_binary(with({"experiment", "--out", ref.string()}, config)).code, 0);
  const fs::path log =
      fs::temp_directory_path() / ("graspcue_kill_log_" + std::to_string(::getpid()));
  // Kill after increasing delays; each restart resumes what the previous one committed.
  int finished_code = -1;
  for (int attempt = 0; attempt < 12 && finished_code != 0; ++attempt) {
    std::vector<std::string> args = with({"experiment", "--out", out.string()}, config);
    if (fs::exists(out / "config.toml")) args.push_back("--resume");
    const pid_t pid = graspcue::testing::spawn_binary(args, log, log.string() + ".err");
    std::this_thread::sleep_for(std::chrono::milliseconds(300 + 250 * attempt));
    if (::kill(pid, SIGKILL) == 0) {
      const int code = graspcue::testing::wait_code(pid);
      if (code != 128 + SIGKILL) finished_code = code;
    } else {
      finished_code = graspcue::testing::wait_code(pid);
    }
  }
  if (finished_code != 0) {
    ProcessResult last =
        run_binary(with({"experiment", "--out", out.string(), "--resume"}, config));
    ASSERT_EQ(last.code, 0) << last.err;
  }
  for (const char* f : {"trials.csv", "results.json", "config.toml"}) {
    EXPECT_EQ(slurp(out / f), slurp(ref / f)) << f;
  }
  // Every JSON file in the folder parses (nothing half-written).
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.path().extension() == ".json") {
      EXPECT_NO_THROW(nlohmann::json::parse(slurp(e.path()))) << e.path();
    }
  }
  fs::remove_all(ref);
  fs::remove_all(out);
  fs::remove(log);
  fs::remove(log.string() + ".err");
}

TEST(Experiment, ShardsMergeToTheUnshardedRun) {
  const fs::path whole = fresh_dir("whole");
  ASSERT_EQ(run_binary(with({"experiment", "--out", whole.string()}, kSmall)).code, 0);
  std::vector<std::string> merge = {"merge", "--out", fresh_dir("merged").string()};
  std::vector<fs::path> parts;
  for (int i = 1; i <= 3; ++i) {
    const fs::path p = fresh_dir("part" + std::to_string(i));
    ProcessResult r = run_binary(
        with({"experiment", "--out", p.string(), "--shard", std::to_string(i) + "/3"}, kSmall));
    ASSERT_EQ(r.code, 0) << r.err;
    parts.push_back(p);
  }
  // Incomplete or mismatched sets of parts are refused.
  EXPECT_EQ(run_binary({"merge", "--out", fresh_dir("bad1").string(), parts[0].string(),
                        parts[1].string()})
                .code,
            2);
  const fs::path other = fresh_dir("other");
  ASSERT_EQ(run_binary(with(with({"experiment", "--out", other.string(), "--shard", "3/3"}, kSmall),
                            {"--set", "seed=5"}))
                .code,
            0);
  ProcessResult mixed = run_binary({"merge", "--out", fresh_dir("bad2").string(), parts[0].string(),
                                    parts[1].string(), other.string()});
  EXPECT_EQ(mixed.code, 2);
  EXPECT_NE(mixed.err.find("different configuration"), std::string::npos) << mixed.err;
  for (const auto& p : parts) merge.push_back(p.string());
  ProcessResult m = run_binary(merge);
  ASSERT_EQ(m.code, 0) << m.err;
  for (const char* f : {"trials.csv", "results.json", "config.toml"}) {
    EXPECT_EQ(slurp(fs::path(merge[2]) / f), slurp(whole / f)) << f;
  }
  for (const auto& p : parts) fs::remove_all(p);
  fs::remove_all(whole);
  fs::remove_all(other);
  fs::remove_all(merge[2]);
}

// With several training passes the same scene is trained on once per pass: the shards' rows
// differ by their pass, so merging them is no overlap and gives the unsharded run's bytes.
TEST(Experiment, ShardsOfSeveralTrainingPassesMergeToTheUnshardedRun) {
  const std::vector<std::string> two_passes = with(kSmall, {"--set", "crossval.train_passes=2"});
  const fs::path whole = fresh_dir("passes_whole"), merged = fresh_dir("passes_merged");
  ASSERT_EQ(run_binary(with({"experiment", "--out", whole.string()}, two_passes)).code, 0);
  std::vector<std::string> merge = {"merge", "--out", merged.string()};
  for (int i = 1; i <= 2; ++i) {
    const fs::path p = fresh_dir("passes_part" + std::to_string(i));
    ProcessResult r = run_binary(
        with({"experiment", "--out", p.string(), "--shard", std::to_string(i) + "/2"}, two_passes));
    ASSERT_EQ(r.code, 0) << r.err;
    merge.push_back(p.string());
  }
  ProcessResult m = run_binary(merge);
  ASSERT_EQ(m.code, 0) << m.err;
  // The run did train twice on each training scene (rows of passes 1 and 2).
  std::set<std::string> passes;
  for (const auto& row : read_csv(whole / "trials.csv")) {
    if (row.at("phase") == "train") passes.insert(row.at("train_pass"));
  }
  EXPECT_EQ(passes, (std::set<std::string>{"1", "2"}));
  for (const char* f : {"trials.csv", "results.json", "config.toml"}) {
    EXPECT_EQ(slurp(merged / f), slurp(whole / f)) << f;
  }
  for (size_t k = 3; k < merge.size(); ++k) fs::remove_all(merge[k]);
  fs::remove_all(whole);
  fs::remove_all(merged);
}

// Scenes with several objects (docs/physics.md, "Grasping in clutter"): every object of every
// scene is grasped once, largest first, with the hand centred on it; every controller meets the
// same object at the same place in the sequence; --jobs and shards change no byte.
const std::vector<std::string> kClutter = {
    "--set", "scene.objects=[\"box\",\"triangle\",\"cylinder\"]",
    "--set", "scene.trials_per_object=2",
    "--set", "scene.objects_per_scene=2",
    "--set", "grasp.hold_test=false",
    "--set", "render.spp=2",
    "--set", "render.width=160",
    "--set", "render.height=120"};

TEST(Experiment, ScenesWithSeveralObjectsGraspEachObjectOnceLargestFirst) {
  const fs::path a = fresh_dir("clutter1"), b = fresh_dir("clutter2");
  ProcessResult r1 = run_binary(with({"experiment", "--out", a.string(), "--jobs", "1"}, kClutter));
  ASSERT_EQ(r1.code, 0) << r1.err;
  ASSERT_EQ(run_binary(with({"experiment", "--out", b.string(), "--jobs", "2"}, kClutter)).code, 0);
  for (const char* f : {"trials.csv", "results.json", "report.html"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  }
  // Footprint areas (m^2) from the objects' dimensions: box 80 x 50 mm, cylinder 50 mm across,
  // triangle of 60 mm sides.
  const std::map<std::string, double> area = {{"box", 0.08 * 0.05},
                                              {"cylinder", M_PI * 0.025 * 0.025},
                                              {"triangle", std::sqrt(3.0) / 4 * 0.0036}};
  std::map<std::tuple<std::string, std::string, std::string>,
           std::vector<std::map<std::string, std::string>>>
      by_scene;
  for (const auto& row : read_csv(a / "trials.csv")) {
    by_scene[{row.at("phase"), row.at("controller"), row.at("trial")}].push_back(row);
    // Centred on the object it met (the parallax of an off-centre object stays below 1 cm).
    EXPECT_LT(std::stod(row.at("hand_center_error_m")), 0.01) << row.at("trial");
  }
  // 3 objects x 2 trials x 2 folds = 12 scenes; a test row per scene, object and controller
  // (vision, native2, native3), and per fold's training stream 6 scenes x 2 objects x 2 finger
  // counts.
  int test_rows = 0;
  std::map<std::pair<std::string, std::string>, std::string>
      met;  // (trial, scene_object) -> object
  for (const auto& [key, rows] : by_scene) {
    const bool train = std::get<0>(key) == "train";
    ASSERT_EQ(rows.size(), train ? 4u : 2u) << std::get<2>(key);
    if (!train) test_rows += 2;
    std::map<int, const std::map<std::string, std::string>*> grasp;
    for (const auto& row : rows) grasp[std::stoi(row.at("scene_grasp"))] = &row;
    ASSERT_EQ(grasp.size(), 2u);
    const auto& first = *grasp[0];
    const auto& second = *grasp[1];
    EXPECT_NE(first.at("object"), second.at("object"));
    EXPECT_NE(first.at("scene_object"), second.at("scene_object"));
    EXPECT_GT(area.at(first.at("object")), area.at(second.at("object"))) << "largest first";
    // Two objects 2 mm apart at least: their centres are further apart than 3 cm.
    EXPECT_GT(std::hypot(std::stod(first.at("object_x_m")) - std::stod(second.at("object_x_m")),
                         std::stod(first.at("object_y_m")) - std::stod(second.at("object_y_m"))),
              0.03);
    for (const auto* row : {&first, &second}) {
      const auto k = std::make_pair(std::get<2>(key), row->at("scene_object"));
      const std::string what = row->at("object") + "@" + row->at("object_x_m") + "," +
                               row->at("object_y_m") + "#" + row->at("scene_grasp");
      if (met.count(k)) {
        EXPECT_EQ(met[k], what) << "every controller meets the same object";
      }
      met[k] = what;
      EXPECT_GE(std::stoi(row->at("probes")), std::stoi(row->at("blocked_descents")));
    }
  }
  EXPECT_EQ(test_rows, 12 * 2 * 3);
  const std::string report = slurp(a / "report.html");
  EXPECT_NE(report.find("<h2>Scenes with several objects</h2>"), std::string::npos);
  // Example images come only from a scene's last grasp (the object alone on the table).
  if (report.find("Test scene") != std::string::npos) {
    EXPECT_NE(report.find("its last grasp"), std::string::npos);
  }
  const auto results = nlohmann::json::parse(slurp(a / "results.json"));
  ASSERT_EQ(results["scene_grasps"].size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(results["scene_grasps"][k]["objects_on_table"], 2 - k);
    for (const char* ctrl : {"vision", "native2", "native3"}) {
      EXPECT_EQ(results["scene_grasps"][k]["controllers"][ctrl]["trials"].get<int>() +
                    results["scene_grasps"][k]["controllers"][ctrl]["sim_warnings"].get<int>(),
                12)
          << ctrl;
    }
  }
  // Shards merge to the unsharded run.
  std::vector<std::string> merge = {"merge", "--out", fresh_dir("clutter_merged").string()};
  std::vector<fs::path> parts;
  for (int i = 1; i <= 2; ++i) {
    const fs::path p = fresh_dir("clutter_part" + std::to_string(i));
    ProcessResult r = run_binary(
        with({"experiment", "--out", p.string(), "--shard", std::to_string(i) + "/2"}, kClutter));
    ASSERT_EQ(r.code, 0) << r.err;
    parts.push_back(p);
    merge.push_back(p.string());
  }
  ASSERT_EQ(run_binary(merge).code, 0);
  for (const char* f : {"trials.csv", "results.json"}) {
    EXPECT_EQ(slurp(fs::path(merge[2]) / f), slurp(a / f)) << f;
  }
  for (const auto& p : parts) fs::remove_all(p);
  fs::remove_all(merge[2]);
  // Touching objects (scene.allow_contact) are grasped the same way: every object once, and no
  // simulation starts in a neighbour.
  const fs::path touching = fresh_dir("clutter_touching");
  ASSERT_EQ(
      run_binary(with(with({"experiment", "--out", touching.string()}, kClutter),
                      {"--set", "scene.allow_contact=true", "--set", "scene.trials_per_object=1"}))
          .code,
      0);
  std::map<std::pair<std::string, std::string>, std::set<std::string>> objects_met;
  for (const auto& row : read_csv(touching / "trials.csv")) {
    EXPECT_EQ(row.at("sim_warning"), "") << row.at("trial");
    objects_met[{row.at("controller") + row.at("phase"), row.at("trial")}].insert(
        row.at("scene_object"));
  }
  ASSERT_FALSE(objects_met.empty());
  for (const auto& [key, met] : objects_met) EXPECT_EQ(met.size(), 2u) << key.second;
  fs::remove_all(touching);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Experiment, BadInputIsRefusedBeforeAnyOutput) {
  const fs::path out = fresh_dir("bad");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--set", "no.such.key=1"},
           {"--set", "scene.objects=[\"boxx\"]"},
           {"--set", "scene.objects=[\"/no/such/mesh.obj\"]"},
           // line contact from 4.5 cm up: above the 4 cm box
           {"--set", "grasp.tip_height_m=0.055"},
           {"--shard", "4/3"},
           {"--shard", "x"},
           {"--jobs", "0"},
           {"--set", "scene.objects_per_scene=2", "--set", "crossval.test_outliers=0.1"},
           {"--set", "scene.grasp_order=\"random\""},
           {"--render-cache", "/dev/null/cache"}}) {
    ProcessResult r = run_binary(with({"experiment", "--out", out.string()}, args));
    EXPECT_EQ(r.code, 2) << args[1] << ": " << r.err;
    EXPECT_EQ(graspcue::testing::count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args[1] << ": no output folder for bad input";
  }
}

}  // namespace
