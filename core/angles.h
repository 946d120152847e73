#pragma once
// Angle helpers. Boundaries (CLI, JSON, CSV, config) speak degrees; internals may use radians.
#include <cmath>

namespace graspcue {

constexpr double kPi = 3.14159265358979323846;

constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }

// Wraps to [0, period). period must be > 0.
double wrap_deg(double deg, double period = 360.0);
// Wraps to [-period/2, period/2).
double wrap_signed_deg(double deg, double period = 360.0);
// Signed difference a - b wrapped to [-period/2, period/2).
inline double diff_deg(double a, double b, double period = 360.0) {
  return wrap_signed_deg(a - b, period);
}
// Unsigned distance between two angles modulo a period, in [0, period/2].
double dist_deg(double a, double b, double period = 360.0);
// Radian versions.
double wrap_rad(double rad);         // [0, 2 pi)
double wrap_signed_rad(double rad);  // [-pi, pi)

}  // namespace graspcue
