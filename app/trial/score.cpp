#include "app/trial/score.h"

#include <stdexcept>

#include "core/angles.h"
#include "physics/object_surface.h"

namespace graspcue::trial {

namespace {

// The hand as the oracle sees it, centred at `center_xy`.
physics::OracleHand hand_at(const TrialScene& scene, const Eigen::Vector2d& center_xy, int fingers,
                            const physics::GraspOptions& grasp) {
  if (!scene.surface) throw std::invalid_argument("score: the scene has no object surface");
  physics::OracleHand hand;
  hand.center_xy = center_xy;
  hand.fingers = fingers;
  hand.fingertip_radius_m = grasp.fingertip_radius_m;
  hand.tip_height_m = grasp.tip_height_m;  // the set-up's configured height (physics/grasp.h)
  return hand;
}

}  // namespace

physics::OracleHand oracle_hand(const TrialScene& scene, const Observation& obs, int fingers,
                                const physics::GraspOptions& grasp) {
  return hand_at(scene, obs.hand_center_xy, fingers, grasp);
}

std::vector<double> best_placement(const TrialScene& scene, int fingers, double near_deg,
                                   const physics::GraspOptions& grasp,
                                   const physics::OracleOptions& oracle) {
  if (!scene.surface) throw std::invalid_argument("score: the scene has no object surface");
  const physics::OracleHand hand =
      hand_at(scene, physics::best_hand_xy(*scene.surface, scene.pose), fingers, grasp);
  const physics::OrientationOracle o =
      physics::orientation_oracle(*scene.surface, scene.pose, hand, oracle);
  if (o.none) return {};
  // Every orientation optimal: the recommended one is as good as any.
  const double start = o.nearest_optimum_deg(near_deg).value_or(near_deg);
  const std::optional<physics::FingerPlacement> p =
      physics::best_finger_placement(*scene.surface, scene.pose, hand, start);
  return p ? p->azimuths_deg : std::vector<double>{};
}

Score score_prediction(const TrialScene& scene, const Observation& obs, const Decision& decision,
                       const physics::GraspResult& grasp, const physics::GraspOptions& options,
                       double error_threshold_deg, const physics::OracleOptions& oracle) {
  const physics::OrientationOracle o = physics::orientation_oracle(
      *scene.surface, scene.pose, oracle_hand(scene, obs, decision.fingers, options), oracle);
  Score s;
  s.all_optimal = o.all_optimal;
  s.optima = static_cast<int>(o.optima_deg.size());
  s.oracle_mu0 = o.mu0_min;
  if (decision.start_from_configuration) {
    s.best_azimuths_deg = best_placement(scene, decision.fingers,
                                         decision.recommendation.theta_hand_deg, options, oracle);
  }
  if (o.all_optimal || o.none) return s;
  s.error_deg = o.distance_deg(decision.start_deg);
  s.correct = *s.error_deg < error_threshold_deg;
  s.correction_deg = dist_deg(decision.start_deg, grasp.final_orientation_deg, 360.0);
  return s;
}

}  // namespace graspcue::trial
