// mu0 known answers (docs/objects.md, "Grasp quality mu0"), invariances, infeasible sets,
// degenerate sets, and a brute-force reference that scans the star rotation psi densely and finds
// the zero-moment rotations numerically from the 3D moment vector (no closed form).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/rng.h"
#include "physics/mu0.h"

namespace graspcue::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kTan30 = std::tan(kPi / 6.0);

ContactPoint contact(Eigen::Vector3d p, Eigen::Vector3d n) { return {p, n}; }

Eigen::Vector3d planar(double angle_deg, double length = 1.0, double z = 0.0) {
  const double a = angle_deg * kPi / 180.0;
  return {length * std::cos(a), length * std::sin(a), z};
}

// Equilateral triangular prism with 6 cm sides (the built-in): outward face normals at 60, 180
// and 300 degrees, face centres at the inradius side / (2 sqrt 3) from the axis, 2 cm up.
std::vector<ContactPoint> triangle_face_centres(const std::vector<int>& faces) {
  const double inradius = 0.06 / (2.0 * std::sqrt(3.0));
  std::vector<ContactPoint> c;
  for (int f : faces) {
    const double outward_deg = 60.0 + 120.0 * f;
    c.push_back(contact(planar(outward_deg, inradius, 0.02), -planar(outward_deg)));
  }
  return c;
}

// Reference: for each cyclic order, scan psi over the circle, bracket the sign changes of the
// moment about the contact-plane normal (computed as a 3D cross-product sum), bisect, and keep
// the best pushing candidate. Infinity when none pushes.
double reference_mu0_3(const std::vector<ContactPoint>& c) {
  const Eigen::Vector3d centroid = (c[0].position + c[1].position + c[2].position) / 3.0;
  const Eigen::Vector3d k =
      (c[1].position - c[0].position).cross(c[2].position - c[0].position).normalized();
  const Eigen::Vector3d e1 = (c[1].position - c[0].position).normalized();
  const Eigen::Vector3d e2 = k.cross(e1);
  double best = std::numeric_limits<double>::infinity();
  for (int sigma : {1, -1}) {
    auto forces = [&](double psi, Eigen::Vector3d* u) {
      for (int i = 0; i < 3; ++i) {
        const double t = psi + sigma * 2.0 * kPi * i / 3.0;
        u[i] = std::cos(t) * e1 + std::sin(t) * e2;
      }
    };
    auto moment = [&](double psi) {
      Eigen::Vector3d u[3];
      forces(psi, u);
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (int i = 0; i < 3; ++i) m += (c[i].position - centroid).cross(u[i]);
      return m.dot(k);
    };
    // a sin + b cos has two simple roots per order: a dense scan brackets both.
    const int n = 4000;
    for (int s = 0; s < n; ++s) {
      double lo = 2.0 * kPi * s / n, hi = 2.0 * kPi * (s + 1) / n;
      double m_lo = moment(lo), m_hi = moment(hi);
      if ((m_lo > 0) == (m_hi > 0)) continue;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double m_mid = moment(mid);
        if ((m_mid > 0) == (m_lo > 0)) {
          lo = mid;
          m_lo = m_mid;
        } else {
          hi = mid;
        }
      }
      Eigen::Vector3d u[3];
      forces(0.5 * (lo + hi), u);
      double worst = 0.0;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d nn = c[i].normal.normalized();
        const double cosine = u[i].dot(nn);
        if (cosine <= 0.0) {
          worst = std::numeric_limits<double>::infinity();
          break;
        }
        worst = std::max(worst, std::sqrt(std::max(0.0, 1.0 - cosine * cosine)) / cosine);
      }
      best = std::min(best, worst);
    }
  }
  return best;
}

Eigen::Vector3d random_unit(Rng& rng) {
  Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
  return v.normalized();
}

// Random contact sets whose normals point roughly at the centroid, so a good share is feasible.
std::vector<ContactPoint> random_contacts(Rng& rng, int count, double normal_noise) {
  std::vector<ContactPoint> c;
  for (int i = 0; i < count; ++i) {
    c.push_back(contact(Eigen::Vector3d(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05),
                                        rng.uniform(-0.02, 0.02)),
                        Eigen::Vector3d::Zero()));
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& ci : c) centroid += ci.position / count;
  for (auto& ci : c) {
    ci.normal = (centroid - ci.position).normalized() + normal_noise * random_unit(rng);
  }
  return c;
}

TEST(Mu0, BoxAntipodalIsZero) {
  const std::vector<ContactPoint> c = {contact({-0.04, 0.01, 0.02}, {1, 0, 0}),
                                       contact({0.04, 0.01, 0.02}, {-1, 0, 0})};
  const Mu0Result r = compute_mu0(c);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.mu0, 0.0, 1e-12);
  EXPECT_NEAR(r.force_directions[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(r.force_directions[1].x(), -1.0, 1e-12);
}

TEST(Mu0, BoxOffsetContactsCostTheirLineAngle) {
  // Contacts on opposite 8 cm-apart faces, 3 cm apart sideways: the joining line is
  // atan(3 / 8) off both normals.
  const std::vector<ContactPoint> c = {contact({-0.04, -0.015, 0.02}, {1, 0, 0}),
                                       contact({0.04, 0.015, 0.02}, {-1, 0, 0})};
  const Mu0Result r = compute_mu0(c);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.mu0, 0.03 / 0.08, 1e-12);
}

