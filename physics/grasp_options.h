#pragma once
// Options of the simulated hand and the probe-based grasp controller (config section [grasp]).
// Every threshold of docs/physics.md is a field here, with its default and its reason.
#include <cstdint>
#include <string>
#include <vector>

#include "core/options.h"

namespace graspcue::physics {

// How far the fingertips can open: the radial slides end this far from the palm axis
// (docs/physics.md, "The scene"). No opening, configured or sensed, may exceed it.
constexpr double kHandReachM = 0.15;

// The nominal azimuths (deg, hand frame, thumb first) of the fingers a grasp uses: 2 fingers 0 and
// 180, 3 fingers 0, +120 and -120. The hand starts there (hand_start) and the scoring oracle
// closes the fingers along them (oracle.h).
std::vector<double> nominal_azimuths_deg(int fingers);

struct GraspOptions {
  // --- Controller (docs/physics.md, "The controller") ----------------------------------------
  int max_probes = 40;              // a trial needing more probes ends unstable
  double max_step_m = 0.01;         // largest finger step along the surface per probe
  double min_step_m = 0.001;        // smaller proposed steps do not count; halving stops below it
  double force_tol = 0.1;           // rho_f change that counts as a change
  double mu0_target = 0.05;         // stop as soon as the grasp's mu0 is below this
  double contact_noise_deg = 0.5;   // tactile normal noise (std, about the vertical axis)
  double contact_noise_m = 0.0002;  // tactile position noise (std, per horizontal axis)

  // --- Squeeze, lift, hold, stability ----------------------------------------------------------
  double squeeze_force_n = 4.0;   // radial force of every finger once the grasp is chosen
  double squeeze_depth_m = 0.01;  // rest point of the squeezing finger springs inside the contact
  double squeeze_s = 0.15;        // squeeze time before lifting (force ramps up in its first half)
  double lift_m = 0.05;           // lift height
  double lift_s = 0.25;           // duration of the (minimum-jerk) lift
  double hold_s = 1.0;            // hold time after the lift
  double stable_dist_m = 0.005;   // max object displacement relative to the hand while lifted
  double stable_angle_deg = 5.0;  // max object rotation relative to the hand while lifted
  // Squeeze, lift and hold after the last probe to measure `stable`. Off, the grasp ends at the
  // last probe's contacts: everything but `stable` (then not measured) is the same, at a fraction
  // of the simulation (docs/physics.md, "Squeeze, lift, hold").
  bool hold_test = true;

  // --- Hand geometry and motion ----------------------------------------------------------------
  double fingertip_radius_m = 0.005;  // capsule radius of a fingertip
  double fingertip_length_m = 0.02;   // capsule segment length (vertical line contact)
  double finger_length_m = 0.06;      // palm joint to fingertip centre, vertical
  double open_clearance_m = 0.01;     // a sensed opening clears the object's extent by this much
  // Lowered with a fingertip onto a neighbouring object (scenes with several objects), the hand
  // lifts, turns by this much and is lowered again, alternating sides (docs/physics.md, "Grasping
  // in clutter"); each lowering that meets a neighbour is a probe.
  double descent_turn_deg = 15.0;
  // The wrist (docs/physics.md, "The wrist"): when the first close leaves a finger on nothing while
  // another touches, the hand re-centres on the touched contacts, moved wrist_depth_m into the
  // object along their normals, and all fingers close again; at most wrist_moves times, each a
  // probe. 0 moves (the default until the experiments of docs/physics.md, "The wrist", decide):
  // the hand stays where the arm put it.
  int wrist_moves = 0;
  double wrist_depth_m = 0.01;
  // The lift test (docs/physics.md, "The lift test"): once the hand has lifted the object by
  // lift_test_m, the fingertips' force sensors give the horizontal offset of the load's centre of
  // mass from the palm axis (moment over weight); at least lift_tolerance_m off, the hand sets the
  // object down, moves by that offset and grasps again (a probe), at most lift_tests times. 0
  // tests (the default until the experiments of docs/physics.md decide): the lift goes on.
  int lift_tests = 0;
  double lift_test_m = 0.002;
  double lift_tolerance_m = 0.001;
  // The hand's set-up before the first touch (docs/physics.md, "The scene"): configured, never
  // read from the object. The opening is used whenever the request carries no sensed one (no
  // image, or nothing segmented); 0.07 m clears every built-in object (the box's half-diagonal
  // is 4.72 cm, + 5 mm fingertip + 1 cm clearance = 6.22 cm) from a hand centred within 7.8 mm.
  double open_radius_m = 0.07;       // radius the fingertips open to (fingertip centres)
  double tip_height_m = 0.02;        // height of the fingertip centres above the table
  double probe_force_n = 0.3;        // force limit while closing for a probe (light touch)
  double close_speed_mps = 0.15;     // closing speed far from the expected surface
  double approach_speed_mps = 0.05;  // closing speed in the last approach_gap_m
  double approach_gap_m = 0.003;     // slow down this far before the expected surface
  double retract_speed_mps = 0.3;    // peak radial speed when opening
  double probe_retract_m = 0.01;     // a probing finger opens this far beyond its contact
  double azimuth_speed_dps = 360.0;  // peak azimuth speed of a finger
  double touch_distance_m = 0.0003;  // manifold distance that counts as a touch

