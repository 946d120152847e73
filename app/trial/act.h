#pragma once
// Stage 4 of a trial, act: the probe-based, haptically guided grasp, started from the decision
// with the hand centred where visual servoing put it. The object and its pose are the simulated
// world; the controller itself only touches.
#include "app/trial/observe.h"
#include "app/trial/recommend.h"
#include "physics/grasp.h"

namespace graspcue::trial {

physics::GraspResult act(const TrialScene& scene, const Observation& obs, int fingers,
                         double start_deg, const physics::GraspOptions& options);

inline physics::GraspResult act(const TrialScene& scene, const Observation& obs,
                                const Decision& decision, const physics::GraspOptions& options) {
  return act(scene, obs, decision.fingers, decision.start_deg, options);
}

}  // namespace graspcue::trial
