#pragma once
// The orientation oracle (docs/evaluation.md, "The oracle"), used only to score predictions:
// neither the learner nor the controller sees it. From the object's exact surface and true pose,
// the fingers close from the hand's actual centre along their nominal directions (2 fingers:
// thumb at the hand orientation, finger 1 opposite; 3 fingers: thumb, +120, -120 degrees) until
// each fingertip touches the surface; mu0 (physics/mu0.h) of those contacts is scanned over hand
// orientations, and the best orientations are the minima of that scan.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/object.h"
#include "physics/object_surface.h"

namespace graspcue::physics {

struct OracleOptions {
  double step_deg = 0.1;  // scan step of the hand orientation
  // mu0 differences below this do not tell orientations apart (the controller's own stop rule,
  // grasp.mu0_target, accepts any grasp below 0.05): a local minimum within it of the best one
  // is an optimum, and a scan whose whole range lies within it makes every orientation optimal.
  double mu0_tolerance = 0.05;
  // A local minimum is the lowest sample within +-this many degrees (rejects ripples).
  double minimum_window_deg = 2.0;
  bool IsValid(std::string* error) const;
};

// Where the fingers stand and how they touch.
struct OracleHand {
  Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();  // world, the hand's actual centre
  double tip_height_m = 0.02;                           // fingertip centres above the table
  double fingertip_radius_m = 0.005;
  int fingers = 2;  // 2 or 3
};

// mu0 of the contacts the fingers make when the hand is turned to `orientation_deg` (the world
// yaw of the thumb) and closes along its nominal directions; empty when a finger closes on
// nothing or the contacts cannot hold the object.
std::optional<double> closing_mu0(const ObjectSurface& surface, const Pose2D& pose,
                                  const OracleHand& hand, double orientation_deg);

// The same for fingers closing along any world azimuths (degrees, thumb first).
std::optional<double> closing_mu0_at(const ObjectSurface& surface, const Pose2D& pose,
                                     const OracleHand& hand,
                                     const std::vector<double>& azimuths_deg);
// The nominal finger directions of a hand turned to `orientation_deg`, world degrees, thumb first
// (not wrapped).
std::vector<double> nominal_world_azimuths(int fingers, double orientation_deg);

// The configuration oracle's best finger placement (docs/evaluation.md, "The oracle"): from the
// hand's centre, the finger azimuths whose closing contacts have the lowest mu0, found by a
// compass search that starts from the nominal directions at `orientation_deg` (an orientation
// optimum) and moves each finger at most max_move_deg from its start. A finger may leave its
// nominal direction (the 3-finger box reaches mu0 0 only so), but the search stays with the
// optimum it starts from.
struct PlacementOptions {
  double start_step_deg = 4.0;
  double min_step_deg = 0.01;
  double max_move_deg = 60.0;
  int max_evaluations = 20000;
  bool IsValid(std::string* error) const;
};
struct FingerPlacement {
  std::vector<double> azimuths_deg;  // world, [0, 360), thumb first
  double mu0 = 0;
};
// Empty when the start closes on nothing or cannot hold the object.
std::optional<FingerPlacement> best_finger_placement(const ObjectSurface& surface,
                                                     const Pose2D& pose, const OracleHand& hand,
                                                     double orientation_deg,
                                                     const PlacementOptions& options = {});

struct OrientationOracle {
  // Every orientation is optimal (the scan is flat within the tolerance: the cylinder).
  bool all_optimal = false;
  // No orientation closes on the object (the hand's centre misses it): nothing to score against.
  bool none = false;
  double mu0_min = 0, mu0_max = 0;  // over the feasible scan samples
  // The best hand orientations, degrees in [0, 360), sorted (empty when all_optimal or none).
  std::vector<double> optima_deg;
  // The optimum nearest `orientation_deg` (the first of equally near ones); empty when none,
  // all_optimal or no optimum.
  std::optional<double> nearest_optimum_deg(double orientation_deg) const;
  // Circular distance from `orientation_deg` to the nearest optimum (0 when all_optimal; empty
  // when none).
  std::optional<double> distance_deg(double orientation_deg) const;
};

// The configuration oracle's best hand position (docs/evaluation.md, "The oracle"): the point of
// the table under the object's centre of mass (world), from its mass properties and true pose. A
// palm axis there lifts the object without turning it in the fingers: the load puts no moment on
// them (docs/physics.md, "The lift test").
Eigen::Vector2d best_hand_xy(const ObjectSurface& surface, const Pose2D& pose);

OrientationOracle orientation_oracle(const ObjectSurface& surface, const Pose2D& pose,
                                     const OracleHand& hand, const OracleOptions& options = {});

}  // namespace graspcue::physics
