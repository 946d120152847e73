// The orientation oracle (docs/evaluation.md, "The oracle") against closed forms: the face normals
// of a box and a triangular prism, the whole circle of a centred cylinder, and mu0 = tan(angle)
// for two fingers closing across parallel faces.
#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "core/object.h"
#include "physics/object_surface.h"
#include "physics/oracle.h"

namespace graspcue::physics {
namespace {

OracleHand hand_at(const Pose2D& pose, double dx, double dy, int fingers) {
  OracleHand h;
  h.center_xy = Eigen::Vector2d(pose.x + dx, pose.y + dy);
  h.tip_height_m = 0.02;
  h.fingers = fingers;
  return h;
}

void expect_optima(const OrientationOracle& o, std::vector<double> expected, double tol_deg) {
  ASSERT_FALSE(o.all_optimal);
  ASSERT_FALSE(o.none);
  for (double& e : expected) e = wrap_deg(e);
  std::sort(expected.begin(), expected.end());
  ASSERT_EQ(o.optima_deg.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(dist_deg(o.optima_deg[i], expected[i], 360.0), 0.0, tol_deg) << i;
  }
}

TEST(Oracle, BoxWithTwoFingersHasItsFourFaceNormals) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.01, -0.02, 10.0};
  // Off-centre hand: two fingers across parallel faces still push along their normals.
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.002, -0.001, 2));
  expect_optima(o, {10, 100, 190, 280}, 0.02);
  EXPECT_NEAR(o.mu0_min, 0.0, 1e-9);
}

TEST(Oracle, TriangleWithThreeFingersHasItsThreeFaceNormals) {
  const ObjectSurface s(*make_builtin_object("triangle"));
  const Pose2D pose{0.0, 0.01, 25.0};
  // Faces point at 60, 180 and 300 degrees in the object's frame (test_object_surface.cpp).
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.001, 0.0015, 3));
  expect_optima(o, {85, 205, 325}, 0.02);
}

// docs/evaluation.md's table: the cases without a zero-mu0 orientation.
TEST(Oracle, BoxWithThreeFingersHasTwelveOptimaOfMu0Tan30) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 5.0};
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.0005, -0.0005, 3));
  std::vector<double> expected;
  for (int k = 0; k < 12; ++k) expected.push_back(5.0 + 30.0 * k);
  expect_optima(o, expected, 0.3);
  EXPECT_NEAR(o.mu0_min, std::tan(deg_to_rad(30)), 0.01);
}

TEST(Oracle, TriangleWithTwoFingersHasSixOptimaOfMu0Tan30) {
  const ObjectSurface s(*make_builtin_object("triangle"));
  const Pose2D pose{0.0, 0.0, 0.0};
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.0005, 0.0, 2));
  expect_optima(o, {30, 90, 150, 210, 270, 330}, 0.3);
  EXPECT_NEAR(o.mu0_min, std::tan(deg_to_rad(30)), 0.01);
}

TEST(Oracle, CentredCylinderMakesEveryOrientationOptimal) {
  const ObjectSurface s(*make_builtin_object("cylinder"));
  const Pose2D pose{0.02, 0.0, 0.0};
  for (int fingers : {2, 3}) {
    const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.0005, 0.0, fingers));
    EXPECT_TRUE(o.all_optimal) << fingers;
    EXPECT_EQ(o.distance_deg(123.0), std::optional<double>(0.0));
    EXPECT_FALSE(o.nearest_optimum_deg(123.0));
  }
}

TEST(Oracle, FarOffCentreCylinderIsBestGraspedThroughItsAxis) {
  const ObjectSurface s(*make_builtin_object("cylinder"));
  const Pose2D pose{0.0, 0.0, 0.0};
  // Hand 8 mm to +y of the axis: the only chord through the axis is the vertical one.
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.0, 0.008, 2));
  expect_optima(o, {90, 270}, 0.05);
}

TEST(Oracle, TwoFingersAcrossParallelFacesHaveMu0TanOfTheirAngle) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 30.0};
  for (double off : {1.0, 5.0, 15.0}) {
    // Point fingertips touch where the closing line meets the 8 cm apart faces: tan(off).
    OracleHand point = hand_at(pose, 0, 0, 2);
    point.fingertip_radius_m = 0;
    const std::optional<double> m = closing_mu0(s, pose, point, 30.0 + off);
    ASSERT_TRUE(m.has_value()) << off;
    EXPECT_NEAR(*m, std::tan(deg_to_rad(off)), 1e-9) << off;
    // A round tip of radius r touches at the foot of its centre: the centres are (w + 2r)
    // tan(off) apart sideways over the faces' distance w, so mu0 = (1 + 2r / w) tan(off).
    const OracleHand round = hand_at(pose, 0, 0, 2);
    const std::optional<double> mr = closing_mu0(s, pose, round, 30.0 + off);
    ASSERT_TRUE(mr.has_value()) << off;
    EXPECT_NEAR(*mr, (1 + 2 * round.fingertip_radius_m / 0.08) * std::tan(deg_to_rad(off)), 1e-9)
        << off;
  }
}

