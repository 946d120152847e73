// One whole vision-guided training trial on one core, through the trial pipeline (app/trial):
// observe (scene + empty table, servoing), perceive (filter bank, the model's features),
// recommend, act (the probe-based grasp), learn (the section 4.2 step and new features).
// The model is grown first by learning from 30 trials, so the evaluation has a realistic size.
#include <benchmark/benchmark.h>

#include "app/lib/experiment_config.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "core/object.h"
#include "render/renderer.h"

namespace graspcue::app {
namespace {

struct TrialBench {
  ExperimentConfig config;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<Scene> scenes;
  ObjectPtr box = make_builtin_object("box");
  std::shared_ptr<const physics::ObjectSurface> surface = physics::build_object_surface(*box);
  trial::TrialSetup setup;
  trial::LearnedModel model{learning::LearnerOptions{}};

  TrialBench() {
    config.render.threads = 1;
    config.scene.objects = {"box"};
    config.scene.trials_per_object = 200;
    renderer = std::make_unique<render::Renderer>(config.render);
    scenes = plan_scenes(config);
    setup = trial_setup(config);
    for (int i = 0; i < 30; ++i) run_one(i);
  }

  // Returns the grasp's sim steps (kept observable).
  int64_t run_one(int i) {
    const Scene& s = scenes[static_cast<size_t>(i) % scenes.size()];
    const trial::TrialScene scene{1, s.index, box, s.pose, surface};
    const trial::Observation obs = trial::observe(*renderer, scene, setup.servo);
    const vision::ImagePlanes planes = trial::perceive(obs, setup.vision);
    const trial::TrialResult t = trial::run_training_trial(setup, scene, obs, planes, model, 2, 2);
    return t.grasp.sim_steps;
  }
};

void BM_WholeVisionGuidedTrial(benchmark::State& state) {
  static TrialBench bench;
  int i = 30;
  int64_t steps = 0;
  for (auto _ : state) steps += bench.run_one(i++);
  state.counters["features"] = static_cast<double>(bench.model.model(2).num_features());
  state.counters["sim_steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WholeVisionGuidedTrial)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace graspcue::app
