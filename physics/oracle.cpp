#include "physics/oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "physics/hand_sim.h"
#include "physics/mu0.h"

namespace graspcue::physics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Hit {
  double t = kInf;  // distance the fingertip centre travelled from its start
  Eigen::Vector3d normal_out = Eigen::Vector3d::Zero();
};

// First entry of the ray p0 + t u (t >= 0) into a convex part dilated by the fingertip radius
// (each face plane moved out by r): the fingertip centre's position when it first touches.
Hit enter_convex(const ConvexHull& part, const Eigen::Vector3d& p0, const Eigen::Vector3d& u,
                 double r) {
  double t_enter = -kInf, t_exit = kInf;
  Eigen::Vector3d entry_normal = Eigen::Vector3d::Zero();
  for (const FacePlane& f : part.faces) {
    const double along = f.normal_out.dot(u);
    const double gap = f.offset + r - f.normal_out.dot(p0);  // >= 0 inside this half-space
    if (std::abs(along) < 1e-12) {
      if (gap < 0) return {};  // parallel to the face and outside it: never enters
      continue;
    }
    const double t = gap / along;
    if (along < 0 && t > t_enter) {
      t_enter = t;
      entry_normal = f.normal_out;
    } else if (along > 0) {
      t_exit = std::min(t_exit, t);
    }
  }
  // No entering face, a miss, or a start inside (callers start outside the footprint).
  if (entry_normal.isZero() || t_enter > t_exit || t_enter < 0) return {};
  return {t_enter, entry_normal};
}

Hit enter_cylinder(double radius, double height, const Eigen::Vector3d& p0,
                   const Eigen::Vector3d& u, double r) {
  if (p0.z() < -r || p0.z() > height + r) return {};
  const Eigen::Vector2d p(p0.x(), p0.y()), d(u.x(), u.y());
  const double R = radius + r;
  const double a = d.squaredNorm(), b = 2 * p.dot(d), c = p.squaredNorm() - R * R;
  const double disc = b * b - 4 * a * c;
  if (a < 1e-24 || disc < 0) return {};
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  if (t < 0) return {};
  const Eigen::Vector2d radial = (p + t * d).normalized();
  return {t, Eigen::Vector3d(radial.x(), radial.y(), 0)};
}

// The contact of one finger closing from `start` (object frame) towards the hand's axis, or
// nothing when it reaches the axis (travel `reach`) without touching.
std::optional<ContactPoint> close_finger(const ObjectSurface& surface, const Eigen::Vector3d& start,
                                         const Eigen::Vector3d& inward, double reach, double r) {
  Hit best;
  if (surface.is_cylinder()) {
    best = enter_cylinder(surface.cylinder_radius(), surface.height(), start, inward, r);
  } else {
    for (const ConvexHull& part : surface.parts()) {
      const Hit h = enter_convex(part, start, inward, r);
      if (h.t < best.t) best = h;
    }
  }
  if (!(best.t <= reach)) return std::nullopt;
  const Eigen::Vector3d centre = start + best.t * inward;
  return ContactPoint{centre - r * best.normal_out, -best.normal_out};
}

// Golden-section search of the minimum of mu0 in [lo, hi] (a unimodal bracket around a scan
// minimum); returns the orientation.
template <class F>
double refine_minimum(const F& mu0_at, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = lo, b = hi;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = mu0_at(x1), f2 = mu0_at(x2);
  for (int i = 0; i < 40 && b - a > 1e-4; ++i) {
    if (f1 <= f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - g * (b - a), f1 = mu0_at(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + g * (b - a), f2 = mu0_at(x2);
    }
  }
  return (a + b) / 2;
}

}  // namespace

bool OracleOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(step_deg > 0 && step_deg <= 1)) return fail("oracle step_deg must be in (0, 1]");
  if (!(mu0_tolerance >= 0 && std::isfinite(mu0_tolerance))) {
    return fail("oracle mu0_tolerance must be finite and >= 0");
  }
  if (!(minimum_window_deg >= step_deg && minimum_window_deg < 90)) {
    return fail("oracle minimum_window_deg must be in [step_deg, 90)");
  }
  return true;
}

std::optional<double> closing_mu0_at(const ObjectSurface& surface, const Pose2D& pose,
                                     const OracleHand& hand,
                                     const std::vector<double>& azimuths_deg) {
  // Object frame: the hand's centre and directions turned by -yaw.
  const double yaw = deg_to_rad(pose.yaw_deg);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector2d rel = hand.center_xy - Eigen::Vector2d(pose.x, pose.y);
  const Eigen::Vector3d centre(cy * rel.x() + sy * rel.y(), -sy * rel.x() + cy * rel.y(),
                               hand.tip_height_m);
  const double reach = surface.footprint_radius() + rel.norm() + hand.fingertip_radius_m + 0.01;
  std::vector<ContactPoint> contacts;
  for (double azimuth : azimuths_deg) {
    const double a = deg_to_rad(azimuth) - yaw;
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0);
    const auto c =
        close_finger(surface, centre + reach * out, -out, reach, hand.fingertip_radius_m);
    if (!c) return std::nullopt;
    contacts.push_back(*c);
  }
  const Mu0Result m = compute_mu0(contacts);
  if (!m.feasible) return std::nullopt;
  return m.mu0;
}

std::optional<double> closing_mu0(const ObjectSurface& surface, const Pose2D& pose,
                                  const OracleHand& hand, double orientation_deg) {
  return closing_mu0_at(surface, pose, hand, nominal_world_azimuths(hand.fingers, orientation_deg));
}

