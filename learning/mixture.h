#pragma once
// Maximum-likelihood mixtures of von Mises distributions (paper Eq. 3-4) with the number of
// components K chosen by the Integrated Completed Likelihood (Biernacki, Celeux & Govaert 2000).
//
// For a fixed K the 3K - 1 free parameters are mu_k, eta_k = log kappa_k and the softmax logits a_k
// of p_k (a_K = 0 fixes the redundant one). Each restart seeds the centres k-means++-style on the
// circle (Rng keyed by (seed, K, Purpose::kMixtureInit, restart)) and runs a few EM iterations
// (the M-step solves A(kappa) = R with the Newton A^-1 and clamps kappa at kappa_max); the best
// valid EM solution is then polished with NLopt's LD_LBFGS on the analytic gradient with
// eta <= log(kappa_max), kept if better and still valid. A solution is valid only if every
// component keeps at least `min_points_per_component` points under the MAP assignment (the
// likelihood is unbounded when a component collapses on one point). K = 1 is solved in closed form
// (mu = the mean direction, kappa = A^-1(R) capped), which is its exact ML estimate, and is always
// a candidate, even for n = 1 or 2 points, so there is a fit whenever there is data.
//
// ICL(K) = log L + sum_i log t_{i, z_i} - (3K - 1)/2 ln n, with z_i the MAP component of point i
// and t the posteriors; the largest ICL wins (ties: the smaller K). mclust reports twice this
// value.
#include <cstdint>
#include <vector>

namespace graspcue::learning {

struct VonMisesComponent {
  double mu_deg = 0;  // mean direction in [0, 360)
  double kappa = 0;   // concentration, in [kappa_floor, kappa_max]
  double p = 1;       // mixing proportion
  int n_points = 0;   // points whose MAP component this is ("supported by n points")
};

struct MixtureCandidate {
  int k = 0;
  double loglik = 0;
  double icl = 0;
};

struct MixtureFit {
  int k = 0;                                  // 0 only when there was no data
  int n = 0;                                  // number of angles fitted
  std::vector<VonMisesComponent> components;  // sorted by mu_deg
  double loglik = 0;
  double icl = 0;
  std::vector<MixtureCandidate> candidates;  // every K that produced a valid fit, ascending
};

struct MixtureOptions {
  int kmax = 5;
  double kappa_max = 500;
  int min_points_per_component = 3;
  int restarts = 3;        // per K >= 2
  int em_iterations = 10;  // EM warm start, at most, per restart (LBFGS then converges)
  uint64_t seed = 1;
  // Stop trying larger K after this many consecutive K whose ICL is below the best so far
  // (0 = try every K up to kmax).
  int stop_after_worse = 0;
};

// Smallest kappa a component may take (the fit works with log kappa, which needs kappa > 0).
constexpr double kKappaFloor = 1e-4;

MixtureFit fit_mixture(const std::vector<double>& angles_deg, const MixtureOptions& options);
// One K only; the result has k = 0 when no valid fit exists (too few points, all points equal, or
// every restart left a component with too few points).
MixtureFit fit_mixture_fixed_k(const std::vector<double>& angles_deg, int k,
                               const MixtureOptions& options);

// Eq. 4 for given components (degrees in, natural log).
double mixture_loglik(const std::vector<double>& angles_deg,
                      const std::vector<VonMisesComponent>& components);

// The components' posteriors of one angle (radians), p_k f_k / sum_j p_j f_j, computed in logs so
// that sharp components do not underflow; one per component, summing to 1. Empty for no
// components.
std::vector<double> component_posteriors(double theta_rad,
                                         const std::vector<VonMisesComponent>& components);

// Eq. 4 in the optimiser's parameterisation x = [mu_1..mu_K (rad), eta_1..eta_K, a_1..a_{K-1}]
// (kappa = exp(eta), p = softmax(a_1..a_{K-1}, 0)), with its gradient in `grad` (size 3K - 1) when
// grad is not null. Exposed for the gradient test.
double mixture_loglik_params(const std::vector<double>& angles_rad, int k, const double* x,
                             double* grad);

}  // namespace graspcue::learning