TEST(Oracle, APredictionTwoDegreesOffScoresTwoDegrees) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 10.0};
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.001, 0.001, 2));
  ASSERT_TRUE(o.distance_deg(12.0).has_value());
  EXPECT_NEAR(*o.distance_deg(12.0), 2.0, 0.02);
  EXPECT_NEAR(*o.distance_deg(98.0), 2.0, 0.02);
  EXPECT_NEAR(*o.distance_deg(55.0), 45.0, 0.02);  // the worst case between two normals
  EXPECT_NEAR(*o.nearest_optimum_deg(12.0), 10.0, 0.02);
  EXPECT_NEAR(*o.nearest_optimum_deg(353.0), 10.0, 0.02);  // across 0/360
}

TEST(Oracle, AHandBesideTheObjectClosesOnNothing) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 0.0};
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, 0.2, 0.0, 2));
  EXPECT_TRUE(o.none);
  EXPECT_FALSE(o.distance_deg(0.0).has_value());
}

TEST(Oracle, AMeshBoxHasTheBuiltInBoxesOptima) {
  ObjectModel mesh_box = *make_builtin_object("box");
  mesh_box.kind = ShapeKind::kMesh;
  mesh_box.name = "box.obj";
  const ObjectSurface s(mesh_box);
  const Pose2D pose{0.0, 0.0, -20.0};
  const OrientationOracle o = orientation_oracle(s, pose, hand_at(pose, -0.001, 0.002, 2));
  expect_optima(o, {-20, 70, 160, 250}, 0.02);
}

// The L's long arm (8 x 3 cm) seen from a hand centred over it, 6 cm from the corner along the
// arm and 1.5 cm from its faces (corner frame): across the arm (thumb at 90 deg) the fingers meet
// its long faces head on, mu0 = 0; turned theta from along the arm they meet its end face x = 8 cm
// and the L's outer face x = 0 at heights 1.5 + (2 + r) tan(theta) and 1.5 - (6 + r) tan(theta)
// cm (fingertip radius r = 0.5 cm), so the line between the contacts is (8 + 2 r) tan(theta) / 8
// off both normals (for tan(theta) < 2 / 6.5, where the finger still meets the outer face).
TEST(Oracle, LBlockTwoFingersOnTheLongArmMatchTheClosedForm) {
  const ObjectSurface s(*make_builtin_object("l_block"));
  const double c = (24 * 4 + 15 * 1.5) / 39 * 0.01;  // the centroid in the corner's frame
  for (const Pose2D& pose : {Pose2D{0, 0, 0}, Pose2D{0.01, -0.005, 30}}) {
    SCOPED_TRACE(pose.yaw_deg);
    const Eigen::Vector3d centre = pose_point(pose, Eigen::Vector3d(0.06 - c, 0.015 - c, 0));
    OracleHand hand = hand_at(pose, 0, 0, 2);
    hand.center_xy = centre.head<2>();
    const auto across = closing_mu0(s, pose, hand, pose.yaw_deg + 90);
    ASSERT_TRUE(across.has_value());
    EXPECT_NEAR(*across, 0.0, 1e-9);
    for (double theta : {5.0, 10.0, 15.0}) {
      const auto m = closing_mu0(s, pose, hand, pose.yaw_deg + theta);
      ASSERT_TRUE(m.has_value());
      EXPECT_NEAR(*m, (0.08 + 2 * 0.005) / 0.08 * std::tan(deg_to_rad(theta)), 1e-9) << theta;
    }
    const OrientationOracle o = orientation_oracle(s, pose, hand);
    EXPECT_NEAR(o.mu0_min, 0.0, 1e-9);
    ASSERT_TRUE(o.distance_deg(pose.yaw_deg + 90).has_value());
    EXPECT_LT(*o.distance_deg(pose.yaw_deg + 90), 0.2);
  }
}

