#include "app/trial/score.h"

#include <stdexcept>

#include "core/angles.h"
#include "physics/object_surface.h"

namespace graspcue::trial {

physics::OracleHand oracle_hand(const TrialScene& scene, const Observation& obs, int fingers,
                                const physics::GraspOptions& grasp) {
  if (!scene.surface) throw std::invalid_argument("score: the scene has no object surface");
  physics::OracleHand hand;
  hand.center_xy = obs.hand_center_xy;
  hand.fingers = fingers;
  hand.fingertip_radius_m = grasp.fingertip_radius_m;
  hand.tip_height_m = grasp.tip_height_m;  // the set-up's configured height (physics/grasp.h)
  return hand;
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
  if (o.all_optimal || o.none) return s;
  s.error_deg = o.distance_deg(decision.start_deg);
  s.correct = *s.error_deg < error_threshold_deg;
  s.correction_deg = dist_deg(decision.start_deg, grasp.final_orientation_deg, 360.0);
  return s;
}

}  // namespace graspcue::trial
