// The probe-based grasp controller (docs/physics.md, "The controller"). It sees only what a
// real hand sees: its joint positions and the tactile contacts (point and normal, with noise).
// Object shape and pose stay inside the simulation (HandSim) and the sensor model (ObjectSurface);
// the hand's start is made from the request's hand fields alone (hand_start).
#include "physics/grasp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"
#include "core/rng.h"
#include "physics/hand_sim.h"
#include "physics/mu0.h"
#include "physics/object_surface.h"

namespace graspcue::physics {
namespace {

struct Contact {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();   // world
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();  // unit, into the object
};

double force_residual(const std::vector<Contact>& c) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& k : c) sum += k.n;
  return sum.squaredNorm();
}

Eigen::Vector3d moment_residual(const std::vector<Contact>& c) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& k : c) centroid += k.p;
  centroid /= static_cast<double>(c.size());
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& k : c) m += (k.p - centroid).cross(k.n);
  return m;
}

std::optional<double> mu0_of(const std::vector<Contact>& c) {
  std::vector<ContactPoint> points;
  points.reserve(c.size());
  for (const auto& k : c) points.push_back({k.p, k.n});
  const Mu0Result r = compute_mu0(points);
  if (!r.feasible || !std::isfinite(r.mu0)) return std::nullopt;
  return r.mu0;
}

// The horizontal surface tangent at a contact (the direction a finger can slide in).
Eigen::Vector3d tangent_of(const Contact& c) {
  Eigen::Vector3d t(-c.n.y(), c.n.x(), 0);
  const double len = t.norm();
  return len > 1e-9 ? Eigen::Vector3d(t / len) : Eigen::Vector3d::Zero();
}

// The step along finger j's tangent that zeroes the linearised moment (docs/physics.md, "The
// controller", item 3): moving p_j by s t_j changes m by s (t_j x n_j - t_j x sum(n) / N); least
// squares for s.
double proposed_step(const std::vector<Contact>& c, size_t j, double max_step) {
  const Eigen::Vector3d t = tangent_of(c[j]);
  if (t.isZero()) return 0;
  Eigen::Vector3d sum_n = Eigen::Vector3d::Zero();
  for (const auto& k : c) sum_n += k.n;
  const Eigen::Vector3d dm = t.cross(c[j].n) - t.cross(sum_n) / static_cast<double>(c.size());
  const double denom = dm.squaredNorm();
  if (denom < 1e-12) return 0;
  const double s = -moment_residual(c).dot(dm) / denom;
  return std::clamp(s, -max_step, max_step);
}

// The lift test (docs/physics.md, "The lift test") averages the fingertips' loads over this many
// steps (25 ms at the default step) and reads no offset from less load than this (N; a 10 g
// object weighs 0.098 N).
constexpr int64_t kLoadWindowSteps = 12;
constexpr double kMinLoadN = 0.02;

// The horizontal offset (world) of a lifted load's centre of mass from the palm axis, from the
// fingertips' loads summed over some steps: a load of weight W whose centre of mass lies r from
// the axis pushes the fingertips down with W and turns them about the axis with r x (0, 0, -W),
// so r = (M_y, -M_x) / W (a vertical acceleration scales both alike). Empty when the fingers
// carry no load (the object slipped out).
std::optional<Eigen::Vector2d> load_offset(const HandSim::Load& summed, int64_t steps) {
  const double weight = -summed.force.z() / static_cast<double>(steps);
  const Eigen::Vector3d moment = summed.moment / static_cast<double>(steps);
  if (!(weight > kMinLoadN)) return std::nullopt;
  return Eigen::Vector2d(moment.y() / weight, -moment.x() / weight);
}

class Controller {
 public:
  Controller(const GraspRequest& req, const GraspOptions& opt, const ObjectSurface& surface,
             bool timed = false)
      : req_(req), opt_(opt), surface_(surface), timed_(timed) {
    for (int f = 0; f < req.fingers; ++f) active_.push_back(f);
  }

  GraspResult run();
  double bullet_seconds() const { return sim_ ? sim_->step_seconds() : 0.0; }
  double health_seconds() const { return sim_ ? sim_->health_seconds() : 0.0; }

 private:
  // Thrown by step() when the state became non-finite: the trial ends at once.
  struct NonFiniteState {};

