// Circular statistics: Bessel functions against std::cyl_bessel_i and known values, the von Mises
// density's normalisation, A and its inverse, circular summaries across 0/360.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/angles.h"
#include "learning/circular.h"

namespace graspcue::learning {
namespace {

TEST(Bessel, KnownValues) {
  // Abramowitz & Stegun Table 9.8 / DLMF: I0(1) = 1.266065877752008, I1(1) = 0.565159103992485.
  EXPECT_NEAR(bessel_i0e(1.0) * std::exp(1.0), 1.2660658777520082, 1e-15);
  EXPECT_NEAR(bessel_i1e(1.0) * std::exp(1.0), 0.5651591039924851, 1e-15);
  EXPECT_DOUBLE_EQ(bessel_i0e(0.0), 1.0);
  EXPECT_DOUBLE_EQ(bessel_i1e(0.0), 0.0);
  // Symmetries: i0e even, i1e odd.
  EXPECT_DOUBLE_EQ(bessel_i0e(-3.5), bessel_i0e(3.5));
  EXPECT_DOUBLE_EQ(bessel_i1e(-3.5), -bessel_i1e(3.5));
}

TEST(Bessel, MatchesStdCylBesselOverItsRange) {
  double worst0 = 0, worst1 = 0;
  for (double x = 0.001; x < 700; x *= 1.05) {
    const double ref0 = std::cyl_bessel_i(0.0, x) * std::exp(-x);
    const double ref1 = std::cyl_bessel_i(1.0, x) * std::exp(-x);
    worst0 = std::max(worst0, std::fabs(bessel_i0e(x) / ref0 - 1));
    worst1 = std::max(worst1, std::fabs(bessel_i1e(x) / ref1 - 1));
  }
  // Both sides near the switch point x = 20 are covered by the grid above; check it explicitly.
  for (double x : {19.999, 20.0, 20.001}) {
    const double ref0 = std::cyl_bessel_i(0.0, x) * std::exp(-x);
    EXPECT_NEAR(bessel_i0e(x) / ref0, 1.0, 1e-13) << x;
  }
  EXPECT_LT(worst0, 1e-13);
  EXPECT_LT(worst1, 1e-13);
}

TEST(Bessel, LargeArgumentsStayFiniteAndFollowTheAsymptote) {
  for (double x : {1e3, 1e4, 1e6, 1e9}) {
    const double lead = 1.0 / std::sqrt(2 * kPi * x);
    EXPECT_NEAR(bessel_i0e(x) / lead, 1.0 + 1.0 / (8 * x), 2.0 / (x * x)) << x;
    EXPECT_NEAR(bessel_i1e(x) / lead, 1.0 - 3.0 / (8 * x), 2.0 / (x * x)) << x;
    EXPECT_TRUE(std::isfinite(log_bessel_i0(x)));
  }
  // A naive log(I0(1000)) overflows; ours: 1000 + log(i0e(1000)).
  EXPECT_NEAR(
      log_bessel_i0(1000.0),
      1000.0 - 0.5 * std::log(2 * kPi * 1000.0) + std::log1p(1.0 / 8000.0 + 9.0 / (128.0 * 1e6)),
      1e-9);
}

TEST(VonMises, DensityIntegratesToOne) {
  for (double kappa : {0.0, 0.01, 1.0, 8.0, 60.0, 500.0, 5000.0}) {
    // Midpoint rule on a grid fine enough for the narrowest density (kappa 5000: sd ~ 0.8 deg).
    const int m = 200000;
    double sum = 0;
    for (int i = 0; i < m; ++i) {
      const double th = (i + 0.5) * 2 * kPi / m;
      sum += std::exp(von_mises_log_density(th, 1.0, kappa));
    }
    EXPECT_NEAR(sum * 2 * kPi / m, 1.0, 1e-9) << kappa;
  }
}

TEST(MeanResultantLength, DerivativeAndInverse) {
  for (double k : {0.001, 0.3, 1.0, 5.0, 19.0, 21.0, 80.0, 400.0}) {
    const double h = 1e-5 * std::max(1.0, k);
    const double fd = (mean_resultant_length(k + h) - mean_resultant_length(k - h)) / (2 * h);
    EXPECT_NEAR(mean_resultant_length_derivative(k), fd, 1e-7 * std::max(1.0, fd)) << k;
    const double r = mean_resultant_length(k);
    EXPECT_NEAR(inverse_mean_resultant_length(r, 500.0), k, 1e-8 * std::max(1.0, k)) << k;
  }
  EXPECT_EQ(inverse_mean_resultant_length(0.0, 500.0), 0.0);
  EXPECT_EQ(inverse_mean_resultant_length(1.0, 500.0), 500.0);
  EXPECT_EQ(inverse_mean_resultant_length(0.9999999, 500.0), 500.0);  // beyond the cap
  // Small-kappa limit A(k) ~ k/2.
  EXPECT_NEAR(mean_resultant_length(1e-4), 0.5e-4, 1e-12);
}

TEST(CircularSummary, StraddlesZeroAndHonoursThePeriod) {
  CircularSummary s = circular_summary({350.0, 10.0, 355.0, 5.0});
  EXPECT_NEAR(dist_deg(s.mean_deg, 0.0), 0.0, 1e-9);
  EXPECT_GT(s.resultant_length, 0.98);
  // Axial data: 10 and 190 are the same axis modulo 180.
  s = circular_summary({10.0, 190.0, 12.0, 188.0}, 180.0);
  EXPECT_NEAR(s.mean_deg, 10.0, 1e-9);
  EXPECT_NEAR(s.resultant_length, (1.0 + std::cos(deg_to_rad(4.0))) / 2.0, 1e-12);
  // Spread: sqrt(-2 ln R) in degrees.
  EXPECT_NEAR(s.spread_deg, rad_to_deg(std::sqrt(-2 * std::log(s.resultant_length))) / 2.0, 1e-12);
  s = circular_summary({0.0, 180.0});
  EXPECT_NEAR(s.resultant_length, 0.0, 1e-12);
  EXPECT_EQ(circular_summary({}).n, 0);
  EXPECT_NEAR(circular_diff_deg(10, 350), 20.0, 1e-12);
  EXPECT_NEAR(circular_diff_deg(10, 350, 180), 20.0, 1e-12);
  EXPECT_NEAR(circular_dist_deg(10, 100, 90), 0.0, 1e-12);
}

}  // namespace
}  // namespace graspcue::learning
