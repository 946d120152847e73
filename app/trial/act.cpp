#include "app/trial/act.h"

namespace graspcue::trial {

physics::GraspResult act(const TrialScene& scene, const Observation& obs, int fingers,
                         double start_deg, const physics::GraspOptions& options) {
  physics::GraspRequest req;
  req.object = scene.object;
  req.surface = scene.surface;
  req.object_pose = scene.pose;
  req.fingers = fingers;
  req.initial_orientation_deg = start_deg;
  req.hand_center_xy = obs.hand_center_xy;
  req.seed = scene.seed;
  req.trial = static_cast<uint64_t>(scene.index);
  return physics::run_grasp(req, options);
}

}  // namespace graspcue::trial