TEST(Mu0, TriangleThreeFaceCentresIsZero) {
  const Mu0Result r = compute_mu0(triangle_face_centres({0, 1, 2}));
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.mu0, 0.0, 1e-9);
  // Reversed contact order: the other cyclic order must be found too.
  const Mu0Result reversed = compute_mu0(triangle_face_centres({2, 1, 0}));
  ASSERT_TRUE(reversed.feasible);
  EXPECT_NEAR(reversed.mu0, 0.0, 1e-9);
}

TEST(Mu0, TriangleTwoFaceCentresIsTan30) {
  for (const auto& faces : std::vector<std::vector<int>>{{0, 1}, {1, 2}, {2, 0}, {1, 0}}) {
    const Mu0Result r = compute_mu0(triangle_face_centres(faces));
    ASSERT_TRUE(r.feasible);
    EXPECT_NEAR(r.mu0, kTan30, 1e-12);
  }
}

// Box 8 x 5 cm: the thumb on the -x face pushes along +x; the fingers on the +-y faces push
// along +-120 degrees, i.e. 30 degrees off their normals (-+y). The lines of action meet on the
// x axis (y = 0) for any finger position x1, so the star is in equilibrium: mu0 = tan 30.
std::vector<ContactPoint> box_thumb_and_two_fingers(double x1) {
  return {contact({-0.04, 0.0, 0.02}, {1, 0, 0}), contact({x1, 0.025, 0.02}, {0, -1, 0}),
          contact({x1, -0.025, 0.02}, {0, 1, 0})};
}

TEST(Mu0, BoxThumbAndTwoFingersIsTan30) {
  for (double x1 : {0.0, 0.01, 0.025, -0.02}) {
    const auto c = box_thumb_and_two_fingers(x1);
    const Mu0Result r = compute_mu0(c);
    ASSERT_TRUE(r.feasible) << x1;
    EXPECT_NEAR(r.mu0, kTan30, 1e-9) << x1;
    // The brute-force search over force directions finds the same optimum.
    EXPECT_NEAR(reference_mu0_3(c), kTan30, 1e-7) << x1;
    // The thumb pushes straight along its normal.
    EXPECT_NEAR(r.force_directions[0].x(), 1.0, 1e-9);
  }
}

TEST(Mu0, NormalsTiltedOutOfTheContactPlaneCostTheirTilt) {
  // Friction must carry the out-of-plane part: tilt every normal down by 10 degrees.
  const double tilt = 10.0 * kPi / 180.0;
  auto tilted = triangle_face_centres({0, 1, 2});
  for (auto& c : tilted) {
    c.normal = std::cos(tilt) * c.normal.normalized() + Eigen::Vector3d(0, 0, -std::sin(tilt));
  }
  const Mu0Result r3 = compute_mu0(tilted);
  ASSERT_TRUE(r3.feasible);
  EXPECT_NEAR(r3.mu0, std::tan(tilt), 1e-9);

  const std::vector<ContactPoint> c2 = {
      contact({-0.04, 0, 0.02}, {std::cos(tilt), 0, std::sin(tilt)}),
      contact({0.04, 0, 0.02}, {-std::cos(tilt), 0, -std::sin(tilt)})};
  const Mu0Result r2 = compute_mu0(c2);
  ASSERT_TRUE(r2.feasible);
  EXPECT_NEAR(r2.mu0, std::tan(tilt), 1e-12);
}

TEST(Mu0, NormalLengthDoesNotMatter) {
  auto c = box_thumb_and_two_fingers(0.01);
  c[0].normal *= 7.0;
  c[1].normal *= 0.01;
  EXPECT_NEAR(compute_mu0(c).mu0, kTan30, 1e-9);
}

TEST(Mu0, InfeasibleSetsAreReported) {
  // Two normals pointing the same way: one force would pull.
  const std::vector<ContactPoint> same = {contact({0, 0, 0}, {1, 0, 0}),
                                          contact({0.05, 0, 0}, {1, 0, 0})};
  Mu0Result r = compute_mu0(same);
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(std::isinf(r.mu0));

  // Normals pointing out of the object (a "grasp" that pulls).
  const std::vector<ContactPoint> outward = {contact({-0.04, 0, 0}, {-1, 0, 0}),
                                             contact({0.04, 0, 0}, {1, 0, 0})};
  EXPECT_FALSE(compute_mu0(outward).feasible);

  // Three contacts on one face: the forces' components along the shared normal sum to zero,
  // so they cannot all push.
  const std::vector<ContactPoint> one_face = {contact({0, 0, 0}, {0, 0, 1}),
                                              contact({0.03, 0, 0}, {0, 0, 1}),
                                              contact({0, 0.03, 0}, {0, 0, 1})};
  EXPECT_FALSE(compute_mu0(one_face).feasible);

  // Three normals all pointing +x.
  const std::vector<ContactPoint> parallel = {contact({0, 0, 0}, {1, 0, 0}),
                                              contact({0.03, 0.02, 0}, {1, 0, 0}),
                                              contact({0.01, -0.03, 0}, {1, 0, 0})};
  EXPECT_FALSE(compute_mu0(parallel).feasible);
  EXPECT_TRUE(std::isinf(reference_mu0_3(parallel)));

  // Coincident contacts.
  const std::vector<ContactPoint> coincident = {contact({0.01, 0, 0}, {1, 0, 0}),
                                                contact({0.01, 0, 0}, {-1, 0, 0})};
  EXPECT_FALSE(compute_mu0(coincident).feasible);
}

