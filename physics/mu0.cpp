#include "physics/mu0.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace graspcue::physics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
// Contacts closer than this fraction of the coordinates' magnitude are one point: rounding
// noise, not geometry.
constexpr double kCoincidentRel = 1e-12;
// |(p1 - p0) x (p2 - p0)| below this fraction of the longest edge squared: collinear contacts.
constexpr double kCollinearRel = 1e-9;
// |(a, b)| below this fraction of sum |r_i|: the moment vanishes for every psi.
constexpr double kFreeRotationRel = 1e-12;

// cos and sin of the star offsets alpha_i = sigma * 120 i degrees, i = 0, 1, 2.
constexpr double kCosStar[3] = {1.0, -0.5, -0.5};
constexpr double kSinStar[3] = {0.0, 0.86602540378443864676, -0.86602540378443864676};

struct Candidate {
  double max_tan = kInf;
  std::array<Eigen::Vector3d, 3> u;
};

// Minimises a function of an angle over [0, 2 pi): a dense scan finds the basin, golden-section
// search polishes it. Used only for the degenerate sets where no closed form fixes the angle.
template <class F>
double minimise_over_angle(F&& f, double* best_angle) {
  constexpr int kScan = 720;
  const double step = 2.0 * kPi / kScan;
  double best = kInf, best_x = 0.0;
  for (int i = 0; i < kScan; ++i) {
    const double x = i * step;
    const double v = f(x);
    if (v < best) {
      best = v;
      best_x = x;
    }
  }
  if (best == kInf) {
    *best_angle = 0.0;
    return kInf;
  }
  double lo = best_x - step, hi = best_x + step;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 80; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  const double x = f1 < f2 ? x1 : x2;
  const double v = std::min(f1, f2);
  if (v < best) {
    best = v;
    best_x = x;
  }
  *best_angle = best_x;
  return best;
}

// Forces of a star with common rotation (cos psi, sin psi) in the plane (e1, e2), order sigma.
void star_directions(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, double cp, double sp,
                     int sigma, std::array<Eigen::Vector3d, 3>* u) {
  for (int i = 0; i < 3; ++i) {
    const double ca = kCosStar[i], sa = sigma * kSinStar[i];
    // cos/sin(psi + alpha_i) by the addition theorem.
    (*u)[i] = (cp * ca - sp * sa) * e1 + (sp * ca + cp * sa) * e2;
  }
}

double star_max_tan(const std::array<Eigen::Vector3d, 3>& u, const Eigen::Vector3d* n) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    worst = std::max(worst, friction_tan(u[i], n[i]));
    if (worst == kInf) break;
  }
  return worst;
}

void keep_better(const Candidate& c, Candidate* best) {
  if (c.max_tan < best->max_tan) *best = c;
}

// The closed form for one cyclic order in a fixed plane: returns the better of psi0 and psi0 + pi.
// x, y: contact coordinates relative to their centroid in (e1, e2). Returns false (and leaves
// *best alone) when the moment vanishes for every psi: then the caller searches psi.
bool closed_form_order(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const double* x,
                       const double* y, double r_sum, int sigma, const Eigen::Vector3d* n,
                       Candidate* best) {
  // Moment about the centroid (along e1 x e2) of unit forces at angles psi + alpha_i:
  //   sum x_i sin(psi + a_i) - y_i cos(psi + a_i) = a sin(psi) + b cos(psi).
  double a = 0.0, b = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double ca = kCosStar[i], sa = sigma * kSinStar[i];
    a += x[i] * ca + y[i] * sa;
    b += x[i] * sa - y[i] * ca;
  }
  const double h = std::hypot(a, b);
  if (!(h > kFreeRotationRel * r_sum)) return false;
  // a sin(psi) + b cos(psi) = 0 at psi0 = atan2(-b, a) and psi0 + pi (all forces reversed).
  const double cp = a / h, sp = -b / h;
  Candidate c;
  star_directions(e1, e2, cp, sp, sigma, &c.u);
  c.max_tan = star_max_tan(c.u, n);
  keep_better(c, best);
  for (auto& v : c.u) v = -v;
  c.max_tan = star_max_tan(c.u, n);
  keep_better(c, best);
  return true;
}

Mu0Result finish(const Candidate& best, size_t count) {
  Mu0Result r;
  if (best.max_tan < kInf) {
    r.feasible = true;
    r.mu0 = best.max_tan;
    for (size_t i = 0; i < count; ++i) r.force_directions[i] = best.u[i];
  }
  return r;
}

Mu0Result two_contacts(const Eigen::Vector3d* p, const Eigen::Vector3d* n, double coord_scale) {
  const Eigen::Vector3d d = p[1] - p[0];
  const double len = d.norm();
  Candidate best;
  if (!(len > kCoincidentRel * coord_scale)) return finish(best, 2);
  // Equal and opposite forces are moment-free only along the joining line; each pushes towards
  // the other contact.
  Candidate c;
  c.u[0] = d / len;
  c.u[1] = -c.u[0];
  c.u[2].setZero();
  c.max_tan = std::max(friction_tan(c.u[0], n[0]), friction_tan(c.u[1], n[1]));
  keep_better(c, &best);
  return finish(best, 2);
}

