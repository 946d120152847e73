#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/lib/outputs.h"
#include "app/lib/records.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

TrialRecord sample() {
  TrialRecord r;
  r.fold = 1;
  r.phase = "test";
  r.trial = 17;
  r.controller = "vision";
  r.object = "meshes/odd, \"name\".obj";  // needs quoting
  r.object_x_m = -0.012345;
  r.object_y_m = 0.0199;
  r.object_yaw_deg = 359.9999;
  r.fingers = 3;
  r.initial_orientation_deg = 12.5;
  r.recommended_orientation_deg = 12.5;
  r.final_orientation_deg = 14.25;
  r.error_deg = 1.75;
  r.correct = true;
  r.mu0 = 0.012;
  r.probes = 2;
  r.stable = true;
  r.feature_id = 4;
  r.model_features = 30;
  r.sim_steps = 1234;
  return r;
}

TEST(Records, RowRoundTripsThroughTheParser) {
  const TrialRecord r = sample();
  const std::string row = trials_csv_row(r);
  const TrialRecord back = parse_trials_csv_row(row, "test");
  EXPECT_EQ(trials_csv_row(back), row);
  EXPECT_EQ(back.object, r.object);
  EXPECT_EQ(back.correct, r.correct);
  TrialRecord empty = sample();
  empty.recommended_orientation_deg.reset();
  empty.error_deg.reset();
  empty.correct.reset();
  empty.mu0.reset();
  EXPECT_EQ(trials_csv_row(parse_trials_csv_row(trials_csv_row(empty), "t")),
            trials_csv_row(empty));
}

// grasp.hold_test = false: `stable` is written empty, read back as not measured, and the stable
// fraction counts only the rows that measured it (null when none did).
TEST(Records, UnmeasuredStabilityIsEmptyAndLeftOutOfTheStableFraction) {
  TrialRecord r = sample();
  r.stable_measured = false;
  const std::string row = trials_csv_row(r);
  const TrialRecord back = parse_trials_csv_row(row, "t");
  EXPECT_FALSE(back.stable_measured);
  EXPECT_EQ(trials_csv_row(back), row);
  EXPECT_NE(row.find(",2,,0,"), std::string::npos) << row;  // probes 2, stable empty, outlier 0
  EXPECT_TRUE(parse_trials_csv_row(trials_csv_row(sample()), "t").stable_measured);

  std::vector<TrialRecord> rows(3, sample());
  rows[0].stable = true;
  rows[1].stable = false;
  rows[2].stable = true;  // not measured: must not count either way
  rows[2].stable_measured = false;
  std::vector<const TrialRecord*> p;
  for (const auto& x : rows) p.push_back(&x);
  EXPECT_DOUBLE_EQ(controller_stats(p)["stable_fraction"].get<double>(), 0.5);
  EXPECT_EQ(controller_stats({&rows[2]})["stable_fraction"], nlohmann::json(nullptr));
}

TEST(Records, SimWarningIsTheLastColumnAndRoundTrips) {
  const std::string header = trials_csv_header();
  const std::string tail =
      ",new_features,oracle_optima,oracle_mu0,train_pass,scene_object,scene_grasp,blocked_"
      "descents,recommended_offset_x_m,recommended_offset_y_m,final_offset_x_m,final_offset_y_m,"
      "best_offset_x_m,best_offset_y_m,recommended_azimuth_0_deg,recommended_azimuth_1_deg,"
      "recommended_azimuth_2_deg,final_"
      "azimuth_0_deg,final_azimuth_1_deg,final_azimuth_2_deg,best_azimuth_0_deg,best_azimuth_1_"
      "deg,best_azimuth_2_deg,sim_warning\n";
  ASSERT_GE(header.size(), tail.size());
  EXPECT_EQ(header.substr(header.size() - tail.size()), tail);
  TrialRecord r = sample();
  const std::string healthy = trials_csv_row(r);
  // new_features 0, no oracle, a test row (no pass), the scene's only object at its first grasp,
  // no neighbour met, no recommended configuration, the hand ended on the servoing centre with no
  // complete contacts, no oracle position, no warning
  const std::string expected_tail = ",0,,,,0,0,0,,,0.000000,0.000000,,,,,,,,,,,,\n";
  EXPECT_EQ(healthy.substr(healthy.size() - expected_tail.size()), expected_tail);
  r.phase = "train";
  r.train_pass = 2;
  EXPECT_EQ(parse_trials_csv_row(trials_csv_row(r), "test").train_pass, 2);
  r.scene_object = 2;
  r.scene_grasp = 1;
  r.blocked_descents = 3;
  const TrialRecord clutter = parse_trials_csv_row(trials_csv_row(r), "test");
  EXPECT_EQ(clutter.scene_object, 2);
  EXPECT_EQ(clutter.scene_grasp, 1);
  EXPECT_EQ(clutter.blocked_descents, 3);
  r.scene_object = 0;
  r.scene_grasp = 0;
  r.blocked_descents = 0;
  r.phase = "test";
  r.train_pass = 0;
  r.sim_warning = "runaway at step 41: object speed 20, then more \"quoted\"";
  const std::string row = trials_csv_row(r);
  const TrialRecord back = parse_trials_csv_row(row, "test");
  EXPECT_EQ(back.sim_warning, r.sim_warning);
  EXPECT_EQ(trials_csv_row(back), row);
  // A row without the column (one field short) is malformed.
  std::string short_row = trials_csv_row(sample());
  short_row.erase(short_row.size() - 2);  // drop ",\n"
  EXPECT_THROW(parse_trials_csv_row(short_row, "t"), BadInput);
}