  void run_trial(GraspResult* result);
  // Probe 1 (all fingers close at once) and the wrist's re-centring probes; the first contacts
  // into `good` and result->contacts. False when a finger closed on nothing (no contact set).
  bool first_contacts(GraspResult* result, std::vector<Contact>* good);
  // The probe loop: one finger at a time steps along the surface while that lowers the residuals,
  // until mu0 < grasp.mu0_target, no finger proposes a step, or the probes run out.
  void refine(GraspResult* result, std::vector<Contact>* good);

  // --- motion primitives (each steps the simulation until done) ---
  void step() {
    sim_->step();
    if (sim_->health_issue().check == HealthCheck::kNonFinite) throw NonFiniteState{};
  }
  // A planned move ends when its trajectory does (the servo is then within a fraction of a mm).
  void wait_motion(int dof) {
    while (!sim_->motion_done(dof)) step();
  }
  // Step budget for closing from the current radius at `speed`, plus grasp.max_motion_s.
  int64_t close_limit(int f, double speed) const {
    return sim_->steps() +
           static_cast<int64_t>((sim_->finger_radius(f) / speed + opt_.max_motion_s) / sim_->dt());
  }
  bool touching(int f) const { return sim_->finger_touch(f, opt_.touch_distance_m).touching; }
  std::optional<Contact> read_contact(int f);
  void open_to(int f, double radius) {
    sim_->move_finger_radius(f, radius, opt_.retract_speed_mps, opt_.squeeze_force_n);
    wait_motion(HandSim::radial_dof(f));
  }
  void swing_to(int f, double azimuth_rad);
  std::optional<Contact> close_until_touch(int f, double expected_radius);
  std::optional<Contact> probe(int f, const Contact& from, double step);
  void close_all_first_probe(std::vector<std::optional<Contact>>* out);
  void recentre_on(const std::vector<std::optional<Contact>>& touched);
  void move_hand_to(const Eigen::Vector2d& target);
  std::optional<Eigen::Vector2d> squeeze_lift_hold(GraspResult* result, bool lift_test);
  HandSim::Load load_about_axis() const;
  void set_down();

  double min_radius() const { return opt_.fingertip_radius_m; }
  // A fingertip (the parked third one of a two-finger grasp too) sits on a neighbouring object
  // where the hand was lowered (deeper than the collision margin, so a graze does not count).
  bool lowered_onto_obstacle() const {
    for (int f = 0; f < 3; ++f) {
      if (sim_->fingertip_on_obstacle(f, opt_.collision_margin_m)) return true;
    }
    return false;
  }

  const GraspRequest& req_;
  const GraspOptions& opt_;
  const ObjectSurface& surface_;
  std::unique_ptr<HandSim> sim_;
  std::vector<int> active_;
  bool timed_ = false;
  double open_radius_ = 0;
  double start_z_ = 0;  // the arm's height when the lift began
  uint64_t readings_ = 0;
};

std::optional<Contact> Controller::read_contact(int f) {
  const RawTouch touch = sim_->finger_touch(f, opt_.touch_distance_m);
  if (!touch.touching) return std::nullopt;
  const Eigen::Isometry3d world_from_object = sim_->world_from_object();
  const Eigen::Isometry3d object_from_world = world_from_object.inverse();
  // A vertical fingertip on a vertical face touches along a line, and Bullet's manifold points
  // lie anywhere on it: the sensor reports the line's centre, at the fingertip centre's height.
  const Eigen::Vector3d tip = sim_->fingertip_centre_world(f);
  const Eigen::Vector3d point(touch.point_world.x(), touch.point_world.y(), tip.z());
  const SurfaceContact sc = surface_.touch(object_from_world * point, object_from_world * tip);
  Contact c;
  c.p = world_from_object * sc.position;
  c.n = -(world_from_object.linear() * sc.normal_out).normalized();
  // Tactile noise, one independent stream per reading.
  Rng rng(req_.seed, req_.trial, Purpose::kContactNoise, readings_++);
  const double a = deg_to_rad(opt_.contact_noise_deg) * rng.normal();
  const double ca = std::cos(a), sa = std::sin(a);
  c.n = Eigen::Vector3d(ca * c.n.x() - sa * c.n.y(), sa * c.n.x() + ca * c.n.y(), c.n.z());
  c.p.x() += opt_.contact_noise_m * rng.normal();
  c.p.y() += opt_.contact_noise_m * rng.normal();
  return c;
}

