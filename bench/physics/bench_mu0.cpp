// mu0 cost (issue 3: 3 contacts under 5 microseconds). Reproduce with
//   cmake --build build --target bench_physics_mu0 && build/bench/physics/bench_physics_mu0
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "physics/mu0.h"

namespace graspcue::physics {
namespace {

// A pool of contact sets around an object centre, normals roughly inward: the mix a grasp
// controller produces.
std::vector<std::vector<ContactPoint>> random_sets(int count, int contacts) {
  std::vector<std::vector<ContactPoint>> sets;
  for (int s = 0; s < count; ++s) {
    Rng rng(7, s, Purpose::kTest, contacts);
    std::vector<ContactPoint> c;
    for (int i = 0; i < contacts; ++i) {
      const double a = 2.0 * 3.14159265358979 * i / contacts + rng.uniform(-0.5, 0.5);
      const Eigen::Vector3d p(0.03 * std::cos(a), 0.03 * std::sin(a), rng.uniform(0.01, 0.03));
      const Eigen::Vector3d n(-std::cos(a + rng.uniform(-0.4, 0.4)),
                              -std::sin(a + rng.uniform(-0.4, 0.4)), rng.uniform(-0.1, 0.1));
      c.push_back({p, n});
    }
    sets.push_back(c);
  }
  return sets;
}

void run(benchmark::State& state, int contacts) {
  const auto sets = random_sets(1024, contacts);
  size_t i = 0;
  int feasible = 0;
  for (auto _ : state) {
    const Mu0Result r = compute_mu0(sets[i++ & 1023]);
    feasible += r.feasible;
    benchmark::DoNotOptimize(r.mu0);
  }
  state.counters["feasible_share"] =
      benchmark::Counter(feasible, benchmark::Counter::kAvgIterations);
}

void BM_Mu0_ThreeContacts(benchmark::State& state) { run(state, 3); }
void BM_Mu0_TwoContacts(benchmark::State& state) { run(state, 2); }

// The box with a thumb on one face and two fingers on the neighbouring faces (mu0 = tan 30).
void BM_Mu0_BoxThumbTwoFingers(benchmark::State& state) {
  const std::vector<ContactPoint> c = {{{-0.04, 0.0, 0.02}, {1, 0, 0}},
                                       {{0.01, 0.025, 0.02}, {0, -1, 0}},
                                       {{0.01, -0.025, 0.02}, {0, 1, 0}}};
  for (auto _ : state) benchmark::DoNotOptimize(compute_mu0(c).mu0);
}

// Degenerate sets that fall back to the numeric search over one free angle.
void BM_Mu0_CollinearFallback(benchmark::State& state) {
  const std::vector<ContactPoint> c = {{{-0.03, 0, 0}, {0.866, -0.5, 0}},
                                       {{0.0, 0, 0}, {0, 1, 0}},
                                       {{0.03, 0, 0}, {-0.866, -0.5, 0}}};
  for (auto _ : state) benchmark::DoNotOptimize(compute_mu0(c).mu0);
}
void BM_Mu0_EquilateralFallback(benchmark::State& state) {
  std::vector<ContactPoint> c;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / 3.0;
    c.push_back({{0.02 * std::cos(a), 0.02 * std::sin(a), 0.02}, {-std::cos(a), -std::sin(a), 0}});
  }
  for (auto _ : state) benchmark::DoNotOptimize(compute_mu0(c).mu0);
}

BENCHMARK(BM_Mu0_ThreeContacts);
BENCHMARK(BM_Mu0_CollinearFallback);
BENCHMARK(BM_Mu0_EquilateralFallback);
BENCHMARK(BM_Mu0_TwoContacts);
BENCHMARK(BM_Mu0_BoxThumbTwoFingers);

}  // namespace
}  // namespace graspcue::physics