// The configuration oracle's finger placement (best_finger_placement).
TEST(OraclePlacement, TwoFingersOnABoxsFaceNormalKeepTheirNominalDirections) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.01, -0.02, 10.0};
  const auto p = best_finger_placement(s, pose, hand_at(pose, 0, 0, 2), 10.0);
  ASSERT_TRUE(p);
  ASSERT_EQ(p->azimuths_deg.size(), 2u);
  EXPECT_NEAR(p->mu0, 0.0, 1e-9);
  EXPECT_NEAR(dist_deg(p->azimuths_deg[0], 10.0, 360.0), 0.0, 1e-9);
  EXPECT_NEAR(dist_deg(p->azimuths_deg[1], 190.0, 360.0), 0.0, 1e-9);
}

// Started 22 degrees off the face normal, the fingers move until the line joining their contacts
// on the +x and -x faces is along the normal. The fingertip centres (radius 5 mm) touch the faces
// at x = +-4.5 cm, so the contacts lie at y = 4.5 tan(a) cm: the nominal grasp's line has slope
// 4.5 tan 22 / 4 (its mu0), and the best has contacts at equal y, tan a0 = tan(180 - a1), i.e.
// a0 + a1 = 180 (object frame).
TEST(OraclePlacement, TwoFingersOffTheNormalMoveUntilTheirContactsFaceEachOther) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 0.0};
  const OracleHand hand = hand_at(pose, 0, 0, 2);
  ASSERT_NEAR(*closing_mu0(s, pose, hand, 22.0), 0.045 * std::tan(deg_to_rad(22.0)) / 0.04, 1e-9);
  const auto p = best_finger_placement(s, pose, hand, 22.0);
  ASSERT_TRUE(p);
  EXPECT_LT(p->mu0, 2e-3);
  EXPECT_NEAR(dist_deg(p->azimuths_deg[0] + p->azimuths_deg[1], 180.0, 360.0), 0.0, 0.15);
  // Each finger stayed on its face: the thumb within the +x face's half-width seen from the
  // centre (atan(2.5 / 4.5), 29.05 degrees), finger 1 within the -x face's.
  EXPECT_LT(dist_deg(p->azimuths_deg[0], 0.0, 360.0), 29.05);
  EXPECT_LT(dist_deg(p->azimuths_deg[1], 180.0, 360.0), 29.05);
  // With a 5-degree reach the search stops short: mu0 above 0, no finger beyond 5 degrees.
  PlacementOptions near;
  near.max_move_deg = 5.0;
  const auto q = best_finger_placement(s, pose, hand, 22.0, near);
  ASSERT_TRUE(q);
  EXPECT_GT(q->mu0, 0.05);
  EXPECT_LE(dist_deg(q->azimuths_deg[0], 22.0, 360.0), 5.0 + 1e-9);
  EXPECT_LE(dist_deg(q->azimuths_deg[1], 202.0, 360.0), 5.0 + 1e-9);
}

// Three equal forces are 120 degrees apart and a box's normals 90: one of them always deviates by
// at least 30 degrees from the normal of its face, so no placement beats tan 30 (docs/objects.md,
// "Grasp quality mu0"); the search must not report less.
TEST(OraclePlacement, ThreeFingersOnABoxCannotBeatTan30) {
  const ObjectSurface s(*make_builtin_object("box"));
  const Pose2D pose{0.0, 0.0, 5.0};
  const auto p = best_finger_placement(s, pose, hand_at(pose, 0, 0, 3), 5.0);
  ASSERT_TRUE(p);
  ASSERT_EQ(p->azimuths_deg.size(), 3u);
  EXPECT_GE(p->mu0, std::tan(deg_to_rad(30)) - 1e-6);
  EXPECT_NEAR(p->mu0, std::tan(deg_to_rad(30)), 0.01);
}

TEST(OraclePlacement, AHandBesideTheObjectHasNoPlacement) {
  const ObjectSurface s(*make_builtin_object("box"));
  EXPECT_FALSE(best_finger_placement(s, {}, hand_at({}, 0.3, 0, 2), 0.0));
  PlacementOptions bad;
  bad.min_step_deg = 0;
  EXPECT_THROW(best_finger_placement(s, {}, hand_at({}, 0, 0, 2), 0.0, bad), std::invalid_argument);
}

TEST(Oracle, InvalidOptionsThrow) {
  const ObjectSurface s(*make_builtin_object("box"));
  OracleOptions bad;
  bad.step_deg = 0;
  EXPECT_THROW(orientation_oracle(s, {}, hand_at({}, 0, 0, 2), bad), std::invalid_argument);
  EXPECT_THROW(orientation_oracle(s, {}, hand_at({}, 0, 0, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace graspcue::physics
