// The hand's set-up before its first touch (docs/physics.md, "The scene") comes from sensed and
// configured inputs alone: the same inputs with the object elsewhere, or another object, give the
// very same hand. Known answers: the fingertips sit on a circle of the given opening around the
// given hand centre, at grasp.tip_height_m, at the nominal azimuths.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/object.h"
#include "physics/grasp.h"
#include "physics/hand_sim.h"
#include "physics/object_surface.h"

namespace graspcue::physics {
namespace {

TEST(HandStart, KnownAnswersFromTheSensedInputs) {
  GraspOptions o;
  o.open_radius_m = 0.08;
  o.tip_height_m = 0.03;
  const HandStart sensed = hand_start({0.01, -0.02}, 30.0, 3, 0.055, o);
  EXPECT_EQ(sensed.hand_xy, Eigen::Vector2d(0.01, -0.02));
  EXPECT_DOUBLE_EQ(sensed.hand_yaw_rad, deg_to_rad(30.0));
  EXPECT_DOUBLE_EQ(sensed.open_radius_m, 0.055);  // the sensed opening wins
  EXPECT_DOUBLE_EQ(sensed.tip_height_m, 0.03);    // configured
  EXPECT_DOUBLE_EQ(sensed.azimuth_rad[0], 0.0);
  EXPECT_DOUBLE_EQ(sensed.azimuth_rad[1], deg_to_rad(120.0));
  EXPECT_DOUBLE_EQ(sensed.azimuth_rad[2], deg_to_rad(-120.0));
  // Nothing sensed: the configured opening. Two fingers: thumb and finger 1 opposite.
  const HandStart configured = hand_start({0, 0}, 0.0, 2, std::nullopt, o);
  EXPECT_DOUBLE_EQ(configured.open_radius_m, 0.08);
  EXPECT_DOUBLE_EQ(configured.azimuth_rad[0], 0.0);
  EXPECT_DOUBLE_EQ(configured.azimuth_rad[1], kPi);
  EXPECT_DOUBLE_EQ(configured.azimuth_rad[2], kPi / 2);  // finger 2 parked, unused
  // The oracle closes along the same nominal directions (degrees, the used fingers only).
  EXPECT_EQ(nominal_azimuths_deg(2), (std::vector<double>{0, 180}));
  EXPECT_EQ(nominal_azimuths_deg(3), (std::vector<double>{0, 120, -120}));
}

// Where the simulated hand is at step 0, for one hand start in a given world.
struct HandState {
  std::vector<Eigen::Vector3d> tips;
  std::vector<double> radii, azimuths;
  Eigen::Matrix4d palm;
};

HandState state_in(const HandStart& hand, const ObjectModel& object, const Pose2D& pose,
                   const GraspOptions& options) {
  const ObjectSurface surface(object);
  HandSimSetup setup;
  setup.world = {&object, &surface, pose, {}};
  setup.hand = hand;
  const HandSim sim(setup, options);
  HandState s;
  for (int f = 0; f < 3; ++f) {
    s.tips.push_back(sim.fingertip_centre_world(f));
    s.radii.push_back(sim.finger_radius(f));
    s.azimuths.push_back(sim.finger_azimuth(f));
  }
  s.palm = sim.world_from_palm().matrix();
  return s;
}

// The object moved away from the hand centre (which stands for the segmented centroid), turned,
// and replaced by objects of other sizes: the hand starts exactly where it did.
TEST(HandStart, NothingFollowsTheTrueObject) {
  const GraspOptions o;
  const Eigen::Vector2d centre(0.01, -0.005);
  const double yaw_deg = 41.0, opening = 0.068;
  for (int fingers : {2, 3}) {
    SCOPED_TRACE(fingers);
    const HandStart hand = hand_start(centre, yaw_deg, fingers, opening, o);
    const ObjectPtr box = make_builtin_object("box");
    const ObjectPtr cube = make_builtin_object("cube");  // 5 cm, higher than the box's 4 cm
    auto small = std::make_shared<ObjectModel>(*box);    // the box at half size, 2 cm high
    small->size = box->size / 2;
    for (auto& v : small->mesh.vertices) v /= 2;
    const HandState reference = state_in(hand, *box, {centre.x(), centre.y(), 0}, o);
    const std::vector<std::pair<ObjectPtr, Pose2D>> worlds = {
        {box, {centre.x() + 0.006, centre.y() - 0.004, 25}},  // off the centroid by 7 mm
        {box, {centre.x() - 0.01, centre.y() + 0.008, 70}},
        {cube, {centre.x() + 0.003, centre.y(), 10}},
        {small, {centre.x(), centre.y() + 0.012, -30}},
    };
    for (const auto& [object, pose] : worlds) {
      SCOPED_TRACE(object->name + " at " + std::to_string(pose.x) + "," + std::to_string(pose.y));
      const HandState s = state_in(hand, *object, pose, o);
      EXPECT_EQ(s.palm, reference.palm);
      for (int f = 0; f < 3; ++f) {
        EXPECT_EQ(s.tips[f], reference.tips[f]) << f;
        EXPECT_EQ(s.radii[f], reference.radii[f]) << f;
        EXPECT_EQ(s.azimuths[f], reference.azimuths[f]) << f;
      }
    }
    // And that hand is the one asked for: every fingertip on the opening's circle around the
    // centre, at the configured height, at the nominal azimuth from the start orientation.
    for (int f = 0; f < 3; ++f) {
      const double a = deg_to_rad(yaw_deg) + hand.azimuth_rad[f];
      EXPECT_NEAR(reference.tips[f].x(), centre.x() + opening * std::cos(a), 1e-6) << f;
      EXPECT_NEAR(reference.tips[f].y(), centre.y() + opening * std::sin(a), 1e-6) << f;
      EXPECT_NEAR(reference.tips[f].z(), o.tip_height_m, 1e-6) << f;
    }
  }
}

// Through the whole grasp: with the object out of the fingers' reach wherever it lies, probe 1
// closes every finger onto the palm axis and the trial ends untouched. How long that takes depends
// on the opening alone, so two true poses and two objects give the same step count, and another
// opening does not (the measure sees the opening).
TEST(HandStart, AnUntouchedGraspTakesTheSameStepsWhereverTheObjectIs) {
  const auto untouched = [](const std::string& name, const Pose2D& pose,
                            std::optional<double> opening) {
    GraspRequest req;
    req.object = make_builtin_object(name);
    req.object_pose = pose;
    req.fingers = 3;
    req.initial_orientation_deg = 20;
    req.hand_center_xy = {0.0, 0.0};
    req.open_radius_m = opening;
    const GraspResult r = run_grasp(req, GraspOptions{});
    EXPECT_EQ(r.probes, 1);
    EXPECT_TRUE(r.contacts.size() < 3u);
    EXPECT_FALSE(r.mu0.has_value());
    EXPECT_EQ(r.health_warning, "");
    return r.sim_steps;
  };
  const int64_t steps = untouched("box", {0.2, 0.0, 0}, 0.06);
  EXPECT_EQ(untouched("box", {-0.15, 0.25, 60}, 0.06), steps);
  EXPECT_EQ(untouched("cylinder", {0.0, -0.3, 0}, 0.06), steps);
  EXPECT_NE(untouched("box", {0.2, 0.0, 0}, 0.1), steps);
  // Without a sensed opening the hand opens to grasp.open_radius_m, wherever the object is.
  const int64_t configured = untouched("box", {0.2, 0.0, 0}, std::nullopt);
  EXPECT_EQ(untouched("cube", {0.0, 0.3, 0}, std::nullopt), configured);
  EXPECT_EQ(untouched("box", {0.2, 0.0, 0}, GraspOptions{}.open_radius_m), configured);
}

TEST(HandStart, RunGraspRefusesAnOpeningOutsideTheHand) {
  GraspRequest req;
  req.object = make_builtin_object("box");
  req.fingers = 2;
  req.open_radius_m = GraspOptions{}.fingertip_radius_m;  // must exceed it
  EXPECT_THROW(run_grasp(req, GraspOptions{}), std::invalid_argument);
  req.open_radius_m = kHandReachM + 0.01;
  EXPECT_THROW(run_grasp(req, GraspOptions{}), std::invalid_argument);
  req.open_radius_m = std::nan("");
  EXPECT_THROW(run_grasp(req, GraspOptions{}), std::invalid_argument);
}

// The wrist (HandSim::move_arm_xy): the hand, open and touching nothing, moves over the table to
// the commanded point and holds there; its height and the fingers' opening stay as they were.
TEST(HandSimWrist, MovesThePalmToTheTargetAndHoldsIt) {
  const ObjectPtr object = make_builtin_object("box");
  const ObjectSurface surface(*object);
  const GraspOptions options;
  HandSimSetup setup;
  setup.world = {object.get(), &surface, {0.3, 0.0, 0.0}, {}};  // far beside the hand
  setup.hand = hand_start({0.01, -0.02}, 30.0, 2, 0.06, options);
  HandSim sim(setup, options);
  const double z0 = sim.world_from_palm().translation().z();
  const double radius0 = sim.finger_radius(0);
  EXPECT_NEAR(sim.arm_xy().x(), 0.01, 1e-9);
  EXPECT_NEAR(sim.arm_xy().y(), -0.02, 1e-9);
  const Eigen::Vector2d target(0.022, -0.005);
  sim.move_arm_xy(target, 0.2);
  const int64_t steps = static_cast<int64_t>(0.3 / sim.dt());  // the move, then 0.1 s of holding
  for (int64_t i = 0; i < steps; ++i) sim.step();
  EXPECT_TRUE(sim.motion_done(HandSim::arm_x_dof()));
  const Eigen::Vector3d palm = sim.world_from_palm().translation();
  EXPECT_NEAR(palm.x(), target.x(), 1e-4);
  EXPECT_NEAR(palm.y(), target.y(), 1e-4);
  EXPECT_NEAR(palm.z(), z0, 1e-4);
  EXPECT_NEAR(sim.arm_xy().x(), target.x(), 1e-4);
  EXPECT_NEAR(sim.arm_xy().y(), target.y(), 1e-4);
  EXPECT_NEAR(sim.finger_radius(0), radius0, 1e-4);
  EXPECT_EQ(sim.health_issue().check, HealthCheck::kNone);
}

}  // namespace
}  // namespace graspcue::physics
