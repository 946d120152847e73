#pragma once
// One haptically guided, probe-based grasp in a fresh Bullet world (docs/physics.md). Plain data
// in and out; Bullet stays inside physics/*.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/object.h"
#include "physics/grasp_options.h"
#include "physics/object_surface.h"
#include "physics/sim_health.h"

namespace graspcue::physics {

// A further object on the table of a grasp (a scene with several objects): fixed, and never read by
// the tactile sensor (hand_sim.h, WorldSetup::Obstacle).
struct GraspObstacle {
  ObjectPtr object;
  std::shared_ptr<const ObjectSurface> surface;  // built from `object` (checked)
  Pose2D pose;
};

struct GraspRequest {
  // --- The world (the simulator's side; the controller never reads it) ---
  ObjectPtr object;
  // The object's simulated surface, built once by build_object_surface(*object) and shared by
  // every grasp of that object (a mesh's decomposition costs milliseconds to seconds). When null,
  // run_grasp builds one for this call. It must have been built from `object` (checked).
  std::shared_ptr<const ObjectSurface> surface;
  Pose2D object_pose;
  std::vector<GraspObstacle> obstacles;  // empty: the object alone on the table
  // --- The hand (what the controller is told before its first touch) ---
  int fingers = 2;                     // 2 (thumb + finger 1) or 3
  double initial_orientation_deg = 0;  // hand orientation at the start (world yaw of the thumb)
  // Where the arm centres the hand: the pose centre for `graspcue grasp`, the image centroid in
  // experiments. The controller never sees the simulator's object pose.
  Eigen::Vector2d hand_center_xy = Eigen::Vector2d::Zero();
  // The fingers' start azimuths (deg, hand frame, thumb first; one per finger used). Empty: the
  // nominal ones (nominal_azimuths_deg in grasp_options.h). A start configuration the caller
  // recommends or a user gives (`graspcue grasp --azimuths`); checked by start_azimuths_valid.
  std::vector<double> start_azimuths_deg;
  // The radius the fingertips open to (fingertip centres, from the palm axis), sensed: in
  // experiments the segmented region's extent in the image plus the fingertip radius and
  // grasp.open_clearance_m (docs/physics.md, "The scene"). Empty: grasp.open_radius_m. When set
  // it must exceed grasp.fingertip_radius_m and be at most kHandReachM (checked).
  std::optional<double> open_radius_m;
  uint64_t seed = 1;
  uint64_t trial = 0;
  // Test hook only (sim_health.h): overwrite the object's state at one step.
  std::optional<SimFault> fault;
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
  // Scenes with several objects: the lowerings of the hand that met a neighbouring object (each
  // one of the probes), and whether every start orientation tried did (the grasp then never
  // started: no contacts, mu0 empty).
  int blocked_descents = 0;
  bool start_blocked = false;
  // The wrist (docs/physics.md, "The wrist"): how often the hand re-centred on its contacts (each
  // one of the probes), and where its palm axis stood at the last contacts (world, m).
  int wrist_moves = 0;
  Eigen::Vector2d final_hand_xy = Eigen::Vector2d::Zero();
  // The lift test (docs/physics.md, "The lift test"): how often it set the object down and moved
  // the hand (each move one of the probes), and the last offset it read: the load's centre of
  // mass from the palm axis (world x, y, m; empty when no lift test read one).
  int lift_moves = 0;
  std::optional<Eigen::Vector2d> lift_offset_xy;
  // The simulator's truth, for scoring and tests only (the controller never reads it): where the
  // object's centre of mass stood relative to the palm axis (world x, y, m) when the last squeeze
  // ended, before the last lift. The best hand position (physics::best_hand_xy) of the object
  // where the grasp left it; empty when no grasp was lifted.
  std::optional<Eigen::Vector2d> held_com_offset_xy;
  bool stable = false;      // stayed within the tolerances while lifted and held
  bool hold_tested = true;  // false: grasp.hold_test was off and `stable` is not measured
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
  // Health of the simulation (docs/physics.md, "Health checks"), checked after every step. When a
  // check failed, health_check names the first failure, health_step its step and health_warning
  // says it in one line (check, step, quantity, value and bound); the grasp is then never scored
  // as a normal grasp: stable is false and mu0 empty (the other fields are kept for diagnosis).
  // A non-finite state also ends the trial at once. health_warning is empty when healthy.
  HealthCheck health_check = HealthCheck::kNone;
  int64_t health_step = -1;
  std::string health_warning;
  HealthPeaks health_peaks;  // the largest values the checks saw
};

// Runs one trial. A fresh deterministic world per call and no state of this module outside the
// call (no globals, no caches; the only shared input is the immutable request.surface):
// thread-safe, and the result is a pure function of (request, options). Throws BadInput naming the
// key ("grasp.min_step_m: ...") unless options.IsValid, and std::invalid_argument for a null
// object, a finger count other than 2 or 3, an opening outside (fingertip radius, kHandReachM],
// or a surface built from another object (callers validate user input first and throw BadInput).
GraspResult run_grasp(const GraspRequest& request, const GraspOptions& options);

// Whether `azimuths_deg` can start a grasp with `fingers` fingers opened to `open_radius_m`: one
// finite azimuth per finger, and every two of them far enough apart that their fingertips do not
// overlap at the opening (2 asin(fingertip radius / opening) degrees at least). False with *why,
// one line.
bool start_azimuths_valid(const std::vector<double>& azimuths_deg, int fingers,
                          double open_radius_m, const GraspOptions& options, std::string* why);

// Height of the palm's underside above the table at the start (grasp.tip_height_m +
// grasp.finger_length_m - the palm's half thickness): the palm clears an object lower than this.
double palm_underside_m(const GraspOptions& options);

// Whether the configured fingertip height suits an object `height_m` high: its top lies below the
// palm's underside and above the bottom of the fingertips' line contact (grasp.tip_height_m -
// grasp.fingertip_length_m / 2). False with *why, one line naming grasp.tip_height_m. The
// controller never calls it; callers that know their objects (a run, `graspcue grasp`) check the
// configuration with it before grasping (docs/physics.md, "The scene").
bool tip_height_suits(double height_m, const GraspOptions& options, std::string* why);

// The contract's theta_H in [0, 360): 2 fingers, the direction from the finger-1 contact to the
// thumb contact; 3 fingers, from the centroid of the three contacts to the thumb contact (contacts
// projected onto the table). `contacts` are found by their `finger` index; NaN if one is missing.
double hand_orientation_deg(const std::vector<FingerContact>& contacts, int fingers);

}  // namespace graspcue::physics
