#pragma once
// After a trial, score: how good the trial's prediction was (docs/evaluation.md). The orientation
// oracle (physics/oracle.h) finds, from the object's exact surface and true pose, the best hand
// orientations for the finger count used with the hand where servoing put it; the prediction's
// error is its distance to the nearest of them. Scoring runs after everything else of the trial:
// neither the learner nor the controller ever sees its result.
#include <optional>
#include <vector>

#include "app/trial/observe.h"
#include "app/trial/recommend.h"
#include "physics/grasp.h"
#include "physics/grasp_options.h"
#include "physics/oracle.h"

namespace graspcue::trial {

struct Score {
  // Distance (deg) from the start the trial predicted (the recommendation, or the random start
  // when nothing fired) to the nearest oracle optimum; correct = error_deg < t_e. All three are
  // empty when every orientation is optimal (all_optimal) or the hand closes on nothing.
  std::optional<double> error_deg;
  std::optional<bool> correct;
  // How far the controller turned the hand: start to final theta_H (deg, [0, 180]). Empty with
  // error_deg.
  std::optional<double> correction_deg;
  bool all_optimal = false;
  int optima = 0;         // number of best orientations (0 when all_optimal or none)
  double oracle_mu0 = 0;  // mu0 at the best orientations
  // The configuration oracle's finger placement (physics::best_finger_placement) with the hand
  // at the oracle's best position (physics::best_hand_xy), from the best orientation there that
  // lies nearest the recommended theta_h (the recommended theta_h itself when every orientation
  // is optimal): world azimuths, thumb first. Only for a grasp that started from the recommended
  // configuration (Decision::start_from_configuration), whose azimuths it scores; empty otherwise
  // or when the hand closes on nothing.
  std::vector<double> best_azimuths_deg;
};

// The hand as the oracle sees it: where servoing centred it, at the grasp set-up's fingertip
// height (grasp.tip_height_m).
physics::OracleHand oracle_hand(const TrialScene& scene, const Observation& obs, int fingers,
                                const physics::GraspOptions& grasp);

// The configuration oracle's placement described at Score::best_azimuths_deg, from the best
// orientation nearest `near_deg`.
std::vector<double> best_placement(const TrialScene& scene, int fingers, double near_deg,
                                   const physics::GraspOptions& grasp,
                                   const physics::OracleOptions& oracle = {});

Score score_prediction(const TrialScene& scene, const Observation& obs, const Decision& decision,
                       const physics::GraspResult& grasp, const physics::GraspOptions& options,
                       double error_threshold_deg, const physics::OracleOptions& oracle = {});

}  // namespace graspcue::trial