void Controller::swing_to(int f, double azimuth_rad) {
  const double speed = deg_to_rad(opt_.azimuth_speed_dps);
  for (int attempt = 0; attempt < 2; ++attempt) {
    sim_->move_finger_azimuth(f, azimuth_rad, speed);
    const int dof = HandSim::azimuth_dof(f);
    bool bumped = false;
    while (!sim_->motion_done(dof)) {
      step();
      if (attempt == 0 && touching(f)) {
        bumped = true;
        break;
      }
    }
    if (!bumped) return;
    // A guarded move: the fingertip met the object on its way round; stop, open fully, go on.
    sim_->move_finger_azimuth(f, sim_->finger_azimuth(f), speed);
    open_to(f, open_radius_);
  }
}

std::optional<Contact> Controller::close_until_touch(int f, double expected_radius) {
  const int64_t limit = close_limit(f, opt_.approach_speed_mps);
  bool slow = !(expected_radius > 0);
  sim_->close_finger(f, slow ? opt_.approach_speed_mps : opt_.close_speed_mps, opt_.probe_force_n);
  if (expected_radius <= 0) slow = true;
  while (sim_->steps() < limit) {
    if (touching(f)) break;
    if (sim_->finger_radius(f) <= min_radius()) break;
    if (!slow && sim_->finger_radius(f) <= expected_radius + opt_.approach_gap_m) {
      slow = true;
      sim_->close_finger(f, opt_.approach_speed_mps, opt_.probe_force_n);
    }
    step();
  }
  sim_->hold_finger(f, opt_.squeeze_force_n);
  return read_contact(f);
}

// One probe of finger f: open, move so that its fingertip meets the surface at from.p + step t
// if the surface is the flat face it touched at `from`, and close until touch.
std::optional<Contact> Controller::probe(int f, const Contact& from, double step_m) {
  const Eigen::Vector3d target = from.p + step_m * tangent_of(from);
  const Eigen::Vector3d tip_target = target - opt_.fingertip_radius_m * from.n;
  const Eigen::Vector3d in_palm = sim_->world_from_palm().inverse() * tip_target;
  const double azimuth = std::atan2(in_palm.y(), in_palm.x());
  const double expected = std::hypot(in_palm.x(), in_palm.y());
  const double retract =
      std::min(open_radius_, std::max(sim_->finger_radius(f), expected) + opt_.probe_retract_m);
  open_to(f, retract);
  swing_to(f, azimuth);
  return close_until_touch(f, expected);
}

void Controller::close_all_first_probe(std::vector<std::optional<Contact>>* out) {
  out->assign(active_.size(), std::nullopt);
  std::vector<bool> done(active_.size(), false);
  for (int f : active_) sim_->close_finger(f, opt_.close_speed_mps, opt_.probe_force_n);
  const int64_t limit = close_limit(active_.front(), opt_.close_speed_mps);
  size_t remaining = active_.size();
  while (remaining > 0 && sim_->steps() < limit) {
    step();
    for (size_t i = 0; i < active_.size(); ++i) {
      if (done[i]) continue;
      const int f = active_[i];
      if (touching(f) || sim_->finger_radius(f) <= min_radius()) {
        sim_->hold_finger(f, opt_.squeeze_force_n);
        (*out)[i] = read_contact(f);
        done[i] = true;
        --remaining;
      }
    }
  }
  for (size_t i = 0; i < active_.size(); ++i) {
    if (!done[i]) sim_->hold_finger(active_[i], opt_.squeeze_force_n);
  }
}

// The wrist step (docs/physics.md, "The wrist"): the hand's new centre is the mean of the touched
// contacts, each moved grasp.wrist_depth_m into the object along its normal. The fingers first
// open by the length of the move, so that the ring of fingertips, carried along, stays outside
// the disc the old opening cleared (the segmented region, when one was sensed).
void Controller::recentre_on(const std::vector<std::optional<Contact>>& touched) {
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  int count = 0;
  for (const std::optional<Contact>& c : touched) {
    if (!c) continue;
    target += (c->p + opt_.wrist_depth_m * c->n).head<2>();
    ++count;
  }
  move_hand_to(target / count);
}

