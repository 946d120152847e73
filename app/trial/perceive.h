#pragma once
// Stage 2 of a trial, perceive: the filter bank on the observed image and the responses of a
// model's features there. Feature definitions are kept parsed, by id, in a FeatureStore beside
// each finger model (the learner stores them only as JSON, for its file), so the loop never
// round-trips through JSON.
#include <map>
#include <vector>

#include "app/trial/observe.h"
#include "learning/learner.h"
#include "vision/features.h"
#include "vision/planes.h"

namespace graspcue::trial {

// The parsed features of one finger model, by id.
class FeatureStore {
 public:
  // Adds a feature the model has just accepted under `id`.
  void add(int id, vision::Feature feature);
  // Makes the store hold exactly the model's features: drops the ones the model discarded
  // (pruned, evicted), parses the ones it lacks from their stored definitions (a model loaded from
  // a checkpoint).
  void sync(const learning::FingerModel& model);
  const vision::Feature& at(int id) const;  // throws std::out_of_range
  const std::map<int, vision::Feature>& features() const { return features_; }

 private:
  std::map<int, vision::Feature> features_;
};

// Where a found match lies on the table, through `obs`'s camera: (x, y) in metres, or NaN when the
// match was not found or there is no camera.
void locate_on_table(const vision::Match& m, const Observation* obs, double* x_m, double* y_m);

// The point a found match's configuration record is anchored at (learning.configuration_anchor;
// docs/learning.md, "The configuration"): the match on the table, or the segmented region's
// centroid on the table (Observation::hand_center_xy); NaN when the match was not found, or
// without a camera, or (region) when nothing was segmented.
void anchor_on_table(const vision::Match& m, const Observation* obs,
                     learning::ConfigurationAnchor anchor, double* x_m, double* y_m);

// How every feature of a model is present on one image, by feature id.
struct ModelResponses {
  std::map<int, vision::Match> matches;
  // The learner's view: strength (0 when nothing could be evaluated) and orientation, and with
  // `obs` (its camera) the table point the configuration record is anchored at; `anchor` is the
  // model's learning.configuration_anchor (anchor_on_table).
  learning::Responses for_learner(const Observation* obs,
                                  learning::ConfigurationAnchor anchor) const;
};

// The filter bank on the observed image; in a scene with several objects the features are then
// evaluated within the grasped region's window only (Observation::window_radius_px).
vision::ImagePlanes perceive(const Observation& obs, const vision::VisionOptions& options);

// Every feature of `store` evaluated on `planes` (in parallel; any thread count gives the same
// result).
ModelResponses respond(const FeatureStore& store, const vision::ImagePlanes& planes,
                       const vision::VisionOptions& options);

}  // namespace graspcue::trial
