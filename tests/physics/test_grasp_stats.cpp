// Native-controller statistics over random starts and poses (slow; docs/physics.md "Measured
// behaviour" is this test's table). The checks are the paper's contrast and bounds like those
// of the planar prototype described there: where a zero-mu0 grasp exists (box/cube with 2 fingers,
// triangle with 3, cylinder) the controller gets close to it; where the best possible is tan 30 =
// 0.577 it cannot go below it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "core/object.h"
#include "core/rng.h"
#include "physics/grasp.h"

namespace graspcue::physics {
namespace {

struct Stats {
  double mu0_median = 0, mu0_p90 = 0;
  int probes_median = 0, probes_p90 = 0, probes_max = 0;
  double single = 0, stable = 0;
  int limit = 0;
};

Stats sweep(const std::string& name, int fingers, int trials) {
  const ObjectPtr object = make_builtin_object(name);
  std::vector<double> mu0;
  std::vector<int> probes;
  Stats s;
  for (int t = 0; t < trials; ++t) {
    GraspRequest req;
    req.object = object;
    req.fingers = fingers;
    req.initial_orientation_deg = 360.0 * Rng(1, t, Purpose::kNativeStart, fingers).uniform();
    Rng scene(1, t, Purpose::kScene);
    req.object_pose = {scene.uniform(-0.02, 0.02), scene.uniform(-0.02, 0.02),
                       scene.uniform(0, 360)};
    req.hand_center_xy = {req.object_pose.x, req.object_pose.y};
    req.trial = t;
    const GraspResult g = run_grasp(req, GraspOptions{});
    mu0.push_back(g.mu0 ? *g.mu0 : 1e9);
    probes.push_back(g.probes);
    s.single += g.probes == 1 ? 1.0 / trials : 0.0;
    s.stable += g.stable ? 1.0 / trials : 0.0;
    s.limit += g.hit_probe_limit;
  }
  std::sort(mu0.begin(), mu0.end());
  std::sort(probes.begin(), probes.end());
  s.mu0_median = mu0[trials / 2];
  s.mu0_p90 = mu0[(9 * trials) / 10];
  s.probes_median = probes[trials / 2];
  s.probes_p90 = probes[(9 * trials) / 10];
  s.probes_max = probes.back();
  std::printf("| %s / %d | %.3f | %.3f | %d | %d | %d | %.2f | %.2f |\n", name.c_str(), fingers,
              s.mu0_median, s.mu0_p90, s.probes_median, s.probes_p90, s.probes_max, s.single,
              s.stable);
  return s;
}

constexpr int kTrials = 24;

TEST(GraspStatistics, GoodFingerCountsReachLowMu0) {
  for (const auto& [name, fingers] : std::vector<std::pair<std::string, int>>{
           {"box", 2}, {"cube", 2}, {"triangle", 3}, {"cylinder", 2}, {"cylinder", 3}}) {
    const Stats s = sweep(name, fingers, kTrials);
    SCOPED_TRACE(name + "/" + std::to_string(fingers));
    EXPECT_LT(s.mu0_median, 0.05);
    EXPECT_LT(s.mu0_p90, 0.1);
    EXPECT_GE(s.stable, 0.9);
    EXPECT_LE(s.probes_max, 20);
    EXPECT_EQ(s.limit, 0);
    if (name == "cylinder") {
      EXPECT_GE(s.single, 0.9);  // every start is already converged
    }
  }
}

TEST(GraspStatistics, WrongFingerCountsStayAboveTan30) {
  for (const auto& [name, fingers] :
       std::vector<std::pair<std::string, int>>{{"box", 3}, {"cube", 3}, {"triangle", 2}}) {
    const Stats s = sweep(name, fingers, kTrials);
    SCOPED_TRACE(name + "/" + std::to_string(fingers));
    EXPECT_GT(s.mu0_median, 0.5);
    EXPECT_LE(s.probes_max, 20);
  }
}

}  // namespace
}  // namespace graspcue::physics