std::vector<double> nominal_world_azimuths(int fingers, double orientation_deg) {
  std::vector<double> azimuths = nominal_azimuths_deg(fingers);
  for (double& a : azimuths) a += orientation_deg;
  return azimuths;
}

bool PlacementOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(min_step_deg > 0 && min_step_deg <= start_step_deg && start_step_deg <= 30)) {
    return fail("placement steps must satisfy 0 < min_step_deg <= start_step_deg <= 30");
  }
  if (!(max_move_deg > 0 && max_move_deg <= 90))
    return fail("placement max_move_deg must be in (0, 90]");
  if (max_evaluations < 1) return fail("placement max_evaluations must be >= 1");
  return true;
}

std::optional<FingerPlacement> best_finger_placement(const ObjectSurface& surface,
                                                     const Pose2D& pose, const OracleHand& hand,
                                                     double orientation_deg,
                                                     const PlacementOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const std::vector<double> start = nominal_world_azimuths(hand.fingers, orientation_deg);
  FingerPlacement best{start, 0.0};
  const std::optional<double> first = closing_mu0_at(surface, pose, hand, start);
  if (!first) return std::nullopt;
  best.mu0 = *first;
  // Compass search: each finger in turn tries a step either way and keeps it when mu0 falls;
  // when no finger can, the step halves. Deterministic, and the start is kept when nothing in
  // reach is better (a zero-mu0 nominal grasp stays as it is).
  int evaluations = 1;
  for (double step = options.start_step_deg; step >= options.min_step_deg; step /= 2) {
    bool improved = true;
    while (improved && evaluations < options.max_evaluations) {
      improved = false;
      for (size_t k = 0; k < start.size() && evaluations < options.max_evaluations; ++k) {
        for (const double sign : {1.0, -1.0}) {
          std::vector<double> trial = best.azimuths_deg;
          trial[k] += sign * step;
          if (std::abs(trial[k] - start[k]) > options.max_move_deg) continue;
          const std::optional<double> m = closing_mu0_at(surface, pose, hand, trial);
          ++evaluations;
          if (m && *m < best.mu0 - 1e-12) {
            best = {trial, *m};
            improved = true;
            break;
          }
        }
      }
    }
  }
  for (double& a : best.azimuths_deg) a = wrap_deg(a);
  return best;
}

std::optional<double> OrientationOracle::nearest_optimum_deg(double orientation_deg) const {
  if (none || all_optimal || optima_deg.empty()) return std::nullopt;
  double best = kInf, nearest = optima_deg.front();
  for (double o : optima_deg) {
    const double d = std::abs(wrap_deg(orientation_deg - o + 180.0) - 180.0);
    if (d < best) best = d, nearest = o;
  }
  return nearest;
}

std::optional<double> OrientationOracle::distance_deg(double orientation_deg) const {
  if (none) return std::nullopt;
  if (all_optimal) return 0.0;
  const std::optional<double> nearest = nearest_optimum_deg(orientation_deg);
  if (!nearest) return kInf;
  return std::abs(wrap_deg(orientation_deg - *nearest + 180.0) - 180.0);
}

OrientationOracle orientation_oracle(const ObjectSurface& surface, const Pose2D& pose,
                                     const OracleHand& hand, const OracleOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (hand.fingers != 2 && hand.fingers != 3) {
    throw std::invalid_argument("oracle: fingers must be 2 or 3");
  }
  auto mu0_at = [&](double deg) {
    const std::optional<double> m = closing_mu0(surface, pose, hand, deg);
    return m ? *m : kInf;
  };
  const int n = static_cast<int>(std::lround(360.0 / options.step_deg));
  const double step = 360.0 / n;
  std::vector<double> mu0(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) mu0[static_cast<size_t>(i)] = mu0_at(i * step);

  OrientationOracle o;
  o.mu0_min = kInf;
  o.mu0_max = -kInf;
  bool every_feasible = true;
  for (double m : mu0) {
    if (!std::isfinite(m)) {
      every_feasible = false;
      continue;
    }
    o.mu0_min = std::min(o.mu0_min, m);
    o.mu0_max = std::max(o.mu0_max, m);
  }
  if (!std::isfinite(o.mu0_min)) {
    o.none = true;
    o.mu0_min = o.mu0_max = 0;
    return o;
  }
  if (every_feasible && o.mu0_max - o.mu0_min <= options.mu0_tolerance) {
    o.all_optimal = true;
    return o;
  }
  const int window = std::max(1, static_cast<int>(std::lround(options.minimum_window_deg / step)));
  auto at = [&](int i) { return mu0[static_cast<size_t>(((i % n) + n) % n)]; };
  std::vector<int> minima;
  for (int i = 0; i < n; ++i) {
    const double m = mu0[static_cast<size_t>(i)];
    if (!(m <= o.mu0_min + options.mu0_tolerance)) continue;
    bool lowest = true;
    for (int k = -window; k <= window && lowest; ++k) lowest = m <= at(i + k);
    if (lowest) minima.push_back(i);
  }
  for (size_t j = 0; j < minima.size(); ++j) {
    const int i = minima[j];
    const bool plateau = at(i - 1) == at(i) || at(i + 1) == at(i);
    const double deg = plateau ? i * step : refine_minimum(mu0_at, (i - 1) * step, (i + 1) * step);
    o.optima_deg.push_back(wrap_deg(deg));
  }
  std::sort(o.optima_deg.begin(), o.optima_deg.end());
  return o;
}

Eigen::Vector2d best_hand_xy(const ObjectSurface& surface, const Pose2D& pose) {
  return pose_point(pose, surface.centre_of_mass()).head<2>();
}

}  // namespace graspcue::physics
