// A long online training stream through the trial pipeline (app/trial): box and triangle,
// fingers "choose" (both models learn from every scene), cheap rendering (1 sample per pixel),
// one core. Reports the process's peak resident memory and the CPU time per grasp of the first and
// the last tenth of the stream, so that growth of the learner (instances, features, KS tables and
// mixtures re-estimated over longer histories) shows as a ratio. Goal (docs/performance.md): peak
// under 400 MB and the last tenth within 1.5x of the first at 5,000 grasps.
//   bench_app_long_run --benchmark_filter=LongOnlineStream/5000
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <ctime>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "render/renderer.h"

namespace graspcue::app {
namespace {

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

void BM_LongOnlineStream(benchmark::State& state) {
  const int grasps = static_cast<int>(state.range(0));
  ExperimentConfig config;
  config.kind = ExperimentKind::kOnline;
  config.scene.objects = {"box", "triangle"};
  config.scene.trials_per_object = grasps / 4;  // two objects, two finger counts per scene
  config.render.spp = 1;
  config.render.threads = 1;
  const trial::TrialSetup setup = trial_setup(config);
  for (auto _ : state) {
    const render::Renderer renderer(config.render);
    const std::vector<Scene> scenes = plan_scenes(config);
    std::vector<ObjectPtr> objects;
    std::vector<std::shared_ptr<const physics::ObjectSurface>> surfaces;
    for (const std::string& name : config.scene.objects) {
      objects.push_back(make_builtin_object(name));
      surfaces.push_back(physics::build_object_surface(*objects.back()));
    }
    trial::LearnedModel model(config.learning);
    model.set_max_threads(1);
    const size_t tenth = scenes.size() / 10;
    double first = 0, last = 0;
    for (size_t i = 0; i < scenes.size(); ++i) {
      const Scene& s = scenes[i];
      const trial::TrialScene scene{static_cast<uint64_t>(config.seed), s.index,
                                    objects[s.object_index], s.pose, surfaces[s.object_index]};
      const double t0 = cpu_seconds();
      const trial::Observation obs = trial::observe(renderer, scene, setup.servo);
      const vision::ImagePlanes planes = trial::perceive(obs, setup.vision);
      for (int fingers : {2, 3}) {
        trial::run_training_trial(setup, scene, obs, planes, model, fingers,
                                  static_cast<uint64_t>(fingers));
      }
      const double dt = cpu_seconds() - t0;
      if (i < tenth) first += dt;
      if (i >= scenes.size() - tenth) last += dt;
    }
    const double per_tenth_grasps = 2.0 * static_cast<double>(tenth);
    state.counters["cpu_ms_per_grasp_first_tenth"] = 1000.0 * first / per_tenth_grasps;
    state.counters["cpu_ms_per_grasp_last_tenth"] = 1000.0 * last / per_tenth_grasps;
    state.counters["last_over_first"] = last / first;
    state.counters["instances"] =
        static_cast<double>(model.model(2).num_instances() + model.model(3).num_instances());
    state.counters["features"] =
        static_cast<double>(model.model(2).num_features() + model.model(3).num_features());
  }
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_LongOnlineStream)
    ->Arg(400)
    ->Arg(5000)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace graspcue::app
