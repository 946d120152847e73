// Benchmarks of the learning module (numbers in docs/performance.md, learning section):
//   BM_FitMixtureIcl        K = 1..5 with ICL on 200 angles (target < 5 ms)
//   BM_Reestimate500x200    re-estimating 500 features x 200 instances on 2 threads (< 1 s)
//   BM_Ksd10k               KSD threshold of 10,000 instances (< 1 ms)
//   BM_NearestImagesMu0     the finger choice's E^[M0] from the 5 nearest of F x N observations
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <optional>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/ks.h"
#include "learning/learner.h"
#include "learning/mixture.h"

namespace gl = graspcue::learning;
using graspcue::Purpose;
using graspcue::Rng;

namespace {

// Wrapped normal noise is close enough to von Mises for timing purposes.
std::vector<double> three_mode_angles(int n, uint64_t seed) {
  Rng rng(seed, 0, Purpose::kTest, 0);
  const double mu[] = {350, 100, 220}, sd[] = {7, 12, 15};
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const int k = static_cast<int>(rng.below(3));
    out.push_back(graspcue::wrap_deg(mu[k] + sd[k] * rng.normal()));
  }
  return out;
}

void BM_FitMixtureIcl(benchmark::State& state) {
  const std::vector<double> data = three_mode_angles(200, 1);
  gl::MixtureOptions opts;  // kmax 5, every K tried (the CLI's setting)
  for (auto _ : state) {
    gl::MixtureFit fit = gl::fit_mixture(data, opts);
    benchmark::DoNotOptimize(fit.loglik);
  }
}
BENCHMARK(BM_FitMixtureIcl)->Unit(benchmark::kMillisecond);

void BM_FitMixtureIclUniform(benchmark::State& state) {
  Rng rng(2, 0, Purpose::kTest, 0);
  std::vector<double> data;
  for (int i = 0; i < 200; ++i) data.push_back(360 * rng.uniform());
  gl::MixtureOptions opts;
  for (auto _ : state) {
    gl::MixtureFit fit = gl::fit_mixture(data, opts);
    benchmark::DoNotOptimize(fit.loglik);
  }
}
BENCHMARK(BM_FitMixtureIclUniform)->Unit(benchmark::kMillisecond);

// The models below add their features before any grasp, so feature i has id i.
gl::Responses by_id(const gl::FingerModel& /*model*/, const std::vector<gl::FeatureResponse>& r) {
  gl::Responses out;
  for (size_t i = 0; i < r.size(); ++i) out[static_cast<int>(i)] = r[i];
  return out;
}

// 500 features, 200 instances: one object type in half the trials; a quarter of the features
// respond to it consistently (strong, theta_f = yaw + c), the rest are noise. With
// `configuration`, every response has a location on the table and every grasp a configuration
// (docs/learning.md, "The configuration"): the records' fits are then part of the re-estimation.
gl::FingerModel make_model(int features, int instances, bool configuration = false) {
  gl::LearnerOptions opts;
  opts.prune_unused_after = 10000000;  // the synthetic grasps name no feature: keep them all
  gl::FingerModel model(2, opts);
  for (int f = 0; f < features; ++f) model.add_feature({{"f", f}});
  Rng rng(7, 0, Purpose::kTest, 1);
  gl::Recommendation exact;  // marks each grasp as correctly predicted: no re-estimation inside
  exact.has_value = true;
  for (int t = 0; t < instances; ++t) {
    const bool target = rng.uniform() < 0.5;
    const double yaw = 360 * rng.uniform();
    const double theta_hand = graspcue::wrap_deg(yaw + 30);
    std::vector<gl::FeatureResponse> resp(features);
    for (int f = 0; f < features; ++f) {
      if (f % 4 == 0 && target) {
        resp[f] = {0.8 + 0.2 * rng.uniform(), yaw + 10.0 * f + 3 * rng.normal()};
      } else {
        resp[f] = {0.7 * rng.uniform(), 360 * rng.uniform()};
      }
      if (configuration) {
        resp[f].x_m = 0.1 * rng.uniform() - 0.05;
        resp[f].y_m = 0.1 * rng.uniform() - 0.05;
      }
    }
    exact.theta_hand_deg = theta_hand;
    Rng r2(7, t, Purpose::kTest, 2);
    std::optional<gl::GraspConfiguration> config;
    if (configuration) {
      config = gl::GraspConfiguration{0.01 * rng.normal(),
                                      0.01 * rng.normal(),
                                      {theta_hand, graspcue::wrap_deg(theta_hand + 180)}};
    }
    model.learn(by_id(model, resp), theta_hand, 0.1, exact, r2, std::nullopt, config);
  }
  return model;
}

