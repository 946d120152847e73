#pragma once
// The learner of paper section 4: an instance list per finger count, one von Mises mixture of
// offsets Delta theta = theta_H - theta_f and one KSD threshold per feature, the recommender, the
// EM-style alternation of section 4.2, pruning, the finger choice (Eq. 5 or the nearest images),
// and a versioned file.
//
// It works on plain data. Features are opaque: the trial pipeline (app/trial) owns the feature
// objects, measures every feature of a model on the trial's image and hands over one
// FeatureResponse per feature id. A feature's definition is stored only as a JSON blob, for saving
// and loading. The learner never sees the object's identity or symmetry.
//
// Conventions (docs/learning.md): image angles counterclockwise, equal to world yaw;
// Delta theta = theta_H - theta_f; the recommendation is theta_h = theta_f + Delta theta_k; the
// error of a prediction is the correction the haptic controller made, |theta_H - theta_h| wrapped
// to [0, 180]; a prediction is correct when that error is below t_e.
//
// Use from the trial pipeline (one FingerModel per finger count, inside a Learner):
//   Responses resp = measure(model.feature_ids());        // one response per feature id
//   Recommendation rec = model.recommend(resp);            // or learner.choose(resp2, resp3)
//   grasp starting at rec.theta_hand_deg if rec.has_value, else at a random orientation
//   LearnOutcome out = model.learn(resp, theta_H, mu0, rec, rng);   // training trials only
//   for (const FeatureRequest& q : out.new_features)       // a primitive, maybe a compound
//     model.add_feature(definition_made_for(q), InstanceResponse{out.instance, its_response});
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "learning/configuration.h"
#include "learning/mixture.h"
#include "learning/options.h"

namespace graspcue::learning {

// One feature's response on one image: s_f in [0, 1] and its orientation theta_f in degrees.
struct FeatureResponse {
  double strength = 0;
  double orientation_deg = 0;
  // Where the feature matched, on the table (m, world frame); NaN when unknown. With the grasp's
  // configuration it gives the configuration record (learning/configuration.h).
  double x_m = std::numeric_limits<double>::quiet_NaN();
  double y_m = std::numeric_limits<double>::quiet_NaN();
};

// A model's responses on one image, by feature id: exactly one per feature of the model.
using Responses = std::map<int, FeatureResponse>;

// A response of a new feature on the image of an instance already recorded (the grasp that asked
// for the feature), so that the feature starts with that observation.
struct InstanceResponse {
  int64_t instance = -1;  // FingerModel instance index, < num_instances()
  FeatureResponse response;
};

// What the learner asks the pipeline to make from the current image (paper 4.2).
struct FeatureRequest {
  enum class Kind { kPrimitive, kCompound };
  Kind kind = Kind::kPrimitive;
  int expand_feature_id = -1;  // kCompound: the feature to expand near its best match
};

struct Recommendation {
  bool has_value = false;
  double theta_hand_deg = 0;   // theta_f + Delta theta_k, in [0, 360)
  int feature_id = -1;         // the feature consulted
  int mode = -1;               // index into that feature's mixture components
  double kappa = 0;            // the mode's concentration
  double delta_theta_deg = 0;  // the mode's Delta theta
  double ksd = 0;              // the feature's KSD
  int mode_points = 0;         // points supporting the mode
  // E^[M0] of this finger count: Eq. 5 for this feature and mode over its super-threshold
  // instances, or with LearnerOptions::finger_neighbours > 0 nearest_images_mu0 (NaN when no
  // instance has a mu0).
  double expected_mu0 = std::numeric_limits<double>::quiet_NaN();
  // The whole configuration (docs/learning.md, "The configuration"), from the same feature and
  // mode: the hand position and the fingers' azimuths (world frame) the mode's records predict at
  // this feature's location and orientation. False when the feature has no location on this image
  // or the mode no configuration records.
  bool has_configuration = false;
  GraspConfiguration configuration;
};

// A feature's learned state, for reports and tests.
struct FeatureSummary {
  int id = -1;
  int observations = 0;
  bool has_threshold = false;
  double threshold = 0;
  double ksd = 0;
  bool correct_above = false;  // s > threshold is enriched in correct predictions
  MixtureFit mixture;          // fitted to the offsets of the super-threshold observations
  int best_mode = -1;          // usable mode the recommender would take, -1 when none
  int64_t created_at = 0;      // instance index at creation
  int64_t last_used = 0;       // instance index of the last grasp it recommended (or created_at)
  int uses = 0;
};

struct LearnOutcome {
  int64_t instance = -1;  // index of the instance this grasp recorded
  // Non-empty when the re-prediction was still wrong: one primitive, then one compound of a
  // feature that responds to this image (none when no feature does).
  std::vector<FeatureRequest> new_features;
  // The correction the grasp needed (theta_H against the recommendation, or against the
  // unrecommended start when one was given) < t_e; false when there is neither.
  bool was_correct = false;
  double error_deg = std::numeric_limits<double>::quiet_NaN();  // that correction
  bool reestimated = false;     // thresholds and mixtures were re-estimated
  Recommendation reprediction;  // the new prediction after re-estimation (if reestimated)
  std::vector<int> pruned;      // feature ids discarded by this call
};

class FingerModel {
 public:
  FingerModel(int fingers, LearnerOptions options);