// The configuration columns (docs/learning.md, "The configuration") print and parse back.
TEST(Records, ConfigurationColumnsRoundTrip) {
  TrialRecord r = sample();
  r.recommended_offset_x_m = 0.0125;
  r.recommended_offset_y_m = -0.003;
  r.final_offset_x_m = 0.011;
  r.final_offset_y_m = -0.0025;
  r.best_offset_x_m = 0.0004;
  r.best_offset_y_m = -0.0281;
  r.recommended_azimuth_deg = {10.0, 190.0, std::nullopt};
  r.final_azimuth_deg = {12.5, 191.25, std::nullopt};
  r.best_azimuth_deg = {8.0, 187.5, std::nullopt};
  const std::string row = trials_csv_row(r);
  EXPECT_NE(
      row.find(
          ",0.012500,-0.003000,0.011000,-0.002500,0.000400,-0.028100,10.0000,190.0000,,12.5000,"
          "191.2500,,8.0000,187.5000,,"),
      std::string::npos)
      << row;
  const TrialRecord back = parse_trials_csv_row(row, "test");
  EXPECT_EQ(back.recommended_offset_x_m, r.recommended_offset_x_m);
  EXPECT_EQ(back.best_offset_x_m, r.best_offset_x_m);
  EXPECT_EQ(back.best_offset_y_m, r.best_offset_y_m);
  EXPECT_EQ(back.recommended_azimuth_deg, r.recommended_azimuth_deg);
  EXPECT_EQ(back.final_azimuth_deg, r.final_azimuth_deg);
  EXPECT_EQ(back.best_azimuth_deg, r.best_azimuth_deg);
  EXPECT_EQ(trials_csv_row(back), row);
}

// The recommended azimuths against the oracle's placement: the worst finger, across 0/360.
TEST(Records, AzimuthErrorIsTheWorstFingersDistanceToThePlacement) {
  TrialRecord r = sample();
  EXPECT_FALSE(recommended_azimuth_error_deg(r));  // neither
  r.recommended_azimuth_deg = {358.0, 170.0, std::nullopt};
  EXPECT_FALSE(recommended_azimuth_error_deg(r));  // no placement
  r.best_azimuth_deg = {3.0, 181.0, std::nullopt};
  EXPECT_NEAR(*recommended_azimuth_error_deg(r), 11.0, 1e-12);  // 5 and 11 degrees
  r.best_azimuth_deg[2] = 300.0;  // a third finger the recommendation lacks
  EXPECT_FALSE(recommended_azimuth_error_deg(r));
  std::vector<TrialRecord> rows(3, sample());
  for (TrialRecord& x : rows) {
    x.recommended_azimuth_deg = {10.0, 190.0, std::nullopt};
    x.best_azimuth_deg = {10.0, 190.0, std::nullopt};
  }
  rows[1].best_azimuth_deg[0] = 14.0;   // 4
  rows[2].best_azimuth_deg[1] = 170.0;  // 20
  const auto c = controller_stats({&rows[0], &rows[1], &rows[2]});
  EXPECT_NEAR(c["recommended_azimuth_error_median_deg"].get<double>(), 4.0, 1e-9);
  EXPECT_EQ(controller_stats({&r})["recommended_azimuth_error_median_deg"],
            nlohmann::json(nullptr));
}

