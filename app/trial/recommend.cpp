#include "app/trial/recommend.h"

#include "core/angles.h"
#include "core/rng.h"

namespace graspcue::trial {
namespace {

Decision start_from(const learning::Recommendation& rec, int fingers, const TrialScene& scene) {
  Decision d;
  d.fingers = fingers;
  d.recommendation = rec;
  d.start_deg = rec.has_value ? rec.theta_hand_deg : random_start_deg(scene, fingers);
  return d;
}

}  // namespace

double random_start_deg(const TrialScene& scene, int fingers) {
  Rng r(scene.seed, scene.key(), Purpose::kNativeStart, static_cast<uint64_t>(fingers));
  return 360.0 * r.uniform();
}

Decision recommend(const learning::FingerModel& model, const ModelResponses& responses,
                   const TrialScene& scene) {
  return start_from(model.recommend(responses.for_learner()), model.fingers(), scene);
}

Decision choose_and_recommend(const learning::Learner& learner,
                              const std::map<int, ModelResponses>& responses, int fallback_fingers,
                              const TrialScene& scene) {
  const learning::FingerChoice choice =
      learner.choose(responses.at(2).for_learner(), responses.at(3).for_learner());
  if (choice.fingers == 0) return start_from({}, fallback_fingers, scene);
  return start_from(choice.recommendation, choice.fingers, scene);
}

}  // namespace graspcue::trial