// Moves the palm axis to `target` over the table. The fingers first open by the length of the
// move, so that the ring of fingertips, carried along, stays outside the disc the old opening
// cleared (the segmented region, when one was sensed).
void Controller::move_hand_to(const Eigen::Vector2d& target) {
  const double move_m = (target - sim_->arm_xy()).norm();
  open_radius_ = std::min(kHandReachM, open_radius_ + move_m);
  // Every finger, the parked third one of a two-finger grasp too: it is carried along as well.
  for (int f = 0; f < 3; ++f) {
    sim_->move_finger_radius(f, open_radius_, opt_.retract_speed_mps, opt_.squeeze_force_n);
  }
  for (int f = 0; f < 3; ++f) wait_motion(HandSim::radial_dof(f));
  sim_->move_arm_xy(target, move_m / opt_.retract_speed_mps);
  wait_motion(HandSim::arm_x_dof());
  wait_motion(HandSim::arm_y_dof());
}

// The fingertips' force sensors summed about the palm axis at fingertip height (world frame).
HandSim::Load Controller::load_about_axis() const {
  const Eigen::Vector2d axis = sim_->arm_xy();
  const Eigen::Vector3d about(axis.x(), axis.y(), sim_->fingertip_centre_world(active_[0]).z());
  HandSim::Load sum;
  for (int f : active_) {
    const HandSim::Load load = sim_->fingertip_load(f, about);
    sum.force += load.force;
    sum.moment += load.moment;
  }
  return sum;
}

// Lowers the object back onto the table and lets it go (the fingers open to the opening).
void Controller::set_down() {
  sim_->move_arm_z(start_z_, opt_.lift_s);
  wait_motion(HandSim::arm_z_dof());
  sim_->set_object_held(false);
  for (int f : active_) {
    sim_->move_finger_radius(f, open_radius_, opt_.retract_speed_mps, opt_.squeeze_force_n);
  }
  for (int f : active_) wait_motion(HandSim::radial_dof(f));
}

// Squeeze, lift and hold (docs/physics.md, "Squeeze, lift, hold"). With `lift_test`, the
// fingertips' forces are read once the hand has risen grasp.lift_test_m (docs/physics.md, "The
// lift test"): a centre of mass at least grasp.lift_tolerance_m off the palm axis stops the lift,
// the object is set down, and the offset returned. Otherwise (and always without the test) the
// lift and hold run to their end and set `stable`; reading the sensors changes nothing else.
std::optional<Eigen::Vector2d> Controller::squeeze_lift_hold(GraspResult* result, bool lift_test) {
  sim_->set_object_held(true);
  for (int f : active_)
    sim_->squeeze_finger(f, opt_.squeeze_force_n, opt_.squeeze_depth_m, opt_.squeeze_s / 2);
  const int64_t squeeze_steps = static_cast<int64_t>(std::ceil(opt_.squeeze_s / sim_->dt()));
  for (int64_t i = 0; i < squeeze_steps; ++i) step();
  const Eigen::Isometry3d hand_from_object0 =
      sim_->world_from_palm().inverse() * sim_->world_from_object();
  const Eigen::Vector3d com_world = sim_->world_from_object() * surface_.centre_of_mass();
  result->held_com_offset_xy = com_world.head<2>() - sim_->arm_xy();
  start_z_ = sim_->arm_z();
  sim_->move_arm_z(start_z_ + opt_.lift_m, opt_.lift_s);
  const int64_t steps = static_cast<int64_t>(std::ceil((opt_.lift_s + opt_.hold_s) / sim_->dt()));
  double max_dist = 0, max_angle = 0;
  auto track = [&] {
    const Eigen::Isometry3d hand_from_object =
        sim_->world_from_palm().inverse() * sim_->world_from_object();
    max_dist = std::max(max_dist,
                        (hand_from_object.translation() - hand_from_object0.translation()).norm());
    const Eigen::AngleAxisd rot(hand_from_object0.linear().transpose() * hand_from_object.linear());
    max_angle = std::max(max_angle, rad_to_deg(std::fabs(rot.angle())));
  };
  HandSim::Load summed;  // the lift test's readings
  int64_t read = 0;
  for (int64_t i = 0; i < steps; ++i) {
    step();
    track();
    if (!lift_test || sim_->arm_z() - start_z_ < opt_.lift_test_m) continue;
    const HandSim::Load load = load_about_axis();
    summed.force += load.force;
    summed.moment += load.moment;
    if (++read < kLoadWindowSteps) continue;
    lift_test = false;
    result->lift_offset_xy = load_offset(summed, read);
    if (result->lift_offset_xy && result->lift_offset_xy->norm() >= opt_.lift_tolerance_m) {
      set_down();
      return result->lift_offset_xy;
    }
  }
  result->object_displacement_m = max_dist;
  result->object_rotation_deg = max_angle;
  result->stable = max_dist <= opt_.stable_dist_m && max_angle <= opt_.stable_angle_deg;
  return std::nullopt;
}

