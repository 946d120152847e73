#pragma once
// Stage 3 of a trial, recommend: what the grasp starts from. Today the hand orientation theta_H
// and the finger count; the Decision is where further degrees of freedom of a recommended grasp
// configuration belong.
#include <cstdint>
#include <map>

#include "app/trial/observe.h"
#include "app/trial/perceive.h"
#include "learning/learner.h"

namespace graspcue::trial {

struct Decision {
  int fingers = 2;
  double start_deg = 0;                     // theta_H the grasp starts from, [0, 360)
  learning::Recommendation recommendation;  // has_value false: nothing fired, start is random
  // learning.recommend = "configuration" and the recommendation has one: the grasp starts from
  // its hand position and finger azimuths too (act.h).
  bool start_from_configuration = false;
};

// The start when nothing is recommended (and of every native grasp): uniform on the circle from
// Rng(seed, scene, kNativeStart, fingers).
double random_start_deg(const TrialScene& scene, int fingers);

// One finger model's recommendation on its responses (located on the table through `obs`'s
// camera), or the random start.
Decision recommend(const learning::FingerModel& model, const ModelResponses& responses,
                   const Observation& obs, const TrialScene& scene);

// The finger choice (learner.choose on both models' responses) and its recommendation; when
// neither model recommends anything, `fallback_fingers` with a random start.
Decision choose_and_recommend(const learning::Learner& learner,
                              const std::map<int, ModelResponses>& responses, int fallback_fingers,
                              const Observation& obs, const TrialScene& scene);

}  // namespace graspcue::trial
