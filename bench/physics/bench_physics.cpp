// Physics benchmarks (docs/performance.md, physics section):
//  - BM_GraspTrial: one complete grasp trial (world build, probes, squeeze, lift, hold) per
//    built-in object and finger count, from a fixed start 41 deg away from the object's frame.
//    Counters: sim_steps and probes per trial, steps_per_s.
//  - BM_GraspTrialNoHold: the same trial with grasp.hold_test = false (it ends at the last probe:
//    the claim runs of scripts/reproduce.sh), to compare BM_Oracle with.
//  - BM_RawStep: Bullet's stepSimulation alone on the same bodies (hand, arm, table, object) with
//    the fingers squeezing the object, no controller and no queries: the cost of a loaded step.
//  - BM_GraspOverhead: the trial again, timing the calls to stepSimulation inside it; the
//    counter overhead = trial time / time inside Bullet (1.0 = no controller cost at all), and
//    health_pct = the share of the trial spent in the per-step health checks (sim_health.h), in %.
//  - BM_ConvexDecomposition: decomposing the U block of the tests (6 x 5 x 3 cm,
//    tests/support/cell_solid.h) tessellated into cells of 1/r cm (r = range(0); triangles grow as
//    r^2), straight or turned 30 degrees (range(1)); once per object and run. Counters: triangles,
//    parts, parts_volume (m^3), excess_pct.
//  - BM_GraspDecomposedMesh: a grasp trial of that U block (r = 1), as BM_GraspTrial, with its
//    surface (the decomposition) built once outside the loop, as a run does.
//  - BM_OraclePlacement: the configuration oracle's finger placement (best_finger_placement)
//    from the first best orientation, per built-in object and finger count: what scoring a grasp
//    that started from a recommended configuration adds beside a second BM_Oracle scan.
//  - BM_Oracle: the scoring oracle (oracle.h) of one prediction per built-in object and finger
//    count, hand 1 mm off the object's centre: what scoring adds to a trial (compare with
//    BM_GraspTrial of the same object and fingers).
#include <benchmark/benchmark.h>

#include <chrono>
#include <optional>
#include <string>

#include "core/object.h"
#include "physics/convex_hull.h"
#include "physics/grasp.h"
#include "physics/hand_sim.h"
#include "physics/object_surface.h"
#include "physics/oracle.h"
#include "tests/support/cell_solid.h"

