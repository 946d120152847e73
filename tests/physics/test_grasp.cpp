// The probe-based grasp in Bullet (docs/physics.md, "The controller"): known outcomes that
// follow from the objects' geometry and the contract's definitions, never snapshots.
//  - Box, 2 fingers: antipodal face grasps exist (mu0 = 0), so the controller must reach a low
//    mu0 and end with theta_H perpendicular to a pair of faces (a multiple of 90 deg from the yaw).
//  - Triangle, 3 fingers: one finger per face at the face centres is mu0 = 0; 2 fingers can do no
//    better than tan 30 = 0.577 (two faces 120 deg apart). Box, 3 equal forces: the best is 0.577.
//  - Cylinder: every contact normal passes through the axis, any start is converged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/object.h"
#include "physics/grasp.h"
#include "physics/object_surface.h"
#include "physics/oracle.h"

namespace graspcue::physics {
namespace {

GraspResult grasp(const std::string& name, int fingers, double orientation_deg, Pose2D pose = {},
                  const GraspOptions& options = {}, uint64_t seed = 1) {
  GraspRequest req;
  req.object = make_builtin_object(name);
  req.object_pose = pose;
  req.fingers = fingers;
  req.initial_orientation_deg = orientation_deg;
  req.hand_center_xy = {pose.x, pose.y};
  req.seed = seed;
  return run_grasp(req, options);
}

std::string describe(const GraspResult& r) {
  return "start " + std::to_string(r.initial_orientation_deg) + " final " +
         std::to_string(r.final_orientation_deg) + " mu0 " +
         (r.mu0 ? std::to_string(*r.mu0) : std::string("infeasible")) + " probes " +
         std::to_string(r.probes) + " stable " + std::to_string(r.stable) + " displacement " +
         std::to_string(r.object_displacement_m);
}

// Two runs that must be the same grasp: the same outcome and the same simulation length.
void expect_same_grasp(const GraspResult& a, const GraspResult& b) {
  EXPECT_EQ(a.final_orientation_deg, b.final_orientation_deg);
  EXPECT_EQ(a.mu0, b.mu0);
  EXPECT_EQ(a.probes, b.probes);
  EXPECT_EQ(a.sim_steps, b.sim_steps);
  EXPECT_EQ(a.stable, b.stable);
}

// Starts away from every converged orientation of the object (none within 10 deg).
const std::vector<double> kBoxStarts = {17, 38, 61, 118, 146, 205};
const std::vector<double> kTriangleStarts = {5, 23, 41, 95, 130, 250};

TEST(GraspBox, TwoFingersStableLowMu0AndSquareToTheFaces) {
  std::vector<int> probes;
  for (double start : kBoxStarts) {
    const GraspResult r = grasp("box", 2, start);
    SCOPED_TRACE(describe(r));
    EXPECT_TRUE(r.stable);
    ASSERT_TRUE(r.mu0.has_value());
    EXPECT_LT(*r.mu0, 0.1);
    // Square to the faces: the thumb-finger line is a face normal, within atan(0.1) = 5.7 deg.
    EXPECT_LT(dist_deg(r.final_orientation_deg, 0.0, 90.0), 5.0);
    ASSERT_EQ(r.contacts.size(), 2u);
    EXPECT_FALSE(r.hit_probe_limit);
    probes.push_back(r.probes);
  }
  // Random starts need several probes (a converged start needs 1 or 2: see below).
  std::sort(probes.begin(), probes.end());
  EXPECT_GT(probes[probes.size() / 2], 2);
}

TEST(GraspTriangle, ThreeFingersStableLowMu0) {
  for (double start : kTriangleStarts) {
    const GraspResult r = grasp("triangle", 3, start);
    SCOPED_TRACE(describe(r));
    EXPECT_TRUE(r.stable);
    ASSERT_TRUE(r.mu0.has_value());
    EXPECT_LT(*r.mu0, 0.15);
    EXPECT_EQ(r.contacts.size(), 3u);
  }
}

// The paper's contrast: the wrong finger count cannot reach a low mu0 (best possible 0.577).
TEST(GraspContrast, TwoFingersOnTheTriangleAndThreeOnTheBoxAreClearlyWorse) {
  for (double start : {5.0, 41.0, 95.0, 130.0, 200.0, 250.0}) {
    const GraspResult tri = grasp("triangle", 2, start);
    SCOPED_TRACE("triangle/2 " + describe(tri));
    if (tri.mu0) {
      EXPECT_GT(*tri.mu0, 0.4);
    }
    const GraspResult box = grasp("box", 3, start);
    SCOPED_TRACE("box/3 " + describe(box));
    if (box.mu0) {
      EXPECT_GT(*box.mu0, 0.4);
    }
  }
}

TEST(GraspCylinder, GraspedWithTwoOrThreeFingers) {
  for (int fingers : {2, 3}) {
    for (double start : {0.0, 29.0, 77.0, 151.0, 222.0, 313.0}) {
      const GraspResult r = grasp("cylinder", fingers, start);
      SCOPED_TRACE(std::to_string(fingers) + " fingers: " + describe(r));
      EXPECT_TRUE(r.stable);
      ASSERT_TRUE(r.mu0.has_value());
      EXPECT_LT(*r.mu0, 0.1);
      // Every start is converged: the first probe (all fingers at once) suffices.
      EXPECT_LE(r.probes, 2);
    }
  }
}

TEST(GraspProbes, ConvergedStartNeedsOneOrTwoProbes) {
  // Box: thumb towards a face normal (0, 90, 180, 270). Triangle: thumb towards a face normal
  // (60, 180, 300), so every finger faces a face centre.
  for (double start : {0.0, 90.0, 180.0, 270.0}) {
    const GraspResult r = grasp("box", 2, start);
    SCOPED_TRACE(describe(r));
    EXPECT_GE(r.probes, 1);
    EXPECT_LE(r.probes, 2);
    EXPECT_TRUE(r.stable);
  }
  for (double start : {60.0, 180.0, 300.0}) {
    const GraspResult r = grasp("triangle", 3, start);
    SCOPED_TRACE(describe(r));
    EXPECT_LE(r.probes, 2);
    EXPECT_TRUE(r.stable);
  }
}

TEST(GraspPose, MovedAndTurnedObjectIsGraspedRelativeToItsPose) {
  const Pose2D box_pose{0.06, -0.04, 35.0};
  for (double start : {70.0, 150.0}) {
    const GraspResult r = grasp("box", 2, start, box_pose);
    SCOPED_TRACE(describe(r));
    EXPECT_TRUE(r.stable);
    ASSERT_TRUE(r.mu0.has_value());
    EXPECT_LT(*r.mu0, 0.1);
    EXPECT_LT(dist_deg(r.final_orientation_deg, box_pose.yaw_deg, 90.0), 5.0);
    for (const auto& c : r.contacts) {
      // Contacts lie on the moved box, about its centre, not about the origin.
      const double dx = c.position.x() - box_pose.x, dy = c.position.y() - box_pose.y;
      EXPECT_LT(std::hypot(dx, dy), 0.048);
      EXPECT_GT(std::hypot(dx, dy), 0.024);
    }
  }
  const Pose2D tri_pose{-0.05, 0.03, 20.0};
  const GraspResult r = grasp("triangle", 3, 140.0, tri_pose);
  SCOPED_TRACE(describe(r));
  EXPECT_TRUE(r.stable);
  ASSERT_TRUE(r.mu0.has_value());
  EXPECT_LT(*r.mu0, 0.15);
}

// Bullet lets grasped objects slip unless set up against it (docs/physics.md, "Measured
// behaviour"): a closed two-finger grasp of the box at friction 0.5 must hold it lifted for 2 s.
// The negative control (friction 0.05: 2 x 0.05 x 4 N < its weight 0.94 N) must drop it, which
// shows the check can fail.
TEST(GraspHold, TwoFingerBoxHoldsTwoSecondsAndSlipsWithoutFriction) {
  GraspOptions options;
  options.hold_s = 2.0;
  auto box = make_builtin_object("box");
  ASSERT_DOUBLE_EQ(box->friction, 0.5);
  GraspRequest req;
  req.object = box;
  req.fingers = 2;
  req.initial_orientation_deg = 0;
  const GraspResult held = run_grasp(req, options);
  SCOPED_TRACE(describe(held));
  EXPECT_TRUE(held.stable);
  EXPECT_LT(held.object_displacement_m, 0.001);
  EXPECT_LT(held.object_rotation_deg, 1.0);
  // 1 s more hold means 480 more steps than the default trial.
  EXPECT_GE(held.sim_steps,
            static_cast<int64_t>((options.lift_s + options.hold_s) / options.time_step_s));

  auto slippery = std::make_shared<ObjectModel>(*box);
  slippery->friction = 0.05;
  req.object = slippery;
  const GraspResult dropped = run_grasp(req, options);
  SCOPED_TRACE(describe(dropped));
  EXPECT_FALSE(dropped.stable);
  EXPECT_GT(dropped.object_displacement_m, 0.005);
}

// grasp.hold_test = false ends the grasp at its last probe: the same probes, contacts, mu0 and
// theta_H (the squeeze, lift and hold come after them and feed nothing back), stability not
// measured, and at least the lift and hold's (lift_s + hold_s) / time_step_s steps fewer.
TEST(GraspHoldTest, OffEndsAtTheLastProbeWithTheSameGrasp) {
  GraspOptions off;
  off.hold_test = false;
  const int64_t lift_and_hold_steps =
      static_cast<int64_t>((off.lift_s + off.hold_s) / off.time_step_s);
  for (const auto& [name, fingers, start] :
       {std::tuple<const char*, int, double>{"box", 2, 38.0}, {"triangle", 3, 23.0}}) {
    const GraspResult held = grasp(name, fingers, start);
    const GraspResult quick = grasp(name, fingers, start, {}, off);
    SCOPED_TRACE(std::string(name) + ": " + describe(held));
    EXPECT_TRUE(held.hold_tested);
    EXPECT_FALSE(quick.hold_tested);
    EXPECT_EQ(quick.probes, held.probes);
    EXPECT_EQ(quick.final_orientation_deg, held.final_orientation_deg);
    ASSERT_TRUE(held.mu0.has_value() && quick.mu0.has_value());
    EXPECT_EQ(*quick.mu0, *held.mu0);
    ASSERT_EQ(quick.contacts.size(), held.contacts.size());
    for (size_t i = 0; i < held.contacts.size(); ++i) {
      EXPECT_EQ(quick.contacts[i].position, held.contacts[i].position) << i;
      EXPECT_EQ(quick.contacts[i].normal, held.contacts[i].normal) << i;
    }
    EXPECT_LE(quick.sim_steps + lift_and_hold_steps, held.sim_steps);
    EXPECT_EQ(quick.object_displacement_m, 0.0);  // never lifted
  }
}

TEST(GraspLimits, ProbeLimitEndsUnstable) {
  GraspOptions options;
  options.max_probes = 2;
  const GraspResult r = grasp("box", 2, 38.0, {}, options);
  SCOPED_TRACE(describe(r));
  EXPECT_TRUE(r.hit_probe_limit);
  EXPECT_FALSE(r.stable);
  EXPECT_LE(r.probes, 2);
}

TEST(GraspDeterminism, SameRequestSameResultAlsoOnThreads) {
  const GraspResult a = grasp("triangle", 3, 41.0, {0.01, 0.02, 10.0});
  GraspResult on_thread[2];
  std::thread t0([&] { on_thread[0] = grasp("triangle", 3, 41.0, {0.01, 0.02, 10.0}); });
  std::thread t1([&] { on_thread[1] = grasp("triangle", 3, 41.0, {0.01, 0.02, 10.0}); });
  t0.join();
  t1.join();
  for (const GraspResult& b : on_thread) {
    EXPECT_EQ(a.probes, b.probes);
    EXPECT_EQ(a.sim_steps, b.sim_steps);
    EXPECT_EQ(a.final_orientation_deg, b.final_orientation_deg);
    ASSERT_EQ(a.mu0.has_value(), b.mu0.has_value());
    if (a.mu0) {
      EXPECT_EQ(*a.mu0, *b.mu0);
    }
    ASSERT_EQ(a.contacts.size(), b.contacts.size());
    for (size_t i = 0; i < a.contacts.size(); ++i) {
      EXPECT_EQ(a.contacts[i].position, b.contacts[i].position);
      EXPECT_EQ(a.contacts[i].normal, b.contacts[i].normal);
    }
  }
  // The tactile noise depends on the seed: another seed reads other contacts.
  const GraspResult other = grasp("triangle", 3, 41.0, {0.01, 0.02, 10.0}, {}, 2);
  EXPECT_NE(a.contacts[0].normal, other.contacts[0].normal);
}

TEST(GraspContacts, NormalsAreUnitHorizontalAndPointIntoTheObject) {
  const GraspResult r = grasp("box", 2, 61.0, {0.02, 0.01, 0.0});
  ASSERT_EQ(r.contacts.size(), 2u);
  for (const auto& c : r.contacts) {
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-9);
    EXPECT_NEAR(c.normal.z(), 0.0, 1e-6);
    // Into the object: from the contact towards the box centre.
    const Eigen::Vector2d to_centre(0.02 - c.position.x(), 0.01 - c.position.y());
    EXPECT_GT(c.normal.head<2>().dot(to_centre), 0.0);
    EXPECT_NEAR(c.position.z(), 0.02, 1e-6);  // mid-height of the 4 cm box
  }
}

TEST(GraspRequestChecks, RejectsBadFingerCountsAndMissingObject) {
  GraspRequest req;
  req.object = make_builtin_object("box");
  req.fingers = 4;
  EXPECT_THROW(run_grasp(req, {}), std::invalid_argument);
  req.fingers = 2;
  req.object = nullptr;
  EXPECT_THROW(run_grasp(req, {}), std::invalid_argument);
}

// A start configuration (GraspRequest::start_azimuths_deg, a hand centre off the object's): the
// first probe closes each finger radially along its own azimuth, so on the 8 x 5 cm box at the
// origin the first contacts are where those rays meet the faces, offset by the fingertip radius.
GraspRequest box_start(double orientation_deg, Eigen::Vector2d hand_xy,
                       std::vector<double> azimuths) {
  GraspRequest req;
  req.object = make_builtin_object("box");
  req.fingers = static_cast<int>(azimuths.empty() ? 2 : azimuths.size());
  req.initial_orientation_deg = orientation_deg;
  req.hand_center_xy = hand_xy;
  req.start_azimuths_deg = std::move(azimuths);
  return req;
}

GraspOptions noiseless() {
  GraspOptions o;
  o.contact_noise_deg = 0;
  o.contact_noise_m = 0;
  return o;
}

TEST(GraspStart, TheNominalAzimuthsGivenExplicitlyAreTheDefaultGrasp) {
  for (int fingers : {2, 3}) {
    GraspRequest implicit = box_start(38.0, {0.003, -0.002}, {});
    implicit.fingers = fingers;
    GraspRequest explicit_start = implicit;
    explicit_start.start_azimuths_deg = nominal_azimuths_deg(fingers);
    const GraspResult a = run_grasp(implicit, {}), b = run_grasp(explicit_start, {});
    EXPECT_EQ(a.sim_steps, b.sim_steps) << fingers;
    EXPECT_EQ(a.probes, b.probes) << fingers;
    EXPECT_EQ(a.final_orientation_deg, b.final_orientation_deg) << fingers;
  }
}

TEST(GraspStart, TheFirstContactsLieWhereTheStartAzimuthsMeetTheFaces) {
  GraspOptions one_probe = noiseless();
  one_probe.max_probes = 1;
  // Thumb at 0 deg meets the face x = +4 cm on the x axis; finger 1 at 165 deg: its fingertip
  // centre (radius r) reaches x = -(4 cm + r) at t = (0.04 + r) / cos 15, so it touches the face
  // x = -4 cm at y = t sin 15.
  const GraspResult r = run_grasp(box_start(0.0, {0, 0}, {0, 165}), one_probe);
  ASSERT_EQ(r.contacts.size(), 2u);
  const double radius = one_probe.fingertip_radius_m;
  const double t = (0.04 + radius) / std::cos(deg_to_rad(15.0));
  EXPECT_NEAR(r.contacts[0].position.x(), 0.04, 5e-4);
  EXPECT_NEAR(r.contacts[0].position.y(), 0.0, 5e-4);
  EXPECT_NEAR(r.contacts[1].position.x(), -0.04, 5e-4);
  EXPECT_NEAR(r.contacts[1].position.y(), t * std::sin(deg_to_rad(15.0)), 5e-4);
  // Not antipodal (8.6 deg off): the one probe allowed is not enough.
  EXPECT_TRUE(r.hit_probe_limit);
}

TEST(GraspStart, AnOffsetHandTouchesTheFacesOnItsOwnLine) {
  // Hand 1 cm off the box's centre along y, fingers at 0 and 180: the contacts are antipodal on
  // the line y = 1 cm, so the first probe already converges (mu0 = 0 < the target).
  const GraspResult r = run_grasp(box_start(0.0, {0, 0.01}, {}), noiseless());
  ASSERT_EQ(r.contacts.size(), 2u);
  EXPECT_EQ(r.probes, 1);
  EXPECT_TRUE(r.converged);
  for (const auto& c : r.contacts) {
    EXPECT_NEAR(std::abs(c.position.x()), 0.04, 5e-4);
    EXPECT_NEAR(c.position.y(), 0.01, 5e-4);
  }
}

TEST(GraspStart, AzimuthsMustBeOnePerFingerFiniteAndApart) {
  const GraspOptions o;
  std::string why;
  EXPECT_TRUE(start_azimuths_valid({0, 180}, 2, 0.07, o, &why)) << why;
  EXPECT_FALSE(start_azimuths_valid({0, 120, 240}, 2, 0.07, o, &why));
  EXPECT_NE(why.find("needs 2"), std::string::npos) << why;
  EXPECT_FALSE(start_azimuths_valid({0, std::nan("")}, 2, 0.07, o, &why));
  // Fingertips of 5 mm radius on a 7 cm opening touch below 2 asin(5/70) = 8.19 deg apart (also
  // across 0/360).
  EXPECT_FALSE(start_azimuths_valid({0, 8}, 2, 0.07, o, &why));
  EXPECT_FALSE(start_azimuths_valid({2, 355}, 2, 0.07, o, &why));
  EXPECT_TRUE(start_azimuths_valid({0, 8.5}, 2, 0.07, o, &why)) << why;
  EXPECT_THROW(run_grasp(box_start(0, {0, 0}, {0, 4}), o), std::invalid_argument);
}

FingerContact at(int finger, double x, double y) {
  FingerContact c;
  c.finger = finger;
  c.position = Eigen::Vector3d(x, y, 0.02);
  c.normal = Eigen::Vector3d::UnitX();
  return c;
}

TEST(HandOrientation, ContractDefinition) {
  // Two fingers: from the finger-1 contact to the thumb contact.
  std::vector<FingerContact> two = {at(0, 0.0, 0.03), at(1, 0.0, -0.03)};
  EXPECT_NEAR(hand_orientation_deg(two, 2), 90.0, 1e-9);
  std::swap(two[0].finger, two[1].finger);
  EXPECT_NEAR(hand_orientation_deg(two, 2), 270.0, 1e-9);
  // Three fingers: from the contacts' centroid to the thumb; always in [0, 360).
  std::vector<FingerContact> three = {at(0, 1.0, -1.0), at(1, -1.0, 2.0), at(2, 3.0, -4.0)};
  // centroid (1, -1): the thumb sits on it -> undefined.
  EXPECT_TRUE(std::isnan(hand_orientation_deg(three, 3)));
  three[0].position = {2.0, -2.0, 5.0};  // centroid (4/3, -4/3): direction -45 deg
  EXPECT_NEAR(hand_orientation_deg(three, 3), 315.0, 1e-9);
  // Order in the vector does not matter, the finger index does.
  std::reverse(three.begin(), three.end());
  EXPECT_NEAR(hand_orientation_deg(three, 3), 315.0, 1e-9);
  EXPECT_TRUE(std::isnan(hand_orientation_deg({three[0]}, 3)));
}

// Scenes with several objects (docs/physics.md, "Grasping in clutter"). The cylinder (radius
// 25 mm) to grasp stands at the origin, the hand centred on it and opened to 45 mm (fingertip
// centres; radius 5 mm). Fingertip positions follow from the azimuths alone, so which lowerings
// meet a neighbouring cylinder (overlap = 25 + 5 mm - centre distance > the 1 mm margin) is a
// known answer.
GraspRequest cylinder_request(double orientation_deg) {
  GraspRequest req;
  req.object = make_builtin_object("cylinder");
  req.fingers = 2;
  req.initial_orientation_deg = orientation_deg;
  req.open_radius_m = 0.045;
  return req;
}

GraspObstacle cylinder_at(double x, double y) {
  GraspObstacle o;
  o.object = make_builtin_object("cylinder");
  o.surface = build_object_surface(*o.object);
  o.pose = {x, y, 0.0};
  return o;
}

TEST(GraspClutter, AnObstacleOutOfReachChangesNothing) {
  const GraspRequest alone = cylinder_request(10.0);
  GraspRequest beside = alone;
  beside.obstacles.push_back(cylinder_at(0.2, -0.15));
  const GraspResult a = run_grasp(alone, {}), b = run_grasp(beside, {});
  EXPECT_EQ(b.blocked_descents, 0);
  expect_same_grasp(a, b);
}

// A neighbour centred at (68, 0) mm: the thumb (azimuth 0) lowered at 0, +15 and -15 deg sits on
// it (centre distances 23.0, 27.2, 27.2 mm: overlaps 7.0, 2.8, 2.8 mm); at +30 deg it is 36.7 mm
// away and every fingertip is clear. So three lowerings meet it, and the grasp starts at +30.
TEST(GraspClutter, ANeighbourUnderAFingertipTurnsTheHandUntilItIsClear) {
  GraspRequest req = cylinder_request(0.0);
  req.obstacles.push_back(cylinder_at(0.068, 0.0));
  const GraspResult r = run_grasp(req, {});
  SCOPED_TRACE(describe(r));
  EXPECT_EQ(r.blocked_descents, 3);
  EXPECT_FALSE(r.start_blocked);
  EXPECT_GE(r.probes, 4);  // the three lowerings and at least the first closing
  ASSERT_TRUE(r.mu0.has_value());
  EXPECT_LT(*r.mu0, 0.05);  // every normal of a cylinder passes through its axis
  EXPECT_EQ(r.health_warning, "");
  // A 45 deg turn clears it at the first turn.
  GraspOptions wide;
  wide.descent_turn_deg = 45.0;
  EXPECT_EQ(run_grasp(req, wide).blocked_descents, 1);
}

// Eight neighbours on a 68 mm circle, every 45 deg (52 mm apart, so they do not overlap): every
// azimuth is within 22.5 deg of one, and every lowering tried (turns of 15 deg up to +-90: 13 of
// them) puts the thumb within 15 deg of one (27.2 mm or closer: overlap 2.8 mm). The grasp never
// starts: 13 probes, no contacts, no mu0.
TEST(GraspClutter, NeighboursAllRoundKeepTheGraspFromStarting) {
  GraspRequest req = cylinder_request(0.0);
  for (int k = 0; k < 8; ++k) {
    const double a = deg_to_rad(45.0 * k);
    req.obstacles.push_back(cylinder_at(0.068 * std::cos(a), 0.068 * std::sin(a)));
  }
  const GraspResult r = run_grasp(req, {});
  EXPECT_TRUE(r.start_blocked);
  EXPECT_EQ(r.blocked_descents, 13);
  EXPECT_EQ(r.probes, 13);
  EXPECT_FALSE(r.mu0.has_value());
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_FALSE(r.stable);
  EXPECT_EQ(r.final_orientation_deg, r.initial_orientation_deg);
}

TEST(GraspClutter, AnObstacleWithoutItsSurfaceIsRefused) {
  GraspRequest req = cylinder_request(0.0);
  GraspObstacle o = cylinder_at(0.1, 0.0);
  o.surface = build_object_surface(*make_builtin_object("box"));
  req.obstacles.push_back(o);
  EXPECT_THROW(run_grasp(req, {}), std::invalid_argument);
}

// The wrist (docs/physics.md, "The wrist"). A hand centred on the arc's ring centre (off the
// material, 4.69 cm from the footprint's centroid) and turned across the arc: the finger facing the
// arc closes onto its outer face (6.5 cm from the ring centre), the other closes on nothing.
// Without the wrist the grasp ends there: one contact, no mu0, one probe. With it the hand
// re-centres 1 cm inside the material and closes again: one fingertip on the outer face, one on the
// inner (4 cm), the hand between them, and the radial normals of the two faces nearly opposed (low
// mu0).
TEST(GraspWrist, AFingerOnNothingReCentresTheHandOnTheMaterial) {
  const ObjectPtr arc = make_builtin_object("arc");
  double top_y = -1.0;  // the outer vertex at 90 deg: 6.5 cm above the ring centre
  for (const Eigen::Vector3d& v : arc->mesh.vertices) top_y = std::max(top_y, v.y());
  const Eigen::Vector2d ring_centre(0.0, top_y - 0.065);
  ASSERT_NEAR(ring_centre.y(), -0.0469, 5e-4);  // docs/objects.md
  GraspOptions options;
  options.tip_height_m = 0.015;  // the arc is 2 cm tall
  options.wrist_moves = 2;
  for (const double start : {60.0, 90.0, 120.0, 250.0, 280.0}) {
    GraspRequest req;
    req.object = arc;
    req.fingers = 2;
    req.initial_orientation_deg = start;
    req.hand_center_xy = ring_centre;
    req.open_radius_m = 0.105;  // clears the footprint from the ring centre
    GraspOptions off = options;
    off.wrist_moves = 0;
    const GraspResult before = run_grasp(req, off);
    SCOPED_TRACE("start " + std::to_string(start) + ": " + describe(before));
    EXPECT_EQ(before.contacts.size(), 1u);
    EXPECT_FALSE(before.mu0.has_value());
    EXPECT_EQ(before.probes, 1);
    EXPECT_EQ(before.wrist_moves, 0);

    const GraspResult r = run_grasp(req, options);
    SCOPED_TRACE(describe(r));
    EXPECT_GE(r.wrist_moves, 1);
    EXPECT_GE(r.probes, 1 + r.wrist_moves);
    ASSERT_EQ(r.contacts.size(), 2u);
    std::vector<double> radii;
    for (const FingerContact& c : r.contacts) {
      radii.push_back((c.position.head<2>() - ring_centre).norm());
    }
    std::sort(radii.begin(), radii.end());
    EXPECT_NEAR(radii[0], 0.040, 0.002);
    EXPECT_NEAR(radii[1], 0.065, 0.002);
    const double hand_r = (r.final_hand_xy - ring_centre).norm();
    EXPECT_GT(hand_r, 0.040);
    EXPECT_LT(hand_r, 0.065);
    ASSERT_TRUE(r.mu0.has_value());
    EXPECT_LT(*r.mu0, 0.15);
    EXPECT_TRUE(r.stable);
    EXPECT_EQ(r.health_warning, "");
  }
}

// The paper's objects (box and cylinder with 2 fingers, triangle with 3) from two starts, the hand
// on the centre of a shifted, turned pose: `check` sees each grasp with `on` and with `off`.
void for_each_paper_grasp_pair(
    const GraspOptions& on, const GraspOptions& off,
    const std::function<void(const GraspResult&, const GraspResult&)>& check) {
  for (const auto& [name, fingers] :
       {std::pair<std::string, int>{"box", 2}, {"triangle", 3}, {"cylinder", 2}}) {
    for (const double start : {17.0, 95.0}) {
      const GraspResult a = grasp(name, fingers, start, {0.01, -0.005, 25.0}, on);
      const GraspResult b = grasp(name, fingers, start, {0.01, -0.005, 25.0}, off);
      SCOPED_TRACE(name + " " + describe(a));
      expect_same_grasp(a, b);
      EXPECT_EQ(a.object_displacement_m, b.object_displacement_m);
      check(a, b);
    }
  }
}

// Where every finger of the first close touches, the wrist never moves and the grasp is exactly
// the grasp without it (the paper's objects, hand on the centre).
TEST(GraspWrist, AFirstCloseThatTouchesWithEveryFingerChangesNothing) {
  GraspOptions on, off;
  on.wrist_moves = 2;
  off.wrist_moves = 0;
  for_each_paper_grasp_pair(on, off, [](const GraspResult& a, const GraspResult&) {
    EXPECT_EQ(a.wrist_moves, 0);
    EXPECT_NEAR(a.final_hand_xy.x(), 0.01, 1e-6);
    EXPECT_NEAR(a.final_hand_xy.y(), -0.005, 1e-6);
  });
}

// The lift test (docs/physics.md, "The lift test"). Known answers: the hammer's centre of mass
// from its parts (a 14 x 2 cm handle and a 3 x 6 cm head of four times its density: 13.12 cm from
// the handle's end, while the footprint's area centroid, the pose's origin, lies at 10.326 cm),
// and the L's, which is its area centroid (uniform density).
constexpr double kHammerComFromCentroidM =
    0.01 * ((28 * 7.0 + 72 * 15.5) / 100 - (28 * 7.0 + 18 * 15.5) / 46);  // 2.794 cm

GraspRequest lift_request(const std::string& name, const Pose2D& pose, double orientation_deg,
                          const Eigen::Vector2d& hand_xy, double open_radius_m) {
  GraspRequest req;
  req.object = make_builtin_object(name);
  req.surface = build_object_surface(*req.object);
  req.object_pose = pose;
  req.fingers = 2;
  req.initial_orientation_deg = orientation_deg;
  req.hand_center_xy = hand_xy;
  req.open_radius_m = open_radius_m;
  return req;
}

TEST(GraspLift, TheOraclesBestHandPositionIsTheCentreOfMassOfTheParts) {
  const Pose2D pose{0.02, -0.01, 30.0};
  const ObjectPtr hammer = make_builtin_object("hammer");
  const Eigen::Vector2d best = best_hand_xy(*build_object_surface(*hammer), pose);
  const double yaw = deg_to_rad(30.0);
  EXPECT_NEAR(best.x(), 0.02 + kHammerComFromCentroidM * std::cos(yaw), 1e-6);
  EXPECT_NEAR(best.y(), -0.01 + kHammerComFromCentroidM * std::sin(yaw), 1e-6);
  const ObjectPtr l_block = make_builtin_object("l_block");
  const Eigen::Vector2d l_best = best_hand_xy(*build_object_surface(*l_block), pose);
  EXPECT_NEAR(l_best.x(), 0.02, 1e-6);
  EXPECT_NEAR(l_best.y(), -0.01, 1e-6);
}

// With a tolerance no reading reaches, the test only reads: the fingertips' forces give the
// centre of mass's offset from the palm axis where the load does not slip in the fingers (an
// offset along the grasp axis; a small one across it).
TEST(GraspLift, TheFingertipForcesGiveTheCentreOfMassOffset) {
  GraspOptions options;
  options.lift_tests = 1;
  options.lift_tolerance_m = 0.05;
  const Eigen::Vector2d com(kHammerComFromCentroidM, 0);
  // The grasp axis along y (thumb at 90 deg) across the handle.
  for (const Eigen::Vector2d& off :
       {Eigen::Vector2d(0.003, 0), Eigen::Vector2d(-0.003, 0), Eigen::Vector2d(0, 0.008)}) {
    const GraspResult r = run_grasp(lift_request("hammer", {}, 90.0, com - off, 0.15), options);
    SCOPED_TRACE(describe(r));
    ASSERT_TRUE(r.lift_offset_xy.has_value());
    EXPECT_EQ(r.lift_moves, 0);
    EXPECT_NEAR(r.lift_offset_xy->x(), off.x(), 3e-4);
    EXPECT_NEAR(r.lift_offset_xy->y(), off.y(), 3e-4);
  }
}

// A hand started 1 cm off the best position (the oracle's) ends within 2 mm of it on the hammer,
// for offsets along and across the grasp axis (across it the load slips in the fingers and reads
// low, so it takes more than one move). Without the test the hand stays 1 cm off.
TEST(GraspLift, OnTheHammerAHandOneCentimetreOffEndsWithinTwoMillimetresOfTheBestPosition) {
  GraspOptions options;
  options.lift_tests = 4;
  const Pose2D pose{0.01, 0.02, 20.0};
  const double orientation = pose.yaw_deg + 90;  // the grasp axis across the handle
  const GraspRequest base =
      lift_request("hammer", pose, orientation, Eigen::Vector2d::Zero(), kHandReachM);
  const Eigen::Vector2d best = best_hand_xy(*base.surface, pose);
  for (const double direction_deg : {0.0, 90.0, 180.0, 270.0}) {
    const double a = deg_to_rad(direction_deg + pose.yaw_deg);
    GraspRequest req = base;
    req.hand_center_xy = best + 0.01 * Eigen::Vector2d(std::cos(a), std::sin(a));
    GraspOptions off = options;
    off.lift_tests = 0;
    const GraspResult before = run_grasp(req, off);
    const GraspResult r = run_grasp(req, options);
    SCOPED_TRACE("direction " + std::to_string(direction_deg) + ": " + describe(r));
    EXPECT_NEAR((before.final_hand_xy - best).norm(), 0.01, 1e-4);
    EXPECT_GE(r.lift_moves, 1);
    EXPECT_GE(r.probes, before.probes + r.lift_moves);
    EXPECT_LT((r.final_hand_xy - best).norm(), 0.002);
    EXPECT_TRUE(r.stable);
    EXPECT_EQ(r.health_warning, "");
  }
}

// The L (uniform density: its best position is its area centroid, the pose): a 3-finger hand
// started 1 cm off it in four directions. The probes push the block over the table (up to 2.9
// cm), so the best position is the one of the block where the grasp left it: the simulator's
// centre of mass relative to the palm axis when the last squeeze ended (held_com_offset_xy, the
// simulator's truth, which the controller never reads). Without the test it stays 1 to 2.1 cm
// off; with it the hand ends within 2 mm (measured: 0.3 to 1.9 mm). The sensor reads the L's
// offset 1-2 mm high, so the test does not settle under its 1 mm tolerance and uses all four
// moves (docs/physics.md, "The lift test").
TEST(GraspLift, OnTheLAHandOneCentimetreOffEndsWithinTwoMillimetresOfItsCentreOfMass) {
  GraspOptions options;
  options.lift_tests = 4;
  GraspOptions off = options;
  off.lift_tests = 0;
  for (const Eigen::Vector2d& start : {Eigen::Vector2d(0.01, 0), Eigen::Vector2d(0, 0.01),
                                       Eigen::Vector2d(-0.01, 0), Eigen::Vector2d(0, -0.01)}) {
    GraspRequest req = lift_request("l_block", {}, 45.0, start, 0.1);
    req.fingers = 3;
    const GraspResult before = run_grasp(req, off);
    const GraspResult r = run_grasp(req, options);
    SCOPED_TRACE("start " + std::to_string(start.x()) + "," + std::to_string(start.y()) + ": " +
                 describe(r));
    ASSERT_TRUE(before.held_com_offset_xy.has_value());
    ASSERT_TRUE(r.held_com_offset_xy.has_value());
    EXPECT_GT(before.held_com_offset_xy->norm(), 0.009);
    EXPECT_LT(r.held_com_offset_xy->norm(), 0.002);
    EXPECT_GE(r.lift_moves, 1);
    EXPECT_TRUE(r.stable);
    EXPECT_EQ(r.health_warning, "");
  }
}

// The hammer grasped across the handle at its image centroid, 2.8 cm from the centre of mass,
// turns out of the fingers when lifted; the lift test walks the hand to the centre of mass (the
// load slips and reads low, so in several moves) and the grasp holds.
TEST(GraspLift, TheHammerHeldAtItsImageCentroidFallsAndTheLiftTestMovesItsHandToTheMass) {
  GraspOptions options;
  options.lift_tests = 4;
  GraspOptions off = options;
  off.lift_tests = 0;
  const GraspRequest req = lift_request("hammer", {}, 90.0, Eigen::Vector2d::Zero(), 0.12);
  const GraspResult before = run_grasp(req, off);
  SCOPED_TRACE("before: " + describe(before));
  EXPECT_FALSE(before.stable);
  EXPECT_GT(before.object_rotation_deg, 20.0);
  // The simulator's truth at the squeeze: the centre of mass 2.794 cm from the palm axis.
  ASSERT_TRUE(before.held_com_offset_xy.has_value());
  EXPECT_NEAR(before.held_com_offset_xy->norm(), kHammerComFromCentroidM, 1e-3);
  const GraspResult r = run_grasp(req, options);
  SCOPED_TRACE("after: " + describe(r));
  EXPECT_GE(r.lift_moves, 2);
  EXPECT_TRUE(r.stable);
  EXPECT_LT((r.final_hand_xy - Eigen::Vector2d(kHammerComFromCentroidM, 0)).norm(), 0.002);
}

// On the paper's objects with the hand on the centre of mass the test reads an offset below the
// tolerance, and the grasp is exactly the grasp without it.
TEST(GraspLift, ABalancedLoadChangesNothing) {
  GraspOptions on, off;
  on.lift_tests = 3;
  for_each_paper_grasp_pair(on, off, [&on](const GraspResult& a, const GraspResult& b) {
    EXPECT_EQ(a.lift_moves, 0);
    ASSERT_TRUE(a.lift_offset_xy.has_value());
    EXPECT_LT(a.lift_offset_xy->norm(), on.lift_tolerance_m);
    EXPECT_FALSE(b.lift_offset_xy.has_value());
    EXPECT_EQ(a.final_hand_xy, b.final_hand_xy);
  });
}

TEST(GraspLift, ALiftTestNeedsTheLiftAndTheHoldTest) {
  GraspOptions options;
  options.lift_tests = 1;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.lift_test_m = options.lift_m;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("grasp.lift_test_m: ", 0), 0u) << error;
  options.lift_test_m = 0.002;
  options.hold_test = false;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("grasp.lift_tests: ", 0), 0u) << error;
  options.lift_tests = 0;
  EXPECT_TRUE(options.IsValid(&error)) << error;
}

}  // namespace
}  // namespace graspcue::physics
