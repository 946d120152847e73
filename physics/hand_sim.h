#pragma once
// The Bullet scene of one grasp trial (docs/physics.md): a static table, the object, and an arm
// with a three-fingered hand as one btMultiBody, every joint driven by a motor. This header keeps
// Bullet out (pimpl); the controller in grasp.cpp talks to the hand only through joint commands,
// joint positions (proprioception) and tactile contacts, like the real controller.
//
// Joints: arm x, y, z (prismatic, world axes), hand yaw (revolute, vertical) -> palm; per finger
// f = 0 (thumb), 1, 2: azimuth (revolute about the palm's vertical axis) -> radial slide
// (prismatic, closing towards the palm axis) -> fingertip (vertical capsule).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/object.h"
#include "physics/grasp_options.h"
#include "physics/object_surface.h"
#include "physics/sim_health.h"

namespace graspcue::physics {

// The hand's part of a trial's start: all the hand is told before its first touch. It holds
// sensed and configured values only, never the object's shape or pose (docs/physics.md, "The
// scene").
struct HandStart {
  Eigen::Vector2d hand_xy = Eigen::Vector2d::Zero();  // where the arm centres the hand
  double hand_yaw_rad = 0;
  double tip_height_m = 0.02;                     // height of the fingertip centres
  std::array<double, 3> azimuth_rad = {0, 0, 0};  // finger azimuths in the hand frame
  double open_radius_m = 0.07;                    // initial radial position of every fingertip
};

// The world's part: the object Bullet simulates. Only the simulation and the tactile sensor model
// see it.
struct WorldSetup {
  const ObjectModel* object = nullptr;
  const ObjectSurface* surface = nullptr;
  Pose2D object_pose;
  // Further objects on the table (a scene with several objects, docs/physics.md, "Grasping in
  // clutter"): fixed bodies the hand and the object collide with. The tactile sensor reads
  // `object` only, and they do not move, so the next image of the scene shows them as placed.
  struct Obstacle {
    const ObjectModel* object = nullptr;
    const ObjectSurface* surface = nullptr;
    Pose2D pose;
  };
  std::vector<Obstacle> obstacles;
};

struct HandSimSetup {
  WorldSetup world;
  HandStart hand;
};

// One tactile reading from the contact manifolds between a fingertip and the object.
struct RawTouch {
  bool touching = false;
  int points = 0;             // manifold points within the touch distance
  double min_distance = 0;    // smallest signed distance among them (m)
  double normal_impulse = 0;  // sum of their normal impulses in the last step
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  // mean point on the object's surface
};

int64_t raw_step_world(const HandSimSetup& setup, const GraspOptions& options, int64_t steps,
                       bool squeeze);

// The hand's start (docs/physics.md, "The scene") from what the hand is told, and nothing about
// the object: centred on hand_xy (visual servoing, or the pose for `graspcue grasp`), turned to the
// start orientation, fingertips at grasp.tip_height_m, open to `open_radius_m` when it is given
// (the sensed opening) and to grasp.open_radius_m otherwise; 2 fingers: thumb at 0 and finger 1
// at 180 deg (finger 2 parked at 90 deg, unused), 3 fingers: 0, +120, -120 deg in the hand frame.
// `azimuths_deg` (hand frame, thumb first), when not empty, replaces the nominal azimuths.
HandStart hand_start(const Eigen::Vector2d& hand_xy, double orientation_deg, int fingers,
                     std::optional<double> open_radius_m, const GraspOptions& options,
                     const std::vector<double>& azimuths_deg = {});

class HandSim {
 public:
  HandSim(const HandSimSetup& setup, const GraspOptions& options);
  ~HandSim();
  HandSim(const HandSim&) = delete;
  HandSim& operator=(const HandSim&) = delete;

  // One Bullet step, then the health checks (sim_health.h) on the new state.
  void step();
  int64_t steps() const { return steps_; }
  // The first failed health check since the start (check kNone while healthy), the step count at
  // which it failed, and the largest values the checks saw.
  const HealthIssue& health_issue() const { return health_issue_; }
  int64_t health_step() const { return health_step_; }
  const HealthPeaks& health_peaks() const { return health_peaks_; }
  // The state the checks see, now.
  HealthSample health_sample() const;
  // While held (squeeze, lift, hold) the table's edges are not checked.
  void set_object_held(bool held) { held_ = held; }
  // Test hook: applies `fault` at the start of step fault.at_step.
  void set_fault(const SimFault& fault) { fault_ = fault; }
  // For benchmarks: time spent inside Bullet's stepSimulation (off unless enabled: the clock
  // reads cost ~40 ns a step).
  void enable_step_timer() { timing_ = true; }
  double step_seconds() const { return step_seconds_; }
  double health_seconds() const { return health_seconds_; }  // inside the health checks
  double time() const { return static_cast<double>(steps_) * dt_; }
  double dt() const { return dt_; }