TEST(Mu0, CollinearContactsSearchThePlaneAboutTheirLine) {
  // Points on the x axis at -1, 0, 1 with forces at -30, 90 and 210 degrees: the lines of action
  // meet at (0, -1/sqrt 3), so normals equal to these forces give mu0 = 0. Turning the normals
  // about the x axis keeps the answer (the force plane is free to follow).
  for (double roll_deg : {0.0, 37.0, 90.0, 200.0}) {
    const Eigen::AngleAxisd roll(roll_deg * kPi / 180.0, Eigen::Vector3d::UnitX());
    const std::vector<ContactPoint> c = {contact({-1, 0, 0}, roll * planar(-30)),
                                         contact({0, 0, 0}, roll * planar(90)),
                                         contact({1, 0, 0}, roll * planar(210))};
    const Mu0Result r = compute_mu0(c);
    ASSERT_TRUE(r.feasible) << roll_deg;
    EXPECT_NEAR(r.mu0, 0.0, 1e-6) << roll_deg;
  }
}

TEST(Mu0, RejectsWrongCountsAndBadNumbers) {
  const ContactPoint ok = contact({0, 0, 0}, {1, 0, 0});
  EXPECT_THROW(compute_mu0({}), std::invalid_argument);
  EXPECT_THROW(compute_mu0({ok}), std::invalid_argument);
  EXPECT_THROW(compute_mu0({ok, ok, ok, ok}), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(compute_mu0({ok, contact({nan, 0, 0}, {1, 0, 0})}), std::invalid_argument);
  EXPECT_THROW(compute_mu0({ok, contact({0, 0, 0}, {inf, 0, 0})}), std::invalid_argument);
  EXPECT_THROW(compute_mu0({ok, contact({1, 0, 0}, {0, 0, 0})}), std::invalid_argument);
}

TEST(Mu0, InvariantUnderRotationTranslationAndScale) {
  int feasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Rng rng(1, trial, Purpose::kTest, 1);
    const int count = 2 + trial % 2;
    const auto c = random_contacts(rng, count, trial % 3 == 0 ? 2.0 : 0.6);
    const Mu0Result base = compute_mu0(c);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Quaterniond q(
          Eigen::Vector4d(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized());
      const Eigen::Vector3d t(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
      const double scale = std::exp(rng.uniform(-3.0, 3.0));
      std::vector<ContactPoint> moved;
      for (const auto& ci : c)
        moved.push_back(contact(scale * (q * ci.position) + t, q * ci.normal));
      const Mu0Result r = compute_mu0(moved);
      ASSERT_EQ(r.feasible, base.feasible) << trial;
      if (base.feasible) {
        EXPECT_NEAR(r.mu0, base.mu0, 1e-7 * (1.0 + base.mu0)) << trial;
      }
    }
    feasible += base.feasible;
  }
  // The set must exercise both outcomes.
  EXPECT_GT(feasible, 50);
  EXPECT_LT(feasible, 290);
}

TEST(Mu0, MatchesBruteForceReferenceOnRandomTriples) {
  int feasible = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Rng rng(2, trial, Purpose::kTest, 2);
    const auto c = random_contacts(rng, 3, trial % 3 == 0 ? 1.2 : 0.5);
    const Mu0Result r = compute_mu0(c);
    const double ref = reference_mu0_3(c);
    ASSERT_EQ(r.feasible, std::isfinite(ref)) << trial << " ref " << ref << " mu0 " << r.mu0;
    if (r.feasible) {
      ++feasible;
      EXPECT_NEAR(r.mu0, ref, 1e-6 * (1.0 + ref)) << trial;
    }
  }
  EXPECT_GT(feasible, 30);
  EXPECT_LT(feasible, 150);
}

TEST(Mu0, FrictionTan) {
  EXPECT_NEAR(friction_tan({1, 0, 0}, {1, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(friction_tan({1, 1, 0}, {2, 0, 0}), 1.0, 1e-15);
  EXPECT_TRUE(std::isinf(friction_tan({0, 1, 0}, {1, 0, 0})));
  EXPECT_TRUE(std::isinf(friction_tan({-1, 0, 0}, {1, 0, 0})));
}

}  // namespace
}  // namespace graspcue::physics