TEST(Records, OracleColumnsRoundTrip) {
  const std::string header = trials_csv_header();
  EXPECT_NE(header.find(",error_deg,correction_deg,correct,"), std::string::npos);
  TrialRecord r = sample();
  r.error_deg = 2.0;
  r.correction_deg = 0.25;
  r.correct = true;
  r.oracle_optima = 4;
  r.oracle_mu0 = 0.0125;
  const TrialRecord back = parse_trials_csv_row(trials_csv_row(r), "test");
  EXPECT_EQ(back.correction_deg, std::optional<double>(0.25));
  EXPECT_EQ(back.oracle_optima, std::optional<int>(4));
  EXPECT_FALSE(back.oracle_all_optimal);
  EXPECT_EQ(back.oracle_mu0, std::optional<double>(0.0125));
  // Every orientation optimal: the prediction fields are empty and the oracle says "all".
  TrialRecord c = sample();
  c.error_deg.reset();
  c.correct.reset();
  c.oracle_all_optimal = true;
  const std::string row = trials_csv_row(c);
  EXPECT_NE(row.find(",all,"), std::string::npos);
  const TrialRecord cb = parse_trials_csv_row(row, "test");
  EXPECT_TRUE(cb.oracle_all_optimal);
  EXPECT_FALSE(cb.error_deg.has_value());
  EXPECT_FALSE(cb.correct.has_value());
  EXPECT_EQ(trials_csv_row(cb), row);
}

TEST(Records, ErrorStatsAreNullWhereEveryOrientationIsOptimalAndNameTheirPool) {
  TrialRecord box = sample();
  box.object = "box";
  box.error_deg = 4.0;
  box.correct = true;
  TrialRecord cyl = sample();
  cyl.object = "cylinder";
  cyl.error_deg.reset();
  cyl.correct.reset();
  cyl.oracle_all_optimal = true;
  EXPECT_TRUE(error_stats({&cyl, &cyl}).is_null());
  const nlohmann::json pooled = error_stats({&box, &cyl});
  EXPECT_EQ(pooled["trials"], 1);
  EXPECT_EQ(pooled["objects"], nlohmann::json::array({"box"}));
  EXPECT_EQ(pooled["median_error_deg"], 4.0);
}

TEST(Records, FuzzRegressionsAreRejectedOrRoundTrip) {
  const std::filesystem::path dir =
      std::filesystem::path(GRASPCUE_SOURCE_DIR) / "fuzz/regressions/fuzz_trials_csv";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    ++n;
    try {
      const TrialRecord r = parse_trials_csv_row(ss.str(), e.path().string());
      // Accepted input must print back to a row that parses to the same row.
      const std::string row = trials_csv_row(r);
      EXPECT_EQ(trials_csv_row(parse_trials_csv_row(row, "reprint")), row) << e.path();
    } catch (const BadInput&) {
    }
  }
  EXPECT_GE(n, 3);
}

TEST(Records, MalformedRowsAreBadInput) {
  std::string row = trials_csv_row(sample());
  EXPECT_THROW(parse_trials_csv_row("1,2,3", "t"), BadInput);
  std::string bad_phase = row;
  bad_phase.replace(bad_phase.find(",test,"), 6, ",tset,");
  EXPECT_THROW(parse_trials_csv_row(bad_phase, "t"), BadInput);
  std::string bad_int = row;
  bad_int.replace(bad_int.find(",17,"), 4, ",1e300,");
  EXPECT_THROW(parse_trials_csv_row(bad_int, "t"), BadInput);
}

