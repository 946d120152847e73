#include "learning/circular.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace graspcue::learning {
namespace {

constexpr double kSeriesLimit = 20.0;  // below: power series; above: asymptotic expansion
constexpr double kRelTol = 1e-17;

// Ascending series: I_nu(x) = (x/2)^nu sum_k (x^2/4)^k / (k! (k+nu)!), nu in {0, 1}.
double series_scaled(int nu, double x) {
  const double q = 0.25 * x * x;
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; k < 500; ++k) {
    term *= q / (static_cast<double>(k) * static_cast<double>(k + nu));
    sum += term;
    if (term < kRelTol * sum) break;
  }
  if (nu == 1) sum *= 0.5 * x;
  return sum * std::exp(-x);
}

// Hankel expansion (A&S 9.7.1): e^-x I_nu(x) ~ (2 pi x)^-1/2 sum_k t_k,
// t_k = t_{k-1} * -(4 nu^2 - (2k-1)^2) / (8 k x). Summed until the terms are negligible or start
// to grow (the series is asymptotic); for x > 20 the smallest term is below 1e-17.
double asymptotic_scaled(int nu, double x) {
  const double mu = 4.0 * nu * nu;
  double term = 1.0;
  double sum = 1.0;
  double prev_abs = 1.0;
  for (int k = 1; k < 200; ++k) {
    const double odd = 2.0 * k - 1.0;
    const double next = term * (-(mu - odd * odd)) / (8.0 * k * x);
    if (std::fabs(next) > prev_abs) break;
    term = next;
    sum += term;
    prev_abs = std::fabs(term);
    if (prev_abs < kRelTol * std::fabs(sum)) break;
  }
  return sum / std::sqrt(2.0 * kPi * x);
}

}  // namespace

double bessel_i0e(double x) {
  const double ax = std::fabs(x);
  if (std::isnan(x)) return x;
  if (std::isinf(ax)) return 0.0;
  return ax <= kSeriesLimit ? series_scaled(0, ax) : asymptotic_scaled(0, ax);
}

double bessel_i1e(double x) {
  const double ax = std::fabs(x);
  if (std::isnan(x)) return x;
  if (std::isinf(ax)) return x > 0 ? 0.0 : -0.0;
  const double v = ax <= kSeriesLimit ? series_scaled(1, ax) : asymptotic_scaled(1, ax);
  return x < 0 ? -v : v;
}

double log_bessel_i0(double x) {
  const double ax = std::fabs(x);
  return ax + std::log(bessel_i0e(ax));
}

double mean_resultant_length(double kappa) {
  if (kappa <= 0) return 0.0;
  return bessel_i1e(kappa) / bessel_i0e(kappa);
}

double mean_resultant_length_derivative(double kappa) {
  if (kappa < 1e-8) return 0.5;
  const double a = mean_resultant_length(kappa);
  return 1.0 - a / kappa - a * a;
}

double inverse_mean_resultant_length(double r, double kappa_max) {
  if (!(r > 0)) return 0.0;
  if (mean_resultant_length(kappa_max) <= r) return kappa_max;
  // Best & Fisher (1981) approximation (Fisher 1993, eq. 4.40) as the starting point.
  double k;
  if (r < 0.53) {
    k = 2 * r + r * r * r + 5 * std::pow(r, 5) / 6;
  } else if (r < 0.85) {
    k = -0.4 + 1.39 * r + 0.43 / (1 - r);
  } else {
    k = 1 / (r * r * r - 4 * r * r + 3 * r);
  }
  double lo = 0.0, hi = kappa_max;
  k = std::clamp(k, lo, hi);
  for (int it = 0; it < 100; ++it) {
    const double f = mean_resultant_length(k) - r;
    if (f > 0) {
      hi = k;
    } else {
      lo = k;
    }
    const double d = mean_resultant_length_derivative(k);
    double next = d > 0 ? k - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (std::fabs(next - k) <= 1e-13 * std::max(1.0, k)) {
      k = next;
      break;
    }
    k = next;
  }
  return k;
}

double von_mises_log_density(double theta_rad, double mu_rad, double kappa) {
  return kappa * (std::cos(theta_rad - mu_rad) - 1.0) - std::log(2.0 * kPi) -
         std::log(bessel_i0e(kappa));
}

CircularSummary circular_summary(const std::vector<double>& angles_deg, double period_deg) {
  CircularSummary out;
  out.n = static_cast<int>(angles_deg.size());
  if (out.n == 0) return out;
  const double scale = 2.0 * kPi / period_deg;
  double c = 0, s = 0;
  for (double a : angles_deg) {
    c += std::cos(a * scale);
    s += std::sin(a * scale);
  }
  c /= out.n;
  s /= out.n;
  out.resultant_length = std::min(1.0, std::hypot(c, s));
  out.mean_deg = out.resultant_length > 0 ? wrap_deg(std::atan2(s, c) / scale, period_deg) : 0.0;
  out.spread_deg = out.resultant_length > 0
                       ? std::sqrt(std::max(0.0, -2.0 * std::log(out.resultant_length))) / scale
                       : HUGE_VAL;
  return out;
}

double circular_diff_deg(double a_deg, double b_deg, double period_deg) {
  return diff_deg(a_deg, b_deg, period_deg);
}

double circular_dist_deg(double a_deg, double b_deg, double period_deg) {
  return dist_deg(a_deg, b_deg, period_deg);
}

}  // namespace graspcue::learning