  // --- Simulation (docs/physics.md, "The scene") ---------------------------------------------
  double time_step_s = 1.0 / 480.0;  // fixed step; small steps keep grasped objects still
  int solver_iterations = 20;        // sequential-impulse iterations per step
  bool friction_anchors = true;      // keep friction anchored at the first touch point
  double contact_erp = 0.2;          // contact error reduction (soft penetration recovery)
  double fingertip_friction = 1.0;   // multiplied with the object's friction (Bullet's rule)
  double table_friction = 1.0;       // multiplied with the object's friction
  // Torsional friction of a soft fingertip (m; Bullet multiplies it with the object's friction):
  // 0.0035 x 0.5 = (2/3) mu a for a contact patch of radius a = 5 mm.
  double fingertip_spinning_friction = 0.0035;
  double collision_margin_m = 0.001;  // Bullet margin of the object (hulls are shrunk by it)
  double max_motion_s = 1.0;          // a closing finger gives up this long after it should
                                      // have reached the palm axis

  template <class V>
  void visit(V& v) {
    v.field("max_probes", max_probes, "probes after which a trial ends unstable", 1, 1000);
    v.field("max_step_m", max_step_m, "largest finger step along the surface per probe (m)", 1e-4,
            0.1);
    v.field("min_step_m", min_step_m,
            "smallest finger step that is tried; halving stops below it (m)", 1e-5, 0.05);
    v.field("force_tol", force_tol, "change of the force residual rho_f that counts", 0.0, 4.0);
    v.field("mu0_target", mu0_target, "stop probing once mu0 is below this", 0.0, 10.0);
    v.field("contact_noise_deg", contact_noise_deg,
            "std of the tactile normal noise about the vertical axis (deg)", 0.0, 30.0);
    v.field("contact_noise_m", contact_noise_m,
            "std of the tactile position noise per horizontal axis (m)", 0.0, 0.01);
    v.field("squeeze_force_n", squeeze_force_n, "radial squeeze force of every finger (N)", 0.01,
            100.0);
    v.field("squeeze_depth_m", squeeze_depth_m,
            "the squeeze springs' rest points lie this far inside the contacts (m)", 0.001, 0.1);
    v.field("squeeze_s", squeeze_s,
            "squeeze time before lifting; the force ramps up in its first half (s)", 0.01, 5.0);
    v.field("lift_m", lift_m, "lift height (m)", 0.0, 0.5);
    v.field("lift_s", lift_s, "duration of the lift (s)", 0.01, 10.0);
    v.field("hold_s", hold_s, "hold time after the lift (s)", 0.0, 60.0);
    v.field("stable_dist_m", stable_dist_m,
            "max object displacement relative to the hand while lifted (m)", 0.0, 0.1);
    v.field("stable_angle_deg", stable_angle_deg,
            "max object rotation relative to the hand while lifted (deg)", 0.0, 90.0);
    v.field("hold_test", hold_test,
            "squeeze, lift and hold after the last probe to measure stable (false: stable is not "
            "measured)");
    v.field("fingertip_radius_m", fingertip_radius_m, "fingertip capsule radius (m)", 0.001, 0.03);
    v.field("fingertip_length_m", fingertip_length_m, "fingertip capsule segment length (m)", 0.0,
            0.1);
    v.field("finger_length_m", finger_length_m, "palm to fingertip centre, vertical (m)", 0.02,
            0.5);
    v.field("open_clearance_m", open_clearance_m,
            "a sensed opening clears the object's extent in the image by this much (m)", 0.001,
            0.1);
    v.field("descent_turn_deg", descent_turn_deg,
            "turn between two lowerings of the hand when a fingertip met a neighbouring object",
            1.0, 60.0);
    v.field("wrist_moves", wrist_moves,
            "re-centrings of the hand on its contacts when the first close leaves a finger on "
            "nothing (each a probe; 0: off)",
            0, 10);
    v.field("wrist_depth_m", wrist_depth_m,
            "a re-centred hand stands this far inside the object from its contacts (m)", 0.001,
            0.05);
    v.field("lift_tests", lift_tests,
            "lift tests that may move the hand towards the load's centre of mass (each move a "
            "probe; 0: off)",
            0, 10);
    v.field("lift_test_m", lift_test_m,
            "the lift test reads the fingertips' forces once the hand has lifted this far (m)",
            0.0005, 0.02);
    v.field("lift_tolerance_m", lift_tolerance_m,
            "a centre of mass at least this far from the palm axis moves the hand (m)", 0.0001,
            0.05);
    v.field("open_radius_m", open_radius_m,
            "radius the fingertips open to unless one is sensed (no image, nothing segmented; m)",
            0.01, kHandReachM);
    v.field("tip_height_m", tip_height_m,
            "height of the fingertip centres above the table at the start; configured, not read "
            "from the object (m)",
            0.005, 0.5);
    v.field("probe_force_n", probe_force_n, "finger force limit while probing (N)", 0.01, 50.0);
    v.field("close_speed_mps", close_speed_mps, "finger closing speed (m/s)", 0.001, 2.0);
    v.field("approach_speed_mps", approach_speed_mps,
            "closing speed near the expected surface (m/s)", 0.001, 2.0);
    v.field("approach_gap_m", approach_gap_m,
            "distance before the expected surface where closing slows down (m)", 0.0, 0.05);
    v.field("retract_speed_mps", retract_speed_mps, "peak finger opening speed (m/s)", 0.01, 5.0);
    v.field("probe_retract_m", probe_retract_m,
            "how far a probing finger opens beyond its contact before moving (m)", 0.001, 0.2);
    v.field("azimuth_speed_dps", azimuth_speed_dps, "peak finger azimuth speed (deg/s)", 1.0,
            10000.0);
    v.field("touch_distance_m", touch_distance_m, "contact distance that counts as a touch (m)",
            0.0, 0.005);
    v.field("time_step_s", time_step_s, "fixed simulation time step (s)", 1e-4, 1.0 / 480.0);
    v.field("solver_iterations", solver_iterations, "constraint solver iterations per step", 1,
            1000);
    v.field("friction_anchors", friction_anchors,
            "anchor friction at the first touch point (Bullet friction anchors)");
    v.field("contact_erp", contact_erp, "contact error reduction parameter", 0.0, 1.0);
    v.field("fingertip_friction", fingertip_friction,
            "fingertip friction (multiplied with the object's)", 0.0, 10.0);
    v.field("table_friction", table_friction, "table friction (multiplied with the object's)", 0.0,
            10.0);
    v.field("fingertip_spinning_friction", fingertip_spinning_friction,
            "torsional friction of a soft fingertip (m)", 0.0, 0.1);
    v.field("collision_margin_m", collision_margin_m, "Bullet collision margin of the object (m)",
            1e-5, 0.01);
    v.field("max_motion_s", max_motion_s,
            "extra time a closing finger gets beyond reaching the palm axis (s)", 0.05, 10.0);
  }