TEST(Records, StatsOnKnownRows) {
  std::vector<TrialRecord> rows(4, sample());
  rows[0].error_deg = 1;
  rows[1].error_deg = 3;
  rows[2].error_deg = 20;
  rows[3].error_deg = 30;
  rows[2].correct = rows[3].correct = false;
  rows[0].probes = 1;
  rows[1].probes = 25;
  rows[2].mu0.reset();
  std::vector<const TrialRecord*> p;
  for (const auto& r : rows) p.push_back(&r);
  const auto e = error_stats(p);
  EXPECT_DOUBLE_EQ(e["median_error_deg"].get<double>(), 11.5);
  EXPECT_DOUBLE_EQ(e["correct_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(e["mean_abs_error_deg"].get<double>(), 13.5);
  const auto c = controller_stats(p);
  EXPECT_DOUBLE_EQ(c["single_probe_fraction"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(c["over20_fraction"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(c["infeasible_fraction"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(c["mu0_median"].get<double>(), 0.012);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4}, 0.9), 3.7);
  EXPECT_EQ(c["sim_warnings"].get<int>(), 0);
  EXPECT_EQ(c["trials"].get<int>(), 4);
}

// The hand position against the oracle's best: distances of 3-4-5 triangles, medians by hand.
TEST(Records, HandErrorsAreDistancesToTheBestPosition) {
  std::vector<TrialRecord> rows(3, sample());
  for (TrialRecord& r : rows) {
    r.best_offset_x_m = 0.01;
    r.best_offset_y_m = 0.02;
  }
  rows[0].final_offset_x_m = 0.01 + 0.003;  // 5 mm off
  rows[0].final_offset_y_m = 0.02 + 0.004;
  rows[1].final_offset_x_m = 0.01;  // on it
  rows[1].final_offset_y_m = 0.02;
  rows[2].final_offset_x_m = 0.01 - 0.006;  // 10 mm off
  rows[2].final_offset_y_m = 0.02 + 0.008;
  rows[1].recommended_offset_x_m = 0.01 + 0.012;  // 13 mm off (5-12-13)
  rows[1].recommended_offset_y_m = 0.02 - 0.005;
  std::vector<const TrialRecord*> p;
  for (const auto& r : rows) p.push_back(&r);
  const auto c = controller_stats(p);
  EXPECT_NEAR(c["final_hand_error_median_m"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(c["recommended_hand_error_median_m"].get<double>(), 0.013, 1e-12);
  // Without the oracle's position there is nothing to score.
  std::vector<TrialRecord> bare(1, sample());
  EXPECT_EQ(controller_stats({&bare[0]})["final_hand_error_median_m"], nlohmann::json(nullptr));
}

// Trials with a simulation warning are counted, and left out of the mu0 / probe statistics.
TEST(Records, WarnedTrialsAreCountedAndNotScored) {
  std::vector<TrialRecord> rows(4, sample());
  rows[0].mu0 = 0.01;
  rows[1].mu0 = 0.03;
  rows[2].mu0 = 0.9;  // a diverged simulation's numbers: must not count
  rows[2].probes = 40;
  rows[2].sim_warning = "non_finite at step 9: object velocity is nan";
  rows[3].mu0.reset();
  rows[3].probes = 1;
  rows[3].stable = false;
  rows[3].sim_warning = "left_table at step 50: object height above the table -0.1 m is below 0";
  std::vector<const TrialRecord*> p;
  for (const auto& r : rows) p.push_back(&r);
  const auto c = controller_stats(p);
  EXPECT_EQ(c["trials"].get<int>(), 2);
  EXPECT_EQ(c["sim_warnings"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(c["mu0_median"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(c["probes_median"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(c["single_probe_fraction"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(c["infeasible_fraction"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(c["stable_fraction"].get<double>(), 1.0);

  // results.json: at the top level and per controller and object.
  ExperimentConfig config;
  config.kind = ExperimentKind::kNative;
  config.scene.objects = {"box", "triangle"};
  config.compare.controllers = {Controller::kNative2, Controller::kNative3};
  std::vector<TrialRecord> records;
  for (int t = 0; t < 6; ++t) {
    TrialRecord r = sample();
    r.phase = "test";
    r.trial = t;
    r.controller = t < 4 ? "native2" : "native3";
    r.object = t % 2 ? "triangle" : "box";
    r.mu0 = 0.01 * (t + 1);
    if (t == 1 || t == 4) r.sim_warning = "runaway at step 3: object speed 9 m/s exceeds 5 m/s";
    records.push_back(r);
  }
  const nlohmann::json j = make_results(config, records);
  EXPECT_EQ(j["sim_warnings"].get<int>(), 2);
  const auto& n2 = j["controllers"]["native2"];
  EXPECT_EQ(n2["sim_warnings"].get<int>(), 1);
  EXPECT_EQ(n2["trials"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(n2["mu0_median"].get<double>(), 0.03);  // of 0.01, 0.03, 0.04
  EXPECT_EQ(n2["per_object"]["triangle"]["sim_warnings"].get<int>(), 1);
  EXPECT_EQ(n2["per_object"]["triangle"]["trials"].get<int>(), 1);
  EXPECT_EQ(n2["per_object"]["box"]["sim_warnings"].get<int>(), 0);
  const auto& n3 = j["controllers"]["native3"];
  EXPECT_EQ(n3["sim_warnings"].get<int>(), 1);
  EXPECT_EQ(n3["trials"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(n3["mu0_median"].get<double>(), 0.06);
}

}  // namespace
}  // namespace graspcue::app
