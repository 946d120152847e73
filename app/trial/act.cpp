#include "app/trial/act.h"

#include <algorithm>
#include <string>

#include "core/angles.h"
#include "core/errors.h"

namespace graspcue::trial {

std::optional<double> sensed_open_radius_m(const Observation& obs,
                                           const physics::GraspOptions& options) {
  if (!obs.region_radius_m) return std::nullopt;
  return std::min(physics::kHandReachM,
                  *obs.region_radius_m + options.fingertip_radius_m + options.open_clearance_m);
}

void check_tip_height(const ObjectModel& object, const physics::GraspOptions& options) {
  std::string why;
  if (!physics::tip_height_suits(object.height(), options, &why)) {
    throw BadInput(why + " (object '" + object.name + "')");
  }
}

namespace {

physics::GraspRequest grasp_request(const TrialScene& scene, int fingers, double start_deg) {
  physics::GraspRequest req;
  req.object = scene.object;
  req.surface = scene.surface;
  req.object_pose = scene.pose;
  for (const SceneObject& o : scene.further_objects)
    req.obstacles.push_back({o.object, o.surface, o.pose});
  req.fingers = fingers;
  req.initial_orientation_deg = start_deg;
  req.seed = scene.seed;
  req.trial = scene.key();
  return req;
}

}  // namespace

physics::GraspResult act(const TrialScene& scene, const Observation& obs, int fingers,
                         double start_deg, const physics::GraspOptions& options) {
  physics::GraspRequest req = grasp_request(scene, fingers, start_deg);
  req.hand_center_xy = obs.hand_center_xy;
  req.open_radius_m = sensed_open_radius_m(obs, options);
  return physics::run_grasp(req, options);
}

HandPlacement place_hand(const Observation& obs, const Decision& decision,
                         const physics::GraspOptions& options) {
  HandPlacement p;
  p.hand_xy = obs.hand_center_xy;
  p.open_radius_m = sensed_open_radius_m(obs, options);
  if (!decision.start_from_configuration || !obs.region_radius_m) return p;
  const learning::GraspConfiguration& c = decision.recommendation.configuration;
  Eigen::Vector2d shift = Eigen::Vector2d(c.hand_x_m, c.hand_y_m) - obs.hand_center_xy;
  if (shift.norm() > *obs.region_radius_m) shift *= *obs.region_radius_m / shift.norm();
  p.hand_xy = obs.hand_center_xy + shift;
  p.open_radius_m = std::min(physics::kHandReachM, *p.open_radius_m + shift.norm());
  std::vector<double> azimuths;
  for (const double az : c.finger_azimuths_deg)
    azimuths.push_back(wrap_deg(az - decision.start_deg));
  if (physics::start_azimuths_valid(azimuths, decision.fingers, *p.open_radius_m, options,
                                    nullptr)) {
    p.azimuths_deg = std::move(azimuths);
  }
  return p;
}

physics::GraspResult act(const TrialScene& scene, const Observation& obs, const Decision& decision,
                         const physics::GraspOptions& options) {
  physics::GraspRequest req = grasp_request(scene, decision.fingers, decision.start_deg);
  const HandPlacement p = place_hand(obs, decision, options);
  req.hand_center_xy = p.hand_xy;
  req.open_radius_m = p.open_radius_m;
  req.start_azimuths_deg = p.azimuths_deg;
  return physics::run_grasp(req, options);
}

std::optional<learning::GraspConfiguration> final_configuration(const physics::GraspResult& g,
                                                                int fingers) {
  if (static_cast<int>(g.contacts.size()) != fingers) return std::nullopt;
  learning::GraspConfiguration c;
  c.hand_x_m = g.final_hand_xy.x();
  c.hand_y_m = g.final_hand_xy.y();
  for (int f = 0; f < fingers; ++f) {
    const physics::FingerContact* contact = nullptr;
    for (const physics::FingerContact& k : g.contacts) {
      if (k.finger == f) contact = &k;
    }
    if (!contact) return std::nullopt;
    const Eigen::Vector2d d = contact->position.head<2>() - g.final_hand_xy;
    c.finger_azimuths_deg.push_back(wrap_deg(rad_to_deg(std::atan2(d.y(), d.x()))));
  }
  return c;
}

}  // namespace graspcue::trial
