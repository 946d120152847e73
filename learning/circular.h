#pragma once
// Circular statistics for the learner: exponentially scaled modified Bessel functions, the von
// Mises log-density, the mean resultant length function A(kappa) = I1/I0 and its inverse, circular
// means and spreads. Everything here is pure, allocation-free and thread-safe.
//
// Accuracy: i0e / i1e are computed from the ascending power series for x <= 20 and from the
// Hankel asymptotic expansion (Abramowitz & Stegun 9.7.1) above, each summed until the next term is
// below 1e-17 of the sum. Both are accurate to a few ulp in double precision over [0, inf) (checked
// against std::cyl_bessel_i in tests/learning/test_learning_circular.cpp), and never overflow, so
// log f_vM is finite for any kappa.
#include <vector>

namespace graspcue::learning {

// exp(-x) I0(x) and exp(-x) I1(x) for x >= 0 (negative x: i0e is even, i1e odd).
double bessel_i0e(double x);
double bessel_i1e(double x);
// log I0(x) = x + log i0e(x), finite for every finite x.
double log_bessel_i0(double x);

// A(kappa) = I1(kappa) / I0(kappa), the mean resultant length of a von Mises(kappa); A(0) = 0,
// A -> 1 as kappa -> inf. Increasing in kappa.
double mean_resultant_length(double kappa);
// dA/dkappa = 1 - A/kappa - A^2 (1/2 at kappa = 0).
double mean_resultant_length_derivative(double kappa);
// The kappa with A(kappa) = r, for r in [0, 1): Best & Fisher (1981) start, then safeguarded Newton
// on [0, kappa_max]. Returns 0 for r <= 0 and kappa_max when A(kappa_max) <= r.
double inverse_mean_resultant_length(double r, double kappa_max);

// log of the von Mises density at angle theta (radians) with mean mu and concentration kappa, per
// radian: kappa (cos(theta - mu) - 1) - log(2 pi) - log i0e(kappa). Stable for any kappa >= 0.
double von_mises_log_density(double theta_rad, double mu_rad, double kappa);

// Summary of a set of angles taken modulo `period_deg` (360 for plain directions, 180 for axes,
// ...).
struct CircularSummary {
  int n = 0;
  double mean_deg = 0;          // in [0, period); 0 when n = 0 or the resultant is zero
  double resultant_length = 0;  // R in [0, 1] (on the circle scaled to the period)
  double spread_deg = 0;        // circular std deviation sqrt(-2 ln R), scaled; inf if R = 0
};
CircularSummary circular_summary(const std::vector<double>& angles_deg, double period_deg = 360.0);

// Signed difference a - b modulo period, in [-period/2, period/2) (the same as core's diff_deg,
// here so the learner's callers need only this header), and the unsigned distance in [0, period/2].
double circular_diff_deg(double a_deg, double b_deg, double period_deg = 360.0);
double circular_dist_deg(double a_deg, double b_deg, double period_deg = 360.0);

}  // namespace graspcue::learning
