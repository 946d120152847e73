// `graspcue grasp --object OBJ --fingers 2|3 --orientation DEG [--pose X,Y,YAW] [--seed N]
// [--open-radius M] [--tip-height M] [--offset DX,DY] [--azimuths A,B[,C]] [--json]`: one
// haptically guided, probe-based grasp in the Bullet simulation (CONTRACT.md, docs/physics.md),
// with the hand centred on the given pose (or `--offset` from it) and the default [grasp] options.
// `--offset` and `--azimuths` give a start configuration (docs/physics.md, "The controller"). There
// is no image: the opening and the fingertip height are the configured ones (grasp.open_radius_m,
// grasp.tip_height_m) or the flags'; the command refuses an object the hand so set up would start
// inside of, or whose top the palm would hit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/command.h"
#include "core/angles.h"
#include "core/errors.h"
#include "core/object.h"
#include "mesh/mesh_loader.h"
#include "physics/grasp.h"

namespace graspcue::app {
namespace {

struct GraspArgs {
  std::string object;
  int fingers = 0;
  double orientation_deg = 0;
  std::string pose = "0,0,0";
  double scale = 1.0;
  std::string up = "z";
  uint64_t seed = 1;
  double open_radius_m = physics::GraspOptions{}.open_radius_m;
  double tip_height_m = physics::GraspOptions{}.tip_height_m;
  int wrist_moves = physics::GraspOptions{}.wrist_moves;
  int lift_tests = physics::GraspOptions{}.lift_tests;
  std::string offset;    // DX,DY (m, world frame): hand centre minus the pose's centre
  std::string azimuths;  // A,B[,C] (deg, hand frame, thumb first)
  bool json = false;
};

// The options' check, naming this command's flags for the two keys they set.
physics::GraspOptions grasp_options(const GraspArgs& a) {
  physics::GraspOptions options;
  options.open_radius_m = a.open_radius_m;
  options.tip_height_m = a.tip_height_m;
  options.wrist_moves = a.wrist_moves;
  options.lift_tests = a.lift_tests;
  std::string error;
  if (!options.IsValid(&error)) {
    for (const auto& [key, flag] :
         {std::pair<std::string, std::string>{"grasp.open_radius_m", "--open-radius"},
          {"grasp.tip_height_m", "--tip-height"},
          {"grasp.wrist_moves", "--wrist-moves"},
          {"grasp.lift_tests", "--lift-tests"}}) {
      if (error.rfind(key, 0) == 0) error = flag + error.substr(key.size());
    }
    throw BadInput(error);
  }
  return options;
}

// The user named the object and the hand is centred on its pose, so the command can tell when the
// configured set-up does not suit it (the controller itself is never told the object).
// A length for a message, to 0.1 mm.
std::string metres_text(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", m);
  return buf;
}

// `offset_m`: how far the hand stands from the object's centre (--offset).
void check_set_up_fits(const ObjectModel& object, const physics::GraspOptions& o, double offset_m) {
  double footprint = 0;
  for (const auto& v : object.mesh.vertices)
    footprint = std::max(footprint, std::hypot(v.x(), v.y()));
  const double needed = footprint + offset_m + o.fingertip_radius_m;
  if (!(o.open_radius_m > needed)) {
    throw BadInput("--open-radius: " + metres_text(o.open_radius_m) +
                   " m starts the fingertips inside the object (its footprint reaches " +
                   metres_text(footprint) + " m from its centre" +
                   (offset_m > 0 ? ", the hand stands " + metres_text(offset_m) + " m off it"
                                 : std::string()) +
                   "; needs more than " + metres_text(needed) + " m)");
  }
  std::string why;
  if (!physics::tip_height_suits(object.height(), o, &why)) {
    const std::string key = "grasp.tip_height_m";
    throw BadInput("--tip-height" + why.substr(key.size()));
  }
}

nlohmann::json vec3(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

void run_grasp_command(const GraspArgs& a) {
  // Cheap checks first, the object (a mesh import) last.
  if (a.fingers != 2 && a.fingers != 3) {
    throw BadInput("--fingers: must be 2 or 3, got " + std::to_string(a.fingers));
  }
  if (!std::isfinite(a.orientation_deg)) {
    throw BadInput("--orientation: must be a finite angle in degrees");
  }
  const Pose2D pose = parse_pose(a.pose, "--pose");
  if (!std::isfinite(pose.yaw_deg)) throw BadInput("--pose: yaw must be finite");
  if (a.up != "z" && a.up != "y") throw BadInput("--up: must be z or y, got '" + a.up + "'");
  const physics::GraspOptions options = grasp_options(a);
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  if (!a.offset.empty()) {
    const std::vector<double> d = parse_numbers(a.offset, "--offset", "DX,DY (two numbers)", 2, 2);
    offset = {d[0], d[1]};
    if (offset.norm() > physics::kHandReachM) {
      throw BadInput("--offset: " + metres_text(offset.norm()) +
                     " m from the object's centre is beyond the hand's reach (" +
                     metres_text(physics::kHandReachM) + " m)");
    }
  }
  std::vector<double> azimuths;
  if (!a.azimuths.empty()) {
    azimuths =
        parse_numbers(a.azimuths, "--azimuths", "A,B or A,B,C (one per finger, thumb first)", 2, 3);
    std::string why;
    if (!physics::start_azimuths_valid(azimuths, a.fingers, options.open_radius_m, options, &why)) {
      throw BadInput("--azimuths: " + why);
    }
  }
  const ObjectPtr object = mesh::resolve_object(a.object, a.scale, a.up[0], "--object");
  check_set_up_fits(*object, options, offset.norm());

  physics::GraspRequest req;
  req.object = object;
  req.object_pose = pose;
  req.fingers = a.fingers;
  req.initial_orientation_deg = a.orientation_deg;
  // The command centres the hand on the pose, or --offset from it.
  req.hand_center_xy = Eigen::Vector2d(pose.x, pose.y) + offset;
  req.start_azimuths_deg = azimuths;
  req.seed = a.seed;
  req.trial = 0;
  // No image: no sensed opening, the hand opens to grasp.open_radius_m (--open-radius).
  const physics::GraspResult g = physics::run_grasp(req, options);

  nlohmann::json out;
  out["object"] = object->name;
  out["fingers"] = a.fingers;
  out["initial_orientation_deg"] = g.initial_orientation_deg;
  out["final_orientation_deg"] = g.final_orientation_deg;
  out["mu0"] = g.mu0 ? nlohmann::json(*g.mu0) : nlohmann::json(nullptr);
  out["probes"] = g.probes;
  out["stable"] = g.hold_tested ? nlohmann::json(g.stable) : nlohmann::json(nullptr);
  out["object_displacement_m"] = g.object_displacement_m;
  out["sim_steps"] = g.sim_steps;
  nlohmann::json contacts = nlohmann::json::array();
  for (const auto& c : g.contacts) {
    contacts.push_back(
        {{"finger", c.finger}, {"position", vec3(c.position)}, {"normal", vec3(c.normal)}});
  }
  out["contacts"] = contacts;
  // Beyond the contract (fields may be added, never removed).
  out["object_rotation_deg"] = g.object_rotation_deg;
  out["probe_disturbance_m"] = g.probe_disturbance_m;
  out["converged"] = g.converged;
  out["hit_probe_limit"] = g.hit_probe_limit;
  out["pose"] = {pose.x, pose.y, pose.yaw_deg};
  out["hand_center_xy"] = {req.hand_center_xy.x(), req.hand_center_xy.y()};
  // The wrist (docs/physics.md, "The wrist"): re-centrings, and where the hand ended.
  out["wrist_moves"] = g.wrist_moves;
  out["final_hand_xy"] = {g.final_hand_xy.x(), g.final_hand_xy.y()};
  // The lift test (docs/physics.md, "The lift test"): moves, and the last offset it read (null
  // when none was read).
  out["lift_moves"] = g.lift_moves;
  out["held_com_offset_xy"] =
      g.held_com_offset_xy ? nlohmann::json{g.held_com_offset_xy->x(), g.held_com_offset_xy->y()}
                           : nlohmann::json(nullptr);
  out["lift_offset_xy"] = g.lift_offset_xy
                              ? nlohmann::json{g.lift_offset_xy->x(), g.lift_offset_xy->y()}
                              : nlohmann::json();
  nlohmann::json start_azimuths = nlohmann::json::array();
  for (const double az : azimuths.empty() ? physics::nominal_azimuths_deg(a.fingers) : azimuths) {
    start_azimuths.push_back(az);
  }
  out["start_azimuths_deg"] = start_azimuths;
  out["seed"] = a.seed;
  // The simulation's health (docs/physics.md, "Health checks"): "" when every check passed.
  out["sim_warning"] = g.health_warning;
  emit_result(out, a.json);
}

void add_grasp(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "grasp", "One haptically guided, probe-based grasp in the Bullet simulation");
  auto a = std::make_shared<GraspArgs>();
  sub->add_option("--object", a->object,
                  "built-in name (box, cube, triangle, cylinder, l_block, t_block, hammer, arc) or "
                  "mesh file")
      ->required();
  sub->add_option("--fingers", a->fingers, "2 (thumb and one finger) or 3")->required();
  sub->add_option("--orientation", a->orientation_deg,
                  "start orientation of the hand (deg, ccw; the thumb's direction)")
      ->required();
  sub->add_option("--pose", a->pose, "X,Y,YAW: object centre on the table (m) and yaw (deg)")
      ->capture_default_str();
  sub->add_option("--scale", a->scale, "scale applied to a mesh file")->capture_default_str();
  sub->add_option("--up", a->up, "up axis of a mesh file: z or y")->capture_default_str();
  sub->add_option("--seed", a->seed, "random seed (tactile noise)")->capture_default_str();
  sub->add_option("--open-radius", a->open_radius_m,
                  "radius the fingertips open to (m; grasp.open_radius_m); must clear the "
                  "object's footprint")
      ->capture_default_str();
  sub->add_option("--tip-height", a->tip_height_m,
                  "height of the fingertip centres above the table (m; grasp.tip_height_m); the "
                  "palm sits finger_length_m above them")
      ->capture_default_str();
  sub->add_option("--wrist-moves", a->wrist_moves,
                  "re-centrings of the hand on its contacts when the first close leaves a finger "
                  "on nothing (grasp.wrist_moves; each a probe)")
      ->capture_default_str();
  sub->add_option("--lift-tests", a->lift_tests,
                  "lift tests that may set the object down and move the hand towards its centre "
                  "of mass (grasp.lift_tests; each move a probe)")
      ->capture_default_str();
  sub->add_option("--offset", a->offset,
                  "DX,DY: start the hand this far (m, world frame) from the object's centre");
  sub->add_option("--azimuths", a->azimuths,
                  "A,B[,C]: the fingers' start azimuths (deg, hand frame, thumb first; default "
                  "0,180 or 0,120,-120)");
  sub->add_flag("--json", a->json, "print one JSON object on stdout");
  sub->callback([a] { run_grasp_command(*a); });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_grasp);
}  // namespace graspcue::app
