// One whole vision-guided trial on one core: render (scene + empty table) and servo, filter bank,
// evaluation of a learned model's features, recommendation, probe-based grasp, learning step.
// The model is grown first by learning from 30 trials, so the evaluation has a realistic size.
#include <benchmark/benchmark.h>

#include <cmath>

#include "app/lib/experiment_config.h"
#include "app/lib/observation.h"
#include "app/lib/scene_plan.h"
#include "core/object.h"
#include "core/rng.h"
#include "learning/learner.h"
#include "physics/grasp.h"
#include "render/renderer.h"
#include "vision/features.h"
#include "vision/planes.h"

namespace graspcue::app {
namespace {

struct TrialBench {
  ExperimentConfig config;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<Scene> scenes;
  ObjectPtr box = make_builtin_object("box");
  learning::FingerModel model{2, learning::LearnerOptions{}};
  std::vector<vision::Feature> features;

  TrialBench() {
    config.render.threads = 1;
    config.scene.objects = {"box"};
    config.scene.trials_per_object = 200;
    renderer = std::make_unique<render::Renderer>(config.render);
    scenes = plan_scenes(config);
    for (int i = 0; i < 30; ++i) trial(i);
  }

  // Returns the grasp's sim steps (kept observable).
  int64_t trial(int i) {
    const Scene& s = scenes[static_cast<size_t>(i) % scenes.size()];
    const Observation obs = observe_scene(*renderer, box, s.pose, 1, s.index, config.servo);
    const vision::ImagePlanes planes = vision::compute_planes(obs.grey, config.vision);
    const std::vector<vision::Match> matches =
        vision::evaluate_all(features, planes, config.vision);
    std::vector<learning::FeatureResponse> resp;
    for (const auto& m : matches) resp.push_back({m.strength, m.orientation_deg});
    const learning::Recommendation rec = model.recommend(resp);
    Rng start(1, s.index, Purpose::kNativeStart, 2);
    physics::GraspRequest req;
    req.object = box;
    req.object_pose = s.pose;
    req.fingers = 2;
    req.initial_orientation_deg = rec.has_value ? rec.theta_hand_deg : 360.0 * start.uniform();
    req.hand_center_xy = obs.hand_center_xy;
    req.trial = s.index;
    const physics::GraspResult g = physics::run_grasp(req, config.grasp);
    Rng rng(1, s.index, Purpose::kFeatureSample, 2);
    const learning::LearnOutcome out =
        model.learn(resp, g.final_orientation_deg, g.mu0 ? *g.mu0 : std::nan(""), rec, rng);
    if (out.want_new_features) {
      vision::Feature f =
          vision::sample_primitive(planes, vision::PrimitiveKind::kTexel, rng, config.vision);
      const vision::Match m = vision::evaluate(f, planes, config.vision);
      model.add_feature(f.to_json(), learning::FeatureResponse{m.strength, m.orientation_deg});
    }
    features.clear();
    for (int id : model.feature_ids()) {
      features.push_back(vision::Feature::from_json(model.feature_definition(id)));
    }
    return g.sim_steps;
  }
};

void BM_WholeVisionGuidedTrial(benchmark::State& state) {
  static TrialBench bench;
  int i = 30;
  int64_t steps = 0;
  for (auto _ : state) steps += bench.trial(i++);
  state.counters["features"] = static_cast<double>(bench.features.size());
  state.counters["sim_steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_WholeVisionGuidedTrial)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace graspcue::app
