#include "app/trial/act.h"

#include <algorithm>
#include <string>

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

physics::GraspResult act(const TrialScene& scene, const Observation& obs, int fingers,
                         double start_deg, const physics::GraspOptions& options) {
  physics::GraspRequest req;
  req.object = scene.object;
  req.surface = scene.surface;
  req.object_pose = scene.pose;
  for (const SceneObject& o : scene.further_objects)
    req.obstacles.push_back({o.object, o.surface, o.pose});
  req.fingers = fingers;
  req.initial_orientation_deg = start_deg;
  req.hand_center_xy = obs.hand_center_xy;
  req.open_radius_m = sensed_open_radius_m(obs, options);
  req.seed = scene.seed;
  req.trial = scene.key();
  return physics::run_grasp(req, options);
}

}  // namespace graspcue::trial