GraspResult Controller::run() {
  GraspResult result;
  result.hold_tested = opt_.hold_test;
  result.initial_orientation_deg = wrap_deg(req_.initial_orientation_deg);
  result.final_orientation_deg = result.initial_orientation_deg;
  result.final_hand_xy = req_.hand_center_xy;
  HandSimSetup setup;
  setup.world = {req_.object.get(), &surface_, req_.object_pose, {}};
  for (const GraspObstacle& o : req_.obstacles) {
    setup.world.obstacles.push_back({o.object.get(), o.surface.get(), o.pose});
  }
  // Lowering the hand: with a fingertip on a neighbouring object it turns and tries again,
  // alternating sides, up to half the hand's symmetry period (docs/physics.md, "Grasping in
  // clutter"). Without neighbours the first lowering always reaches the table.
  const double period_deg = req_.fingers == 2 ? 180.0 : 120.0;
  double start_deg = req_.initial_orientation_deg;
  for (int k = 0;; ++k) {
    const int step = (k + 1) / 2;  // 0, 1, 1, 2, 2, ...: the turn's size in steps
    const double turn =
        opt_.descent_turn_deg * static_cast<double>(step) * (k % 2 == 1 ? 1.0 : -1.0);
    if (std::fabs(turn) > period_deg / 2 + 1e-9) {
      result.start_blocked = true;
      break;
    }
    start_deg = req_.initial_orientation_deg + turn;
    setup.hand = hand_start(req_.hand_center_xy, start_deg, req_.fingers, req_.open_radius_m, opt_,
                            req_.start_azimuths_deg);
    sim_ = std::make_unique<HandSim>(setup, opt_);
    if (!lowered_onto_obstacle()) break;
    ++result.blocked_descents;
  }
  open_radius_ = setup.hand.open_radius_m;
  if (timed_) sim_->enable_step_timer();
  if (req_.fault) sim_->set_fault(*req_.fault);
  if (result.start_blocked) {
    result.probes = result.blocked_descents;
    result.sim_steps = 0;
    result.stable = false;
    return result;
  }
  try {
    run_trial(&result);
  } catch (const NonFiniteState&) {
    // Stopped early: nothing computed from a non-finite state is kept.
  }
  result.probes += result.blocked_descents;
  result.sim_steps = sim_->steps();
  result.final_hand_xy = sim_->arm_xy();
  result.health_peaks = sim_->health_peaks();
  const HealthIssue& issue = sim_->health_issue();
  if (issue.check != HealthCheck::kNone) {
    // Never scored as a normal grasp.
    result.health_check = issue.check;
    result.health_step = sim_->health_step();
    result.health_warning = describe_health_issue(issue, sim_->health_step());
    result.stable = false;
    result.mu0.reset();
  }
  return result;
}

bool Controller::first_contacts(GraspResult* out, std::vector<Contact>* good) {
  GraspResult& result = *out;
  std::vector<std::optional<Contact>> first;
  close_all_first_probe(&first);
  ++result.probes;
  // The wrist: a finger closed on nothing while another touched.
  auto touched = [&first] {
    return std::count_if(first.begin(), first.end(),
                         [](const std::optional<Contact>& c) { return c.has_value(); });
  };
  while (result.wrist_moves < opt_.wrist_moves && touched() > 0 &&
         touched() < static_cast<std::ptrdiff_t>(first.size()) && result.probes < opt_.max_probes) {
    recentre_on(first);
    close_all_first_probe(&first);
    ++result.probes;
    ++result.wrist_moves;
  }
  result.contacts.clear();
  result.converged = false;
  result.mu0.reset();
  good->clear();
  bool complete = true;
  for (size_t i = 0; i < first.size(); ++i) {
    if (first[i]) {
      good->push_back(*first[i]);
      result.contacts.push_back({active_[i], first[i]->p, first[i]->n});
    } else {
      complete = false;
    }
  }
  return complete;
}

