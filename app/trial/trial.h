#pragma once
// One trial of graspcue, as the stages that make it (docs/architecture.md, "One trial"):
//
//   observe    render the scene and the empty table, segment, centre the hand   observe.h
//   perceive   filter bank, the responses of the model's features               perceive.h
//   recommend  start orientation and finger count (or a random start)           recommend.h
//   act        the probe-based grasp                                            act.h
//   learn      instance, section 4.2 step, new features (training only)         learn.h
//   score      the prediction against the oracle (after the trial, unseen)       score.h
//
// Every caller (the experiment's training, test and native units, `dataset`, the report's example
// images and the benchmark) runs trials through these functions; none repeats the sequence.
#include <map>
#include <optional>

#include "app/trial/act.h"
#include "app/trial/learn.h"
#include "app/trial/observe.h"
#include "app/trial/perceive.h"
#include "app/trial/recommend.h"
#include "learning/learner.h"
#include "physics/grasp_options.h"
#include "vision/options.h"

namespace graspcue::trial {

// What every trial of a run shares: the options of the stages.
struct TrialSetup {
  ServoOptions servo;
  vision::VisionOptions vision;
  physics::GraspOptions grasp;
  TrainingSignalOptions training;
};

// The model a run learns: the learner, with each finger model's parsed features beside it.
class LearnedModel {
 public:
  explicit LearnedModel(const learning::LearnerOptions& options);
  // Takes a learner (e.g. loaded from a checkpoint) and parses its features once.
  explicit LearnedModel(learning::Learner learner);

  const learning::Learner& learner() const { return learner_; }
  ModelFeatures finger(int fingers);  // 2 or 3
  const learning::FingerModel& model(int fingers) const { return learner_.model(fingers); }
  const FeatureStore& store(int fingers) const;
  // Caps the threads of the learner's re-estimation (FingerModel::set_max_threads).
  void set_max_threads(int threads);

 private:
  learning::Learner learner_;
  std::map<int, FeatureStore> stores_;
};

// One grasp of a trial and what led to it.
struct TrialResult {
  Decision decision;
  physics::GraspResult grasp;
  int model_features = 0;  // features of the deciding model when it decided
  std::optional<LearnStep> learned;
};

// A training trial of one finger model: perceive, recommend, act, learn. `planes` is
// perceive(obs); `stream` keys the learning step's random stream (see learn.h). A grasp that
// failed a simulation health check is not learned from (`learned` stays empty).
TrialResult run_training_trial(const TrialSetup& setup, const TrialScene& scene,
                               const Observation& obs, const vision::ImagePlanes& planes,
                               LearnedModel& model, int fingers, uint64_t stream);

// A test trial: the trained model recommends (fingers 2 or 3, or 0 to choose the count, with
// `fallback_fingers` when neither model fires), then the grasp; nothing is learned.
TrialResult run_test_trial(const TrialSetup& setup, const TrialScene& scene, const Observation& obs,
                           const LearnedModel& model, int fingers, int fallback_fingers);

// A native grasp: no vision beyond servoing, a random start.
TrialResult run_native_trial(const TrialSetup& setup, const TrialScene& scene,
                             const Observation& obs, int fingers);

}  // namespace graspcue::trial
