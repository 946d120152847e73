#pragma once
// One haptically guided, probe-based grasp in a fresh Bullet world (DESIGN.md sections 2-4,
// docs/physics.md). Plain data in and out; Bullet stays inside physics/*.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/object.h"
#include "physics/grasp_options.h"

namespace graspcue::physics {

struct GraspRequest {
  ObjectPtr object;
  Pose2D object_pose;
  int fingers = 2;                     // 2 (thumb + finger 1) or 3
  double initial_orientation_deg = 0;  // hand orientation at the start (world yaw of the thumb)
  // Where the arm centres the hand: the pose centre for `graspcue grasp`, the image centroid in
  // experiments. The controller never sees the simulator's object pose.
  Eigen::Vector2d hand_center_xy = Eigen::Vector2d::Zero();
  uint64_t seed = 1;
  uint64_t trial = 0;
};

// A tactile contact as the hand measured it (with the configured noise): world frame, normal a
// unit vector pointing into the object.
struct FingerContact {
  int finger = 0;  // 0 thumb, 1 finger 1, 2 finger 2
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

struct GraspResult {
  double initial_orientation_deg = 0;
  double final_orientation_deg = 0;  // theta_H of the final contacts, [0, 360)
  std::optional<double> mu0;         // of the final contacts; empty when infeasible / no grasp
  int probes = 0;                    // tactile probes, >= 1
  bool stable = false;               // stayed within the tolerances while lifted and held
  // Largest displacement of the object relative to the hand between the start of the lift and
  // the end of the hold (what `stable` tests), and the same for the rotation.
  double object_displacement_m = 0;
  double object_rotation_deg = 0;
  // How far the object was pushed over the table by the probes (before the squeeze).
  double probe_disturbance_m = 0;
  int64_t sim_steps = 0;
  std::vector<FingerContact> contacts;  // final contacts, one per finger in finger order
  bool hit_probe_limit = false;
  bool converged = false;  // stopped because mu0 fell below grasp.mu0_target
};

// Runs one trial. A fresh deterministic world per call, no globals: thread-safe, and the result is
// a pure function of (request, options). Throws BadInput naming the key ("grasp.min_step_m: ...")
// unless options.IsValid, and std::invalid_argument for a null object or a finger count other
// than 2 or 3 (callers validate user input first and throw BadInput).
GraspResult run_grasp(const GraspRequest& request, const GraspOptions& options);

// The contract's theta_H in [0, 360): 2 fingers, the direction from the finger-1 contact to the
// thumb contact; 3 fingers, from the centroid of the three contacts to the thumb contact (contacts
// projected onto the table). `contacts` are found by their `finger` index; NaN if one is missing.
double hand_orientation_deg(const std::vector<FingerContact>& contacts, int fingers);

}  // namespace graspcue::physics