Mu0Result three_contacts(const Eigen::Vector3d* p, const Eigen::Vector3d* n, double coord_scale) {
  Candidate best;
  const Eigen::Vector3d centroid = (p[0] + p[1] + p[2]) / 3.0;
  const Eigen::Vector3d r[3] = {p[0] - centroid, p[1] - centroid, p[2] - centroid};
  const Eigen::Vector3d edge[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
  int longest = 0;
  for (int i = 1; i < 3; ++i) {
    if (edge[i].squaredNorm() > edge[longest].squaredNorm()) longest = i;
  }
  const double l_max = edge[longest].norm();
  if (!(l_max > kCoincidentRel * coord_scale)) return finish(best, 3);
  const double r_sum = r[0].norm() + r[1].norm() + r[2].norm();

  const Eigen::Vector3d e1 = edge[longest] / l_max;
  const Eigen::Vector3d k = edge[0].cross(-edge[2]);
  if (k.norm() > kCollinearRel * l_max * l_max) {
    // The normal case: the forces lie in the contacts' plane.
    const Eigen::Vector3d e2 = k.normalized().cross(e1);
    double x[3], y[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = r[i].dot(e1);
      y[i] = r[i].dot(e2);
    }
    for (int sigma : {1, -1}) {
      if (closed_form_order(e1, e2, x, y, r_sum, sigma, n, &best)) continue;
      // Equilateral contacts in this order: every rotation is moment-free, take the best.
      Candidate c;
      double psi = 0.0;
      auto cost = [&](double angle) {
        std::array<Eigen::Vector3d, 3> u;
        star_directions(e1, e2, std::cos(angle), std::sin(angle), sigma, &u);
        return star_max_tan(u, n);
      };
      c.max_tan = minimise_over_angle(cost, &psi);
      star_directions(e1, e2, std::cos(psi), std::sin(psi), sigma, &c.u);
      keep_better(c, &best);
    }
    return finish(best, 3);
  }

  // Collinear contacts: any plane through their line works; psi is fixed in plane coordinates
  // (the y_i vanish), the plane's turn phi about the line is searched.
  const Eigen::Vector3d g1 = e1.unitOrthogonal();
  const Eigen::Vector3d g2 = e1.cross(g1);
  double x[3], y[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) x[i] = r[i].dot(e1);
  // phi over the full circle also covers the mirrored plane (e2 -> -e2).
  for (int sigma : {1, -1}) {
    auto cost = [&](double phi) {
      const Eigen::Vector3d e2 = std::cos(phi) * g1 + std::sin(phi) * g2;
      Candidate c;
      closed_form_order(e1, e2, x, y, r_sum, sigma, n, &c);
      return c.max_tan;
    };
    double phi = 0.0;
    if (minimise_over_angle(cost, &phi) == kInf) continue;
    const Eigen::Vector3d e2 = std::cos(phi) * g1 + std::sin(phi) * g2;
    closed_form_order(e1, e2, x, y, r_sum, sigma, n, &best);
  }
  return finish(best, 3);
}

}  // namespace

double friction_tan(const Eigen::Vector3d& force, const Eigen::Vector3d& normal) {
  const double c = force.dot(normal);
  if (!(c > 0.0)) return kInf;
  // tan = |f x n| / (f . n): the lengths cancel, and this stays accurate near 0 and 90 degrees.
  return force.cross(normal).norm() / c;
}

Mu0Result compute_mu0(const std::vector<ContactPoint>& contacts) {
  const size_t count = contacts.size();
  if (count != 2 && count != 3) {
    throw std::invalid_argument("mu0 needs 2 or 3 contacts, got " + std::to_string(count));
  }
  Eigen::Vector3d p[3], n[3];
  double coord_scale = 0.0;
  for (size_t i = 0; i < count; ++i) {
    p[i] = contacts[i].position;
    const Eigen::Vector3d& normal = contacts[i].normal;
    if (!p[i].allFinite() || !normal.allFinite()) {
      throw std::invalid_argument("mu0: contact " + std::to_string(i) +
                                  " has a non-finite coordinate");
    }
    const double len = normal.norm();
    if (!(len > 0.0) || !std::isfinite(len)) {
      throw std::invalid_argument("mu0: contact " + std::to_string(i) +
                                  " has a zero-length normal");
    }
    n[i] = normal / len;
    coord_scale = std::max(coord_scale, p[i].cwiseAbs().maxCoeff());
  }
  return count == 2 ? two_contacts(p, n, coord_scale) : three_contacts(p, n, coord_scale);
}

}  // namespace graspcue::physics
