// The paper's section 5 claims on longer runs (label "slow"; scripts/reproduce.sh runs them).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using graspcue::testing::run_binary;
using graspcue::testing::slurp;

nlohmann::json run(const std::string& name, const std::vector<std::string>& sets) {
  const fs::path out =
      fs::temp_directory_path() / ("graspcue_repro_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::vector<std::string> args = {"experiment", "--out", out.string(), "--jobs", "2"};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  auto r = run_binary(args);
  EXPECT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  fs::remove_all(out);
  return j;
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

}  // namespace