namespace graspcue::physics {
namespace {

const char* kObjects[] = {"box", "cube", "triangle", "cylinder"};

void BM_ConvexDecomposition(benchmark::State& state) {
  const TriangleMesh mesh =
      testing::u_block_mesh(static_cast<int>(state.range(0)), state.range(1) ? 30.0 : 0.0);
  Decomposition d;
  for (auto _ : state) {
    d = decompose_convex(mesh);
    benchmark::DoNotOptimize(d);
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["parts"] = static_cast<double>(d.parts.size());
  state.counters["parts_volume"] = d.parts_volume;  // m^3; 7.2e-5 exactly when the cuts are exact
  state.counters["excess_pct"] = 100.0 * (d.parts_volume / d.mesh_volume - 1.0);
}
BENCHMARK(BM_ConvexDecomposition)->ArgsProduct({{1, 4, 16}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_GraspDecomposedMesh(benchmark::State& state) {
  auto u = std::make_shared<ObjectModel>();
  u->kind = ShapeKind::kMesh;
  u->name = "u_block";
  u->mesh = testing::u_block_mesh(1, 0.0);
  u->size = Eigen::Vector3d(0.06, 0.05, 0.03);
  u->mass_kg = mesh_volume(u->mesh) * 600.0;
  GraspRequest req;
  req.object = u;
  req.fingers = 2;
  req.initial_orientation_deg = 41.0;
  req.surface = build_object_surface(*u);  // the decomposition, once
  const GraspOptions options;
  GraspResult r;
  for (auto _ : state) {
    r = run_grasp(req, options);
    benchmark::DoNotOptimize(r.sim_steps);
  }
  state.counters["sim_steps"] = static_cast<double>(r.sim_steps);
  state.counters["probes"] = r.probes;
  state.SetLabel(r.stable ? "stable" : "unstable");
}
BENCHMARK(BM_GraspDecomposedMesh)->Unit(benchmark::kMillisecond);

void grasp_trial(benchmark::State& state, const GraspOptions& options) {
  const std::string name = kObjects[state.range(0)];
  GraspRequest req;
  req.object = make_builtin_object(name);
  req.fingers = static_cast<int>(state.range(1));
  req.initial_orientation_deg = 41.0;
  GraspResult r;
  for (auto _ : state) {
    r = run_grasp(req, options);
    benchmark::DoNotOptimize(r.sim_steps);
  }
  state.counters["sim_steps"] = static_cast<double>(r.sim_steps);
  state.counters["probes"] = r.probes;
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(r.sim_steps) * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(name + "/" + std::to_string(req.fingers) +
                 (!r.hold_tested ? ""
                  : r.stable     ? " stable"
                                 : " unstable"));
}

void BM_GraspTrial(benchmark::State& state) { grasp_trial(state, GraspOptions{}); }

void BM_GraspTrialNoHold(benchmark::State& state) {
  GraspOptions options;
  options.hold_test = false;
  grasp_trial(state, options);
}

void BM_RawStep(benchmark::State& state) {
  const std::string name = kObjects[state.range(0)];
  const ObjectPtr object = make_builtin_object(name);
  const ObjectSurface surface(*object);
  const GraspOptions options;
  HandSimSetup setup;
  setup.world = {object.get(), &surface, {}, {}};
  setup.hand = hand_start(Eigen::Vector2d::Zero(), 41.0, static_cast<int>(state.range(1)),
                          std::nullopt, options);
  constexpr int64_t kSteps = 1000;  // the world build (~0.1 ms) is then negligible
  for (auto _ : state) benchmark::DoNotOptimize(raw_step_world(setup, options, kSteps, true));
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(kSteps) * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(name + "/" + std::to_string(state.range(1)));
}

void BM_GraspOverhead(benchmark::State& state) {
  const std::string name = kObjects[state.range(0)];
  GraspRequest req;
  req.object = make_builtin_object(name);
  req.fingers = static_cast<int>(state.range(1));
  req.initial_orientation_deg = 41.0;
  const GraspOptions options;
  double total = 0, inside = 0, health = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    double bullet = 0, checks = 0;
    benchmark::DoNotOptimize(run_grasp_profiled(req, options, &bullet, &checks).sim_steps);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    inside += bullet;
    health += checks;
  }
  state.counters["overhead"] = inside > 0 ? total / inside : 0.0;
  state.counters["health_pct"] = total > 0 ? 100.0 * health / total : 0.0;
  state.SetLabel(name + "/" + std::to_string(req.fingers));
}

void ObjectsAndFingers(benchmark::internal::Benchmark* b) {
  for (int o = 0; o < 4; ++o) {
    for (int f : {2, 3}) b->Args({o, f});
  }
}

// The scoring oracle's scene of both oracle benchmarks: the object of argument 0 at one pose, the
// hand 1 mm off its centre with argument 1's fingers.
struct OracleScene {
  std::string name;
  ObjectSurface surface;
  Pose2D pose{0.01, -0.005, 17.0};
  OracleHand hand;
  explicit OracleScene(const benchmark::State& state)
      : name(kObjects[state.range(0)]), surface(*make_builtin_object(name)) {
    hand.center_xy = Eigen::Vector2d(pose.x + 0.001, pose.y);
    hand.fingers = static_cast<int>(state.range(1));
  }
};

void BM_Oracle(benchmark::State& state) {
  const OracleScene scene(state);
  const auto& [name, surface, pose, hand] = scene;
  OrientationOracle o;
  for (auto _ : state) {
    o = orientation_oracle(surface, pose, hand);
    benchmark::DoNotOptimize(o.mu0_min);
  }
  state.counters["optima"] = static_cast<double>(o.optima_deg.size());
  state.SetLabel(name + "/" + std::to_string(hand.fingers) + (o.all_optimal ? " all" : ""));
}

void BM_OraclePlacement(benchmark::State& state) {
  const OracleScene scene(state);
  const auto& [name, surface, pose, hand] = scene;
  const OrientationOracle o = orientation_oracle(surface, pose, hand);
  const double start = o.optima_deg.empty() ? 0.0 : o.optima_deg.front();
  double mu0 = 0;
  for (auto _ : state) {
    const std::optional<FingerPlacement> p = best_finger_placement(surface, pose, hand, start);
    mu0 = p ? p->mu0 : -1;
    benchmark::DoNotOptimize(mu0);
  }
  state.counters["mu0"] = mu0;
  state.SetLabel(name + "/" + std::to_string(hand.fingers));
}

BENCHMARK(BM_GraspTrial)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OraclePlacement)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraspTrialNoHold)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Oracle)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawStep)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraspOverhead)->Apply(ObjectsAndFingers)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace graspcue::physics
