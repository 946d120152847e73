#include "app/trial/learn.h"

#include <cmath>
#include <optional>
#include <utility>

#include "app/trial/act.h"
#include "core/angles.h"
#include "core/rng.h"
#include "vision/features.h"

namespace graspcue::trial {

TrainingSignal training_signal(const TrialScene& scene, int fingers, double final_orientation_deg,
                               const TrainingSignalOptions& options) {
  Rng noise(scene.seed, scene.key(), Purpose::kTrainingNoise, static_cast<uint64_t>(fingers));
  TrainingSignal s;
  s.recorded_deg = final_orientation_deg;
  if (noise.uniform() < options.outlier_fraction) {
    s.recorded_deg = 360.0 * noise.uniform();
    s.outlier = true;
  } else if (options.training_signal_noise_deg > 0) {
    s.recorded_deg = wrap_deg(s.recorded_deg + options.training_signal_noise_deg * noise.normal());
  }
  return s;
}

namespace {

// A lone primitive is a texel: a lone edgel steered to itself matches every edge with similarity
// 1 and carries no information (docs/features.md); edgels enter through expansion.
vision::Feature make_primitive(const vision::ImagePlanes& planes, const Observation& obs,
                               double window_px, Rng& rng, const vision::VisionOptions& options) {
  const double radius = obs.segmentation.found ? window_px : 0.0;
  return vision::sample_primitive_in_window(planes, vision::PrimitiveKind::kTexel,
                                            obs.segmentation.centroid_col,
                                            obs.segmentation.centroid_row, radius, rng, options);
}

}  // namespace

LearnStep learn(const ModelFeatures& mf, const ModelResponses& responses,
                const vision::ImagePlanes& planes, const Observation& obs, const TrialScene& scene,
                const Decision& decision, const physics::GraspResult& grasp,
                const TrainingSignalOptions& training, const vision::VisionOptions& vision,
                uint64_t stream) {
  learning::FingerModel& model = *mf.model;
  LearnStep step;
  step.signal = training_signal(scene, decision.fingers, grasp.final_orientation_deg, training);
  const uint64_t trial = scene.key();
  // One stream per purpose, so that a change in how one draws never moves the others.
  Rng choice_rng(scene.seed, trial, Purpose::kFeatureChoice, stream);
  Rng primitive_rng(scene.seed, trial, Purpose::kFeaturePrimitive, stream);
  Rng expand_rng(scene.seed, trial, Purpose::kFeatureExpand, stream);
  const double mu0 = grasp.mu0 ? *grasp.mu0 : std::nan("");
  // Without a recommendation the grasp began from decision.start_deg (a random start): the
  // learner judges that start's correction as it would a recommendation's (learner.h).
  const std::optional<double> unrecommended_start =
      decision.recommendation.has_value ? std::nullopt : std::optional<double>(decision.start_deg);
  const learning::ConfigurationAnchor anchor = model.options().configuration_anchor;
  step.outcome = model.learn(responses.for_learner(&obs, anchor), step.signal.recorded_deg, mu0,
                             decision.recommendation, choice_rng, unrecommended_start,
                             final_configuration(grasp, decision.fingers));
  // Make every requested feature before adding any: an addition may evict the feature a later
  // request expands.
  std::vector<vision::Feature> made;
  for (const learning::FeatureRequest& q : step.outcome.new_features) {
    if (q.kind == learning::FeatureRequest::Kind::kPrimitive) {
      made.push_back(make_primitive(planes, obs, training.sample_window_px, primitive_rng, vision));
      continue;
    }
    std::optional<vision::Feature> compound =
        vision::expand(mf.store->at(q.expand_feature_id), responses.matches.at(q.expand_feature_id),
                       planes, expand_rng, vision);
    if (compound) made.push_back(std::move(*compound));
  }
  for (vision::Feature& f : made) {
    const vision::Match m = vision::evaluate(f, planes, vision);
    learning::FeatureResponse first{m.strength, m.orientation_deg};
    anchor_on_table(m, &obs, anchor, &first.x_m, &first.y_m);
    const int id =
        model.add_feature(f.to_json(), learning::InstanceResponse{step.outcome.instance, first});
    mf.store->add(id, std::move(f));
    ++step.features_added;
  }
  mf.store->sync(model);
  return step;
}

}  // namespace graspcue::trial
