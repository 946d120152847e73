#pragma once
// Helpers for the learning tests: a von Mises sampler (Best & Fisher 1979) on graspcue::Rng, and
// responses given in the order of a model's feature ids.
#include <cmath>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/learner.h"

namespace graspcue::learning::testing {

// One draw in degrees, in [0, 360).
inline double sample_von_mises_deg(Rng& rng, double mu_deg, double kappa) {
  if (kappa < 1e-6) return 360.0 * rng.uniform();
  const double a = 1.0 + std::sqrt(1.0 + 4.0 * kappa * kappa);
  const double b = (a - std::sqrt(2.0 * a)) / (2.0 * kappa);
  const double r = (1.0 + b * b) / (2.0 * b);
  double f = 0;
  for (;;) {
    const double u1 = rng.uniform(), u2 = rng.uniform();
    const double z = std::cos(kPi * u1);
    f = (1.0 + r * z) / (r + z);
    const double c = kappa * (r - f);
    if (c * (2.0 - c) - u2 > 0) break;
    if (u2 > 0 && std::log(c / u2) + 1.0 - c >= 0) break;
  }
  const double u3 = rng.uniform();
  const double theta = (u3 > 0.5 ? 1.0 : -1.0) * std::acos(std::fmax(-1.0, std::fmin(1.0, f)));
  return wrap_deg(mu_deg + rad_to_deg(theta));
}

// responses[i] as the response of the model's i-th feature (ascending ids). Surplus responses get
// ids no feature has, so that a wrong count reaches the learner's own check.
inline Responses by_id(const FingerModel& m, const std::vector<FeatureResponse>& responses) {
  const std::vector<int> ids = m.feature_ids();
  Responses out;
  for (size_t i = 0; i < responses.size(); ++i) {
    out[i < ids.size() ? ids[i] : -1 - static_cast<int>(i)] = responses[i];
  }
  return out;
}

}  // namespace graspcue::learning::testing
