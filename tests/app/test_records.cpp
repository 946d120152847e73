#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
}

}  // namespace
}  // namespace graspcue::app
