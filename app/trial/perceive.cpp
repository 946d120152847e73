#include "app/trial/perceive.h"

#include <cmath>
#include <limits>
#include <utility>

namespace graspcue::trial {

void FeatureStore::add(int id, vision::Feature feature) {
  features_.insert_or_assign(id, std::move(feature));
}

void FeatureStore::sync(const learning::FingerModel& model) {
  std::map<int, vision::Feature> kept;
  for (int id : model.feature_ids()) {
    auto it = features_.find(id);
    if (it != features_.end()) {
      kept.emplace(id, std::move(it->second));
    } else {
      kept.emplace(id, vision::Feature::from_json(model.feature_definition(id)));
    }
  }
  features_.swap(kept);
}

const vision::Feature& FeatureStore::at(int id) const { return features_.at(id); }

void locate_on_table(const vision::Match& m, const Observation* obs, double* x_m, double* y_m) {
  *x_m = *y_m = std::numeric_limits<double>::quiet_NaN();
  if (m.found && obs && obs->camera) obs->camera->pixel_to_table(m.x, m.y, x_m, y_m);
}

void anchor_on_table(const vision::Match& m, const Observation* obs,
                     learning::ConfigurationAnchor anchor, double* x_m, double* y_m) {
  locate_on_table(m, obs, x_m, y_m);
  if (anchor == learning::ConfigurationAnchor::kMatch || !std::isfinite(*x_m)) return;
  if (obs->segmentation.found) {
    *x_m = obs->hand_center_xy.x();
    *y_m = obs->hand_center_xy.y();
  } else {
    *x_m = *y_m = std::numeric_limits<double>::quiet_NaN();
  }
}

learning::Responses ModelResponses::for_learner(const Observation* obs,
                                                learning::ConfigurationAnchor anchor) const {
  learning::Responses out;
  for (const auto& [id, m] : matches) {
    learning::FeatureResponse r{m.found ? m.strength : 0.0, m.orientation_deg};
    anchor_on_table(m, obs, anchor, &r.x_m, &r.y_m);
    out.emplace(id, r);
  }
  return out;
}

vision::ImagePlanes perceive(const Observation& obs, const vision::VisionOptions& options) {
  vision::ImagePlanes planes = vision::compute_planes(obs.grey, options);
  if (obs.window_radius_px) {
    vision::restrict_evaluation(&planes, obs.segmentation.centroid_col,
                                obs.segmentation.centroid_row, *obs.window_radius_px);
  }
  return planes;
}

ModelResponses respond(const FeatureStore& store, const vision::ImagePlanes& planes,
                       const vision::VisionOptions& options) {
  std::vector<vision::Feature> features;
  std::vector<int> ids;
  features.reserve(store.features().size());
  for (const auto& [id, f] : store.features()) {
    ids.push_back(id);
    features.push_back(f);
  }
  const std::vector<vision::Match> matches = vision::evaluate_all(features, planes, options);
  ModelResponses out;
  for (size_t i = 0; i < ids.size(); ++i) out.matches.emplace(ids[i], matches[i]);
  return out;
}

}  // namespace graspcue::trial
