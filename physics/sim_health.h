#pragma once
// Health checks of the simulated state, in the spirit of MuJoCo's mj_checkPos / mj_checkVel /
// mj_checkAcc (docs/physics.md, "Health checks"): after every Bullet step of a grasp the object's
// and the hand's state are checked for non-finite numbers, runaway speeds, deep penetration and
// an object that left the table. check_state is a pure function of one sampled state, so every
// check can be tested on states built to violate it. No Bullet here.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace graspcue::physics {

// The table of every trial: a static slab whose top, z = 0, spans [-h, h] x [-h, h].
inline constexpr double kTableHalfExtentM = 0.5;
// The arm and hand's joints: x, y, z, yaw, then (azimuth, radial) per finger.
inline constexpr int kHandJoints = 10;

enum class HealthCheck {
  kNone = 0,
  kNonFinite,    // a position, orientation or velocity of the object or a joint is NaN or inf
  kRunaway,      // a speed above its bound (far beyond anything a grasp produces)
  kPenetration,  // a contact deeper than its bound
  kLeftTable,    // the object's centre of mass is below the table top, or beyond its edges
};
// "non_finite", "runaway", "penetration", "left_table" ("" for kNone).
const char* health_check_name(HealthCheck check);

// Bounds of the checks; docs/physics.md gives each one's reason and the largest value measured
// in normal grasps.
struct HealthLimits {
  double max_speed_mps = 5.0;              // object's linear speed, every prismatic joint's speed
  double max_angular_speed_radps = 200.0;  // object's angular speed, every revolute joint's speed
  double max_penetration_m = 0.01;         // the deepest contact may be at most this far inside
  double table_half_extent_m = kTableHalfExtentM;
};

struct JointState {
  double position = 0;  // m (prismatic) or rad (revolute)
  double velocity = 0;  // m/s or rad/s
  bool prismatic = true;
};

// One sampled state, SI units, world frame.
struct HealthSample {
  Eigen::Vector3d object_position = Eigen::Vector3d::Zero();         // centre of mass
  Eigen::Vector4d object_orientation = Eigen::Vector4d(0, 0, 0, 1);  // quaternion x, y, z, w
  Eigen::Vector3d object_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_angular_velocity = Eigen::Vector3d::Zero();
  std::array<JointState, kHandJoints> joints{};
  // Smallest signed distance over all contact points of the object (table and hand); positive or
  // zero when nothing penetrates. 0 without contacts.
  double min_contact_distance_m = 0;
  // The hand holds the object (squeeze, lift, hold): the table's edges are then not checked.
  bool held = false;
};

// The first failed check, in the order non-finite, runaway, penetration, left table (within one
// check: object before joints, joints in order). check == kNone when the state is healthy.
struct HealthIssue {
  HealthCheck check = HealthCheck::kNone;
  const char* quantity = "";  // what failed, e.g. "object speed", "joint velocity"
  int joint = -1;             // the joint index for a joint quantity, else -1
  double value = 0;           // the offending value (SI)
  double bound = 0;           // the bound it broke (SI)
  const char* unit = "";      // of value and bound: "m", "m/s", "rad/s" ("" for a non-finite)
};

HealthIssue check_state(const HealthSample& sample, const HealthLimits& limits = {});

// One line naming the check, the step and the value, e.g.
// "runaway at step 812: object speed 12.3 m/s exceeds 5 m/s". Empty for a healthy issue.
std::string describe_health_issue(const HealthIssue& issue, int64_t step);

// The largest values the checks saw during a trial (diagnostics and the tests' margins).
struct HealthPeaks {
  double object_speed_mps = 0;
  double object_angular_speed_radps = 0;
  double joint_speed_mps = 0;            // largest prismatic joint speed
  double joint_angular_speed_radps = 0;  // largest revolute joint speed
  double penetration_m = 0;              // deepest contact (>= 0; 0 when nothing penetrated)
};
// Raises the peaks to this sample's values (non-finite values are left to check_state).
void update_peaks(const HealthSample& sample, HealthPeaks* peaks);

// Test hook (tests only, never set by the program): at the start of step `at_step` the object's
// state is overwritten, to make a check fire inside a real grasp.
struct SimFault {
  int64_t at_step = -1;
  std::optional<Eigen::Vector3d> object_velocity;                // m/s, replaces the velocity
  std::optional<Eigen::Vector3d> object_angular_velocity;        // rad/s, replaces it
  Eigen::Vector3d object_translation = Eigen::Vector3d::Zero();  // m, added to the position
};

}  // namespace graspcue::physics