void Controller::refine(GraspResult* out, std::vector<Contact>* contacts) {
  GraspResult& result = *out;
  std::vector<Contact>& good = *contacts;
  const size_t n = good.size();
  std::vector<bool> sitting_out(n, false);
  size_t next = 0;
  auto mu0_now = mu0_of(good);
  while (true) {
    if (mu0_now && *mu0_now < opt_.mu0_target) {
      result.converged = true;
      return;
    }
    // The next finger in turn that proposes a step of at least the minimum.
    int chosen = -1;
    double step_m = 0;
    for (size_t k = 0; k < n; ++k) {
      const size_t j = (next + k) % n;
      if (sitting_out[j]) continue;
      const double s = proposed_step(good, j, opt_.max_step_m);
      if (std::fabs(s) >= opt_.min_step_m) {
        chosen = static_cast<int>(j);
        step_m = s;
        break;
      }
    }
    if (chosen < 0) return;  // no finger proposes a step, or every finger sits out
    const size_t j = static_cast<size_t>(chosen);
    const int finger = active_[j];
    const double rho0 = force_residual(good);
    const double m0 = moment_residual(good).norm();
    bool accepted = false;
    while (true) {
      if (result.probes >= opt_.max_probes) {
        result.hit_probe_limit = true;
        return;
      }
      const std::optional<Contact> c = probe(finger, good[j], step_m);
      ++result.probes;
      if (c) {
        std::vector<Contact> trial = good;
        trial[j] = *c;
        const double rho1 = force_residual(trial);
        const double m1 = moment_residual(trial).norm();
        const bool better =
            rho1 < rho0 - opt_.force_tol ||
            (std::fabs(rho1 - rho0) <= opt_.force_tol && m1 <= m0 - opt_.min_step_m / 2);
        if (better) {
          good = trial;
          accepted = true;
          break;
        }
      }
      step_m /= 2;
      if (std::fabs(step_m) < opt_.min_step_m) {
        // Back to the last good contact, and sit out until another finger succeeds.
        if (result.probes >= opt_.max_probes) {
          result.hit_probe_limit = true;
          return;
        }
        const std::optional<Contact> back = probe(finger, good[j], 0.0);
        ++result.probes;
        if (back) good[j] = *back;
        sitting_out[j] = true;
        break;
      }
    }
    if (accepted) std::fill(sitting_out.begin(), sitting_out.end(), false);
    next = (j + 1) % n;
    mu0_now = mu0_of(good);
  }
}

void Controller::run_trial(GraspResult* out) {
  GraspResult& result = *out;
  const Eigen::Vector3d object_start = sim_->world_from_object().translation();
  // One grasp, and another from the new position after each move of the lift test.
  for (;;) {
    std::vector<Contact> good;
    if (!first_contacts(&result, &good)) return;  // nothing between the fingers: no lift
    refine(&result, &good);
    result.contacts.clear();
    for (size_t i = 0; i < good.size(); ++i) {
      result.contacts.push_back({active_[i], good[i].p, good[i].n});
    }
    result.mu0 = mu0_of(good);
    const double theta_hand_deg = hand_orientation_deg(result.contacts, req_.fingers);
    if (std::isfinite(theta_hand_deg)) result.final_orientation_deg = theta_hand_deg;
    Eigen::Vector3d moved = sim_->world_from_object().translation() - object_start;
    moved.z() = 0;
    result.probe_disturbance_m = moved.norm();
    if (result.hit_probe_limit || !opt_.hold_test) return;
    // The lift test may move the hand while moves are left and a probe is left for the new close.
    const bool lift_test = result.lift_moves < opt_.lift_tests && result.probes < opt_.max_probes;
    const std::optional<Eigen::Vector2d> offset = squeeze_lift_hold(&result, lift_test);
    if (!offset) return;
    ++result.lift_moves;
    move_hand_to(sim_->arm_xy() + *offset);
  }
}

}  // namespace

