#include "physics/sim_health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace graspcue::physics {

const char* health_check_name(HealthCheck check) {
  switch (check) {
    case HealthCheck::kNone:
      return "";
    case HealthCheck::kNonFinite:
      return "non_finite";
    case HealthCheck::kRunaway:
      return "runaway";
    case HealthCheck::kPenetration:
      return "penetration";
    case HealthCheck::kLeftTable:
      return "left_table";
  }
  return "";
}

namespace {

HealthIssue issue(HealthCheck check, const char* quantity, int joint, double value, double bound,
                  const char* unit = "") {
  HealthIssue out;
  out.unit = unit;
  out.check = check;
  out.quantity = quantity;
  out.joint = joint;
  out.value = value;
  out.bound = bound;
  return out;
}

// The first non-finite component of v (or 0 when all are finite).
template <class V>
double first_non_finite(const V& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return v[i];
  }
  return 0;
}

}  // namespace

HealthIssue check_state(const HealthSample& s, const HealthLimits& limits) {
  // 1. Non-finite state (mj_checkPos, mj_checkVel; a non-finite acceleration shows here one step
  //    later, as a non-finite velocity).
  if (!s.object_position.allFinite()) {
    return issue(HealthCheck::kNonFinite, "object position", -1,
                 first_non_finite(s.object_position), 0);
  }
  if (!s.object_orientation.allFinite()) {
    return issue(HealthCheck::kNonFinite, "object orientation", -1,
                 first_non_finite(s.object_orientation), 0);
  }
  if (!s.object_velocity.allFinite()) {
    return issue(HealthCheck::kNonFinite, "object velocity", -1,
                 first_non_finite(s.object_velocity), 0);
  }
  if (!s.object_angular_velocity.allFinite()) {
    return issue(HealthCheck::kNonFinite, "object angular velocity", -1,
                 first_non_finite(s.object_angular_velocity), 0);
  }
  for (int j = 0; j < kHandJoints; ++j) {
    if (!std::isfinite(s.joints[j].position)) {
      return issue(HealthCheck::kNonFinite, "joint position", j, s.joints[j].position, 0);
    }
    if (!std::isfinite(s.joints[j].velocity)) {
      return issue(HealthCheck::kNonFinite, "joint velocity", j, s.joints[j].velocity, 0);
    }
  }
  if (!std::isfinite(s.min_contact_distance_m)) {
    return issue(HealthCheck::kNonFinite, "contact distance", -1, s.min_contact_distance_m, 0);
  }
  // 2. Runaway speeds.
  const double speed = s.object_velocity.norm();
  if (speed > limits.max_speed_mps) {
    return issue(HealthCheck::kRunaway, "object speed", -1, speed, limits.max_speed_mps, "m/s");
  }
  const double spin = s.object_angular_velocity.norm();
  if (spin > limits.max_angular_speed_radps) {
    return issue(HealthCheck::kRunaway, "object angular speed", -1, spin,
                 limits.max_angular_speed_radps, "rad/s");
  }
  for (int j = 0; j < kHandJoints; ++j) {
    const double v = std::fabs(s.joints[j].velocity);
    const double bound =
        s.joints[j].prismatic ? limits.max_speed_mps : limits.max_angular_speed_radps;
    if (v > bound) {
      return issue(HealthCheck::kRunaway, "joint speed", j, v, bound,
                   s.joints[j].prismatic ? "m/s" : "rad/s");
    }
  }
  // 3. Deep penetration.
  if (s.min_contact_distance_m < -limits.max_penetration_m) {
    return issue(HealthCheck::kPenetration, "contact penetration", -1, -s.min_contact_distance_m,
                 limits.max_penetration_m, "m");
  }
  // 4. The object left the table: its centre of mass, which lies above the top for any object
  //    resting on it, fell below the top, or (while not held) moved beyond an edge.
  if (s.object_position.z() < 0) {
    return issue(HealthCheck::kLeftTable, "object height above the table", -1,
                 s.object_position.z(), 0, "m");
  }
  if (!s.held) {
    const double off = std::max(std::fabs(s.object_position.x()), std::fabs(s.object_position.y()));
    if (off > limits.table_half_extent_m) {
      return issue(HealthCheck::kLeftTable, "object distance from the table centre line", -1, off,
                   limits.table_half_extent_m, "m");
    }
  }
  return {};
}

std::string describe_health_issue(const HealthIssue& issue, int64_t step) {
  if (issue.check == HealthCheck::kNone) return "";
  std::string what = issue.quantity;
  if (issue.joint >= 0) what += " " + std::to_string(issue.joint);
  char buf[256];
  switch (issue.check) {
    case HealthCheck::kNonFinite:
      std::snprintf(buf, sizeof buf, "%s at step %lld: %s is %g", health_check_name(issue.check),
                    static_cast<long long>(step), what.c_str(), issue.value);
      break;
    case HealthCheck::kLeftTable:
      if (issue.bound == 0) {
        std::snprintf(buf, sizeof buf, "%s at step %lld: %s %.6g m is below 0",
                      health_check_name(issue.check), static_cast<long long>(step), what.c_str(),
                      issue.value);
        break;
      }
      [[fallthrough]];
    default:
      std::snprintf(buf, sizeof buf, "%s at step %lld: %s %.6g %s exceeds %.6g %s",
                    health_check_name(issue.check), static_cast<long long>(step), what.c_str(),
                    issue.value, issue.unit, issue.bound, issue.unit);
      break;
  }
  return buf;
}

void update_peaks(const HealthSample& s, HealthPeaks* p) {
  auto raise = [](double* peak, double v) {
    if (std::isfinite(v)) *peak = std::max(*peak, v);
  };
  raise(&p->object_speed_mps, s.object_velocity.norm());
  raise(&p->object_angular_speed_radps, s.object_angular_velocity.norm());
  for (const JointState& j : s.joints) {
    raise(j.prismatic ? &p->joint_speed_mps : &p->joint_angular_speed_radps, std::fabs(j.velocity));
  }
  raise(&p->penetration_m, -s.min_contact_distance_m);
}

}  // namespace graspcue::physics