  int fingers() const { return fingers_; }
  const LearnerOptions& options() const { return options_; }
  int num_features() const { return static_cast<int>(features_.size()); }
  int64_t num_instances() const { return static_cast<int64_t>(instances_.size()); }
  // Ids of the current features, ascending.
  std::vector<int> feature_ids() const;
  const nlohmann::json& feature_definition(int id) const;  // throws std::out_of_range
  FeatureSummary feature_summary(int id) const;            // throws std::out_of_range

  // Adds a feature and returns its id. `observed` is its response on the image of a recorded
  // instance (the grasp that asked for it), kept as an observation of that instance; nullopt when
  // there is none (e.g. features created before any grasp). Throws std::invalid_argument for an
  // instance index that was never recorded. Beyond max_features the longest-unused feature is
  // evicted first.
  int add_feature(nlohmann::json definition,
                  std::optional<InstanceResponse> observed = std::nullopt);

  // Section 4.2: among features with a threshold (pointing the right way, see
  // LearnerOptions::require_correct_above), s_f > t_f and a usable mode, the one with the
  // largest KSD (ties: the older feature); its usable mode (>= min_points_per_mode points,
  // kappa >= kappa_min) with the largest kappa; theta_h = theta_f + Delta theta.
  // `responses` holds one entry per feature id (std::invalid_argument otherwise).
  Recommendation recommend(const Responses& responses) const;

  // The finger choice's alternative to Eq. 5 (LearnerOptions::finger_neighbours): the mean mu0 of
  // the k learned grasps whose images are nearest to this one, the distance between two images
  // being the mean |s_f - s_f'| over the features that observed both (ties: the earlier grasp).
  // Grasps without a finite mu0 are skipped; NaN when none is left.
  double nearest_images_mu0(const Responses& responses, int k) const;

  // Records one grasp (one instance: every feature's response, theta_H, mu0 (NaN when unknown or
  // infeasible: excluded from Eq. 5), and each feature's prediction error under its current model)
  // and runs the section 4.2 step: if the hand orientation had to be corrected by t_e or more,
  // re-estimates every threshold and mixture and predicts again; if that is still wrong, asks for
  // new features. The correction is theta_H against `used`, or, when nothing was recommended,
  // against `unrecommended_start_deg` (the start the grasp began from): a grasp that needed no
  // correction from an arbitrary start teaches that no prediction was needed (docs/learning.md,
  // "A grasp without a recommendation"). Without either, the grasp counts as mispredicted.
  // `rng` only picks the feature to expand (weighted by its strength on this image).
  // `configuration`, when given, is the grasp's final configuration (world frame): each feature
  // with a location on this image records it in its own frame.
  LearnOutcome learn(const Responses& responses, double theta_hand_deg, double mu0,
                     const Recommendation& used, Rng& rng,
                     std::optional<double> unrecommended_start_deg = std::nullopt,
                     std::optional<GraspConfiguration> configuration = std::nullopt);

  // Re-estimates every feature's threshold and mixture (parallel across features with TBB; the
  // result does not depend on the thread count).
  void reestimate_all();
  // Discards features not used for prune_unused_after grasps; returns their ids.
  std::vector<int> prune();
  // Caps the threads of reestimate_all (0: TBB's default).
  void set_max_threads(int threads) { max_threads_ = threads; }

  nlohmann::json to_json() const;
  // Throws BadInput (naming `what`) when the JSON is not a model of this schema.
  static FingerModel from_json(const nlohmann::json& j, const LearnerOptions& options,
                               const std::string& what = "model");