namespace {
void check_request(const GraspRequest& request, const GraspOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  if (!request.object) throw std::invalid_argument("run_grasp: no object");
  if (request.fingers != 2 && request.fingers != 3) {
    throw std::invalid_argument("run_grasp: fingers must be 2 or 3");
  }
  if (!std::isfinite(request.initial_orientation_deg) || !request.hand_center_xy.allFinite()) {
    throw std::invalid_argument("run_grasp: non-finite orientation or hand centre");
  }
  if (request.open_radius_m && !(*request.open_radius_m > options.fingertip_radius_m &&
                                 *request.open_radius_m <= kHandReachM)) {
    throw std::invalid_argument(
        "run_grasp: the opening must exceed the fingertip radius and be within the hand's reach");
  }
  if (request.surface && !request.surface->built_from(*request.object)) {
    throw std::invalid_argument("run_grasp: the surface was built from another object");
  }
  for (const GraspObstacle& o : request.obstacles) {
    if (!o.object || !o.surface || !o.surface->built_from(*o.object)) {
      throw std::invalid_argument("run_grasp: an obstacle needs its object and its surface");
    }
  }
  std::string why;
  if (!request.start_azimuths_deg.empty() &&
      !start_azimuths_valid(request.start_azimuths_deg, request.fingers,
                            request.open_radius_m.value_or(options.open_radius_m), options, &why)) {
    throw std::invalid_argument("run_grasp: " + why);
  }
}

// The request's surface, or one built for this call.
std::shared_ptr<const ObjectSurface> surface_for(const GraspRequest& request) {
  if (request.surface) return request.surface;
  return build_object_surface(*request.object);
}
}  // namespace

bool start_azimuths_valid(const std::vector<double>& azimuths_deg, int fingers,
                          double open_radius_m, const GraspOptions& options, std::string* why) {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (static_cast<int>(azimuths_deg.size()) != fingers) {
    return fail("needs " + std::to_string(fingers) + " finger azimuths (thumb first), got " +
                std::to_string(azimuths_deg.size()));
  }
  for (const double a : azimuths_deg) {
    if (!std::isfinite(a)) return fail("finger azimuths must be finite");
  }
  // Fingertip capsules of radius r on the opening circle of radius R touch when their centres are
  // 2 r apart: a separation of 2 asin(r / R).
  const double min_sep_deg =
      rad_to_deg(2 * std::asin(std::min(1.0, options.fingertip_radius_m / open_radius_m)));
  for (size_t i = 0; i < azimuths_deg.size(); ++i) {
    for (size_t j = i + 1; j < azimuths_deg.size(); ++j) {
      const double sep = dist_deg(azimuths_deg[i], azimuths_deg[j]);
      if (sep < min_sep_deg) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "fingers %zu and %zu start %.3g deg apart: their fingertips overlap at the "
                      "opening (at least %.3g deg)",
                      i, j, sep, min_sep_deg);
        return fail(buf);
      }
    }
  }
  return true;
}

GraspResult run_grasp(const GraspRequest& request, const GraspOptions& options) {
  check_request(request, options);
  const std::shared_ptr<const ObjectSurface> surface = surface_for(request);
  Controller controller(request, options, *surface);
  return controller.run();
}

GraspResult run_grasp_profiled(const GraspRequest& request, const GraspOptions& options,
                               double* bullet_seconds, double* health_seconds) {
  check_request(request, options);
  const std::shared_ptr<const ObjectSurface> surface = surface_for(request);
  Controller controller(request, options, *surface, true);
  GraspResult result = controller.run();
  if (bullet_seconds) *bullet_seconds = controller.bullet_seconds();
  if (health_seconds) *health_seconds = controller.health_seconds();
  return result;
}

double hand_orientation_deg(const std::vector<FingerContact>& contacts, int fingers) {
  const FingerContact* by_finger[3] = {nullptr, nullptr, nullptr};
  for (const auto& c : contacts) {
    if (c.finger >= 0 && c.finger < 3) by_finger[c.finger] = &c;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (fingers != 2 && fingers != 3) return nan;
  for (int f = 0; f < fingers; ++f) {
    if (!by_finger[f]) return nan;
  }
  Eigen::Vector2d from;
  if (fingers == 2) {
    from = by_finger[1]->position.head<2>();
  } else {
    from = (by_finger[0]->position.head<2>() + by_finger[1]->position.head<2>() +
            by_finger[2]->position.head<2>()) /
           3.0;
  }
  const Eigen::Vector2d d = by_finger[0]->position.head<2>() - from;
  if (d.norm() < 1e-12) return nan;
  return wrap_deg(rad_to_deg(std::atan2(d.y(), d.x())));
}

}  // namespace graspcue::physics