  // Proprioception: joint positions (finger radius in m, azimuth in rad in the hand frame).
  double finger_radius(int f) const;
  double finger_azimuth(int f) const;
  double arm_z() const;

  // Commands. Position moves follow a minimum-jerk profile with the given peak speed.
  void move_finger_radius(int f, double target, double peak_speed, double max_force);
  void move_finger_azimuth(int f, double target_rad, double peak_speed_rad);
  void close_finger(int f, double speed, double max_force);  // velocity control, inward
  void hold_finger(int f, double max_force);                 // hold the current radius
  // A radial spring whose rest point moves `depth` inside the current radius within `ramp_s`:
  // then pushes with about `force` while the object stays put, more or less as it moves
  // (a stable balance between opposing fingers, unlike saturated force limits).
  void squeeze_finger(int f, double force, double depth, double ramp_s);
  void move_arm_z(double target, double duration);
  // The wrist: moves the hand over the table to `target` (world x, y of the palm axis, m) on a
  // minimum-jerk trajectory of `duration` seconds (the arm's x and y joints).
  void move_arm_xy(const Eigen::Vector2d& target, double duration);
  Eigen::Vector2d arm_xy() const;   // where the x and y joints hold the palm axis now
  bool motion_done(int dof) const;  // trajectory time elapsed
  static int radial_dof(int f) { return 5 + 2 * f; }
  static int azimuth_dof(int f) { return 4 + 2 * f; }
  static int arm_x_dof() { return 0; }
  static int arm_y_dof() { return 1; }
  static int arm_z_dof() { return 2; }

  RawTouch finger_touch(int f, double max_distance) const;
  // What a force sensor in fingertip f reads: the force the object exerted on it in the last step
  // (N, world frame) and that force's moment about `about_world` (N m), summed over the contact
  // points (normal and both friction impulses, divided by the step). Only for a hand simulated
  // with grasp.lift_tests > 0 (the solver keeps the torsional impulses only then); std::logic_error
  // otherwise.
  struct Load {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  };
  Load fingertip_load(int f, const Eigen::Vector3d& about_world) const;
  // Whether fingertip f overlaps one of the world's obstacles by more than `depth` (m) where it
  // stands now: what the hand feels when it is lowered with that fingertip onto a neighbouring
  // object (docs/physics.md, "Grasping in clutter"). False without obstacles.
  bool fingertip_on_obstacle(int f, double depth) const;
  Eigen::Vector3d fingertip_centre_world(int f) const;
  Eigen::Isometry3d world_from_object() const;
  Eigen::Isometry3d world_from_palm() const;

 private:
  friend int64_t raw_step_world(const HandSimSetup&, const GraspOptions&, int64_t, bool);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double dt_;
  int64_t steps_ = 0;
  bool timing_ = false;
  double step_seconds_ = 0;
  double health_seconds_ = 0;
  bool held_ = false;
  std::optional<SimFault> fault_;
  HealthIssue health_issue_;
  int64_t health_step_ = -1;
  HealthPeaks health_peaks_;
  void check_health();
  void apply_fault(const SimFault& fault);
};

struct GraspRequest;
struct GraspResult;
// run_grasp (grasp.h) that also reports the time spent inside Bullet's stepSimulation and inside
// the health checks, for the controller-overhead benchmark.
GraspResult run_grasp_profiled(const GraspRequest& request, const GraspOptions& options,
                               double* bullet_seconds, double* health_seconds = nullptr);

// For the raw-stepping benchmark: builds the same world and calls Bullet's stepSimulation
// `steps` times with no controller and no queries. With `squeeze` the fingers close on the object
// with the squeeze force (the contact load of a grasp); otherwise every motor holds its position.
int64_t raw_step_world(const HandSimSetup& setup, const GraspOptions& options, int64_t steps,
                       bool squeeze);

}  // namespace graspcue::physics