  // Internal state (public for the implementation's free functions; not part of the API).
  struct Observation {
    int64_t instance = 0;
    double strength = 0;
    double orientation_deg = 0;
    double stored_error_deg = std::numeric_limits<double>::quiet_NaN();  // NaN: no model then
    double x_m = std::numeric_limits<double>::quiet_NaN();               // the match on the table
    double y_m = std::numeric_limits<double>::quiet_NaN();
  };
  struct Instance {
    double theta_hand_deg = 0;
    double mu0 = std::numeric_limits<double>::quiet_NaN();
    bool recommended = false;
    double recommended_deg = 0;
    int used_feature = -1;
    std::optional<GraspConfiguration> configuration;
  };
  struct Feature {
    int id = -1;
    nlohmann::json definition;
    int64_t created_at = 0;
    int64_t last_used = 0;
    int uses = 0;
    std::vector<Observation> observations;
    bool has_threshold = false;
    double threshold = 0;
    double ksd = 0;
    bool correct_above = false;
    MixtureFit mixture;
    int best_mode = -1;
  };

 private:
  void reestimate_feature(Feature* f) const;
  // The fit of mixture component `mode`'s configuration records: the participating observations
  // (super-threshold) with a location whose instance has a configuration, each weighted by the
  // component's posterior probability of its offset. Computed from the current instance list
  // when asked (at a recommendation), so that it is the same after a model file's round trip.
  ConfigurationModel mode_configuration(const Feature& f, int mode) const;
  // Whether `f` may recommend on a response `r` (the rule of recommend()): a threshold and a
  // usable mode, enriched in correct predictions above it when require_correct_above, and
  // s_f > t_f.
  bool may_recommend(const Feature& f, const FeatureResponse& r) const;
  // learning.configuration_combine = "precision": the winner's prediction combined with those of
  // the other firing features whose theta_h lies within t_e of theta_hand_deg.
  GraspConfiguration combined_configuration(const std::vector<FeatureResponse>& responses,
                                            size_t winner, double theta_hand_deg,
                                            const ConfigurationModel& winner_model) const;
  // The responses in the order of features_, after checking there is exactly one per feature.
  std::vector<FeatureResponse> aligned(const Responses& responses) const;
  int find_index(int id) const;

  int fingers_;
  LearnerOptions options_;
  int next_id_ = 0;
  int64_t learn_calls_ = 0;
  int max_threads_ = 0;
  std::vector<Feature> features_;
  std::vector<Instance> instances_;
};

// Eq. 5: sum_i mu0_i f_vM(theta_i) / sum_i f_vM(theta_i) with f_vM the mode's density at the
// instance's offset theta_i; non-finite mu0 are skipped; NaN when nothing is left.
double expected_mu0(const std::vector<double>& offsets_deg, const std::vector<double>& mu0,
                    double mode_mu_deg, double kappa);

// The finger choice: the count whose recommendation has the lower E^[M0]; a recommendation without
// an estimate counts as worse than one with; ties and two unknowns go to 2 fingers. 0 when neither
// model recommends anything.
int choose_fingers(const Recommendation& two, const Recommendation& three);

struct FingerChoice {
  int fingers = 0;                // 2, 3, or 0 when neither model recommends (the caller picks)
  Recommendation recommendation;  // of the chosen count
  Recommendation two, three;      // both, for logging
};

class Learner {
 public:
  static constexpr const char* kSchema = "graspcue-learner";
  static constexpr int kVersion = 1;

  explicit Learner(LearnerOptions options = {});
  const LearnerOptions& options() const { return options_; }
  FingerModel& model(int fingers);  // 2 or 3; throws std::invalid_argument otherwise
  const FingerModel& model(int fingers) const;

  // responses2 / responses3: the responses of model(2) / model(3)'s features on this image.
  FingerChoice choose(const Responses& responses2, const Responses& responses3) const;

  // {"schema": "graspcue-learner", "version": 1, "options": {...}, "models": [{...}, {...}]}.
  nlohmann::json to_json() const;
  // The stored options are informational; the model runs with `options` (the current config).
  // Throws BadInput naming `what` on a wrong schema, an unknown version or malformed content.
  static Learner from_json(const nlohmann::json& j, const LearnerOptions& options,
                           const std::string& what = "model");
  // The options a model file stores (what the run that learned it used): what a model read on
  // its own (`graspcue features --model`) runs with. Fields the file lacks keep their defaults;
  // BadInput naming `what` and the field for a wrong type or a value out of range.
  static LearnerOptions stored_options(const nlohmann::json& j, const std::string& what = "model");
  void save(const std::filesystem::path& path) const;  // atomic; RunFailure on I/O errors
  static Learner load(const std::filesystem::path& path, const LearnerOptions& options);

 private:
  LearnerOptions options_;
  std::vector<FingerModel> models_;  // [0]: 2 fingers, [1]: 3 fingers
};

}  // namespace graspcue::learning
