#pragma once
// Stage 4 of a trial, act: the probe-based, haptically guided grasp, started from the decision
// with the hand centred where visual servoing put it and opened to the object's extent in the
// image. The object and its pose are the simulated world; the controller itself only touches.
#include <optional>
#include <vector>

#include "app/trial/observe.h"
#include "app/trial/recommend.h"
#include "learning/configuration.h"
#include "physics/grasp.h"

namespace graspcue::trial {

// The opening the hand is told (physics::GraspRequest::open_radius_m): the segmented region's
// extent plus the fingertip radius and grasp.open_clearance_m, at most the hand's reach; empty when
// nothing was segmented (the hand then opens to grasp.open_radius_m). docs/physics.md, "The scene".
std::optional<double> sensed_open_radius_m(const Observation& obs,
                                           const physics::GraspOptions& options);

// A run's check of its configuration against each object it resolved (never the controller's):
// throws BadInput naming grasp.tip_height_m and the object unless the configured fingertip height
// suits the object's height (physics::tip_height_suits).
void check_tip_height(const ObjectModel& object, const physics::GraspOptions& options);

physics::GraspResult act(const TrialScene& scene, const Observation& obs, int fingers,
                         double start_deg, const physics::GraspOptions& options);

// Where the hand starts from a decision (docs/learning.md, "The configuration"): the servoing
// centre, or with Decision::start_from_configuration the recommended hand position, at most the
// segmented region's extent from the centre (a feature cannot send the hand off the object), with
// the recommended finger azimuths when they can start a grasp (physics::start_azimuths_valid at
// the opening; the nominal ones otherwise). The opening grows by the hand's shift.
struct HandPlacement {
  Eigen::Vector2d hand_xy = Eigen::Vector2d::Zero();
  std::optional<double> open_radius_m;
  std::vector<double> azimuths_deg;  // hand frame, thumb first; empty: nominal
};
HandPlacement place_hand(const Observation& obs, const Decision& decision,
                         const physics::GraspOptions& options);

physics::GraspResult act(const TrialScene& scene, const Observation& obs, const Decision& decision,
                         const physics::GraspOptions& options);

// The grasp's final configuration for the learner (world frame): the palm axis where it ended and
// each finger's contact direction from it; empty unless every finger ended on a contact.
std::optional<learning::GraspConfiguration> final_configuration(const physics::GraspResult& g,
                                                                int fingers);

}  // namespace graspcue::trial
