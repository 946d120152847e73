#include "app/trial/trial.h"

#include <utility>

namespace graspcue::trial {

LearnedModel::LearnedModel(const learning::LearnerOptions& options)
    : LearnedModel(learning::Learner(options)) {}

LearnedModel::LearnedModel(learning::Learner learner) : learner_(std::move(learner)) {
  for (int fingers : {2, 3}) stores_[fingers].sync(learner_.model(fingers));
}

ModelFeatures LearnedModel::finger(int fingers) {
  return {&learner_.model(fingers), &stores_.at(fingers)};
}

const FeatureStore& LearnedModel::store(int fingers) const { return stores_.at(fingers); }

void LearnedModel::set_max_threads(int threads) {
  for (int fingers : {2, 3}) learner_.model(fingers).set_max_threads(threads);
}

TrialResult run_training_trial(const TrialSetup& setup, const TrialScene& scene,
                               const Observation& obs, const vision::ImagePlanes& planes,
                               LearnedModel& model, int fingers, uint64_t stream) {
  const ModelFeatures mf = model.finger(fingers);
  const ModelResponses responses = respond(*mf.store, planes, setup.vision);
  TrialResult t;
  t.model_features = mf.model->num_features();
  t.decision = recommend(*mf.model, responses, obs, scene);
  // A training grasp starts from the recommended orientation only, its hand on the servoing
  // centre (docs/learning.md, "The configuration"): the configuration it records must be what the
  // haptic controller found, and a controller that seldom moves the hand would otherwise record
  // the recommendation it started from and learn it back.
  t.decision.start_from_configuration = false;
  t.grasp = act(scene, obs, t.decision, setup.grasp);
  // A grasp whose simulation failed a health check teaches nothing (docs/physics.md).
  if (!t.grasp.health_warning.empty()) return t;
  t.learned = learn(mf, responses, planes, obs, scene, t.decision, t.grasp, setup.training,
                    setup.vision, stream);
  return t;
}

TrialResult run_test_trial(const TrialSetup& setup, const TrialScene& scene, const Observation& obs,
                           const LearnedModel& model, int fingers, int fallback_fingers) {
  const vision::ImagePlanes planes = perceive(obs, setup.vision);
  std::map<int, ModelResponses> responses;
  for (int n : {2, 3}) {
    if (fingers == 0 || fingers == n) responses[n] = respond(model.store(n), planes, setup.vision);
  }
  TrialResult t;
  t.decision = fingers == 0
                   ? choose_and_recommend(model.learner(), responses, fallback_fingers, obs, scene)
                   : recommend(model.model(fingers), responses.at(fingers), obs, scene);
  t.model_features = model.model(t.decision.fingers).num_features();
  t.grasp = act(scene, obs, t.decision, setup.grasp);
  return t;
}

TrialResult run_native_trial(const TrialSetup& setup, const TrialScene& scene,
                             const Observation& obs, int fingers) {
  TrialResult t;
  t.decision.fingers = fingers;
  t.decision.start_deg = random_start_deg(scene, fingers);
  t.grasp = act(scene, obs, t.decision, setup.grasp);
  return t;
}

}  // namespace graspcue::trial
