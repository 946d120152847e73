#include "app/trial/recommend.h"

#include "core/angles.h"
#include "core/rng.h"

namespace graspcue::trial {
namespace {

Decision start_from(const learning::Recommendation& rec, int fingers,
                    const learning::LearnerOptions& options, const TrialScene& scene) {
  Decision d;
  d.fingers = fingers;
  d.recommendation = rec;
  d.start_deg = rec.has_value ? rec.theta_hand_deg : random_start_deg(scene, fingers);
  d.start_from_configuration = rec.has_value && rec.has_configuration &&
                               options.recommend == learning::RecommendWhat::kConfiguration;
  return d;
}

}  // namespace

double random_start_deg(const TrialScene& scene, int fingers) {
  Rng r(scene.seed, scene.key(), Purpose::kNativeStart, static_cast<uint64_t>(fingers));
  return 360.0 * r.uniform();
}

Decision recommend(const learning::FingerModel& model, const ModelResponses& responses,
                   const Observation& obs, const TrialScene& scene) {
  const learning::ConfigurationAnchor anchor = model.options().configuration_anchor;
  return start_from(model.recommend(responses.for_learner(&obs, anchor)), model.fingers(),
                    model.options(), scene);
}

Decision choose_and_recommend(const learning::Learner& learner,
                              const std::map<int, ModelResponses>& responses, int fallback_fingers,
                              const Observation& obs, const TrialScene& scene) {
  const learning::FingerChoice choice =
      learner.choose(responses.at(2).for_learner(&obs, learner.options().configuration_anchor),
                     responses.at(3).for_learner(&obs, learner.options().configuration_anchor));
  if (choice.fingers == 0) return start_from({}, fallback_fingers, learner.options(), scene);
  return start_from(choice.recommendation, choice.fingers, learner.options(), scene);
}

}  // namespace graspcue::trial