// The machine is shared: besides wall time (real_time) this reports the CPU time of all threads
// of the process per iteration (process_cpu_ms), which the load of other processes does not
// inflate.
// Arguments: threads, and 1 to record configurations (0: orientation only, as the paper).
void BM_Reestimate500x200(benchmark::State& state) {
  const gl::FingerModel base = make_model(500, 200, state.range(1) != 0);
  double cpu_ms = 0;
  for (auto _ : state) {
    state.PauseTiming();
    gl::FingerModel m = base;
    m.set_max_threads(static_cast<int>(state.range(0)));
    const std::clock_t c0 = std::clock();
    state.ResumeTiming();
    m.reestimate_all();
    benchmark::DoNotOptimize(m.num_features());
    state.PauseTiming();
    cpu_ms += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    state.ResumeTiming();
  }
  state.counters["process_cpu_ms"] = cpu_ms / static_cast<double>(state.iterations());
}
// One recommendation of the re-estimated model on an image where every consistent feature fires;
// argument 1: with locations and configurations, so that the recommending mode's configuration
// is fitted too (docs/learning.md, "The configuration"); 2: the same, combining every firing
// feature's configuration (learning.configuration_combine = "precision"): all 125 consistent
// features predict the same theta_h here, so all 125 are fitted, the worst case.
void BM_Recommend500x200(benchmark::State& state) {
  gl::FingerModel built = make_model(500, 200, state.range(0) != 0);
  gl::LearnerOptions o = built.options();
  if (state.range(0) == 2) o.configuration_combine = gl::ConfigurationCombine::kPrecision;
  gl::FingerModel m = gl::FingerModel::from_json(built.to_json(), o);
  m.reestimate_all();
  std::vector<gl::FeatureResponse> r(500, {0.1, 0.0, 0.0, 0.0});
  for (int f = 0; f < 500; f += 4) r[f] = {0.95, 10.0 * f, 0.01, 0.02};
  const gl::Responses responses = by_id(m, r);
  for (auto _ : state) {
    const gl::Recommendation rec = m.recommend(responses);
    benchmark::DoNotOptimize(rec.theta_hand_deg);
  }
}
BENCHMARK(BM_Recommend500x200)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_Reestimate500x200)
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Ksd10k(benchmark::State& state) {
  Rng rng(3, 0, Purpose::kTest, 0);
  std::vector<double> s(10000);
  std::vector<bool> c(10000);
  for (int i = 0; i < 10000; ++i) {
    c[i] = rng.uniform() < 0.4;
    s[i] = std::round((c[i] ? 0.3 + 0.7 * rng.uniform() : rng.uniform()) * 1000) / 1000;
  }
  for (auto _ : state) {
    gl::KsThreshold k = gl::ks_threshold(s, c);
    benchmark::DoNotOptimize(k.distance);
  }
}
BENCHMARK(BM_Ksd10k)->Unit(benchmark::kMicrosecond);

// One finger model's nearest-images E^[M0] (learning.finger_neighbours = 5): one pass over every
// feature's observations. Args: features, grasps.
void BM_NearestImagesMu0(benchmark::State& state) {
  const int features = static_cast<int>(state.range(0));
  const gl::FingerModel model = make_model(features, static_cast<int>(state.range(1)));
  Rng rng(11, 0, Purpose::kTest, 0);
  std::vector<gl::FeatureResponse> query(features);
  for (auto& r : query) r = {rng.uniform(), 360 * rng.uniform()};
  const gl::Responses responses = by_id(model, query);
  double mu0 = 0;
  for (auto _ : state) {
    mu0 = model.nearest_images_mu0(responses, 5);
    benchmark::DoNotOptimize(&mu0);
  }
  state.counters["mu0"] = mu0;
}
BENCHMARK(BM_NearestImagesMu0)->Args({200, 240})->Args({500, 2000})->Unit(benchmark::kMicrosecond);

}  // namespace