  // The ranges of visit() and the rules between fields: min_step_m <= max_step_m (halving starts
  // at the largest step and stops below the smallest), approach_speed_mps <= close_speed_mps (the
  // approach slows down), fingertip_radius_m < open_radius_m (a finger closes until its tip
  // reaches the palm axis: it must start outside), fingertip_length_m / 2 + fingertip_radius_m <=
  // tip_height_m (the fingertip capsule starts clear of the table). False with *error naming
  // `prefix`key (docs/configuration.md).
  bool IsValid(std::string* error, const std::string& prefix = "grasp.") const {
    if (!(check_ranges(*this, prefix, error) &&
          check_not_above(prefix, "min_step_m", min_step_m, "max_step_m", max_step_m, error) &&
          check_not_above(prefix, "approach_speed_mps", approach_speed_mps, "close_speed_mps",
                          close_speed_mps, error))) {
      return false;
    }
    if (!(open_radius_m > fingertip_radius_m)) {
      if (error) {
        *error = prefix + "open_radius_m: " + option_value_text(open_radius_m) +
                 " does not exceed " + prefix +
                 "fingertip_radius_m = " + option_value_text(fingertip_radius_m);
      }
      return false;
    }
    if (lift_tests > 0 && !(lift_test_m < lift_m)) {
      if (error) {
        *error = prefix + "lift_test_m: " + option_value_text(lift_test_m) + " is not below " +
                 prefix + "lift_m = " + option_value_text(lift_m) +
                 " (the lift test reads the forces during the lift)";
      }
      return false;
    }
    if (lift_tests > 0 && !hold_test) {
      if (error) {
        *error = prefix + "lift_tests: " + std::to_string(lift_tests) + " needs " + prefix +
                 "hold_test = true (the lift test is the start of the lift)";
      }
      return false;
    }
    const double tip_bottom = fingertip_length_m / 2 + fingertip_radius_m;
    if (tip_height_m < tip_bottom) {
      if (error) {
        *error = prefix + "tip_height_m: " + option_value_text(tip_height_m) +
                 " puts the fingertips into the table (at least " + prefix +
                 "fingertip_length_m / 2 + " + prefix +
                 "fingertip_radius_m = " + option_value_text(tip_bottom) + ")";
      }
      return false;
    }
    return true;
  }
};

}  // namespace graspcue::physics
