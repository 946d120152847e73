// von Mises mixtures: the analytic gradient against finite differences, recovery of mixtures
// sampled from known parameters (K, means, log-likelihood vs the true parameters), ICL, and the
// degenerate samples (1 or 2 points, all points equal, data straddling 0/360).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/circular.h"
#include "learning/mixture.h"
#include "test_util.h"

namespace graspcue::learning {
namespace {

using testing::sample_von_mises_deg;

struct TrueMixture {
  std::vector<double> mu_deg, kappa, p;
};

std::vector<double> sample(const TrueMixture& m, int n, uint64_t seed) {
  Rng rng(seed, 0, Purpose::kTest, 7);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    double u = rng.uniform();
    size_t k = 0;
    while (k + 1 < m.p.size() && u >= m.p[k]) u -= m.p[k++];
    out.push_back(sample_von_mises_deg(rng, m.mu_deg[k], m.kappa[k]));
  }
  return out;
}

TEST(MixtureGradient, MatchesFiniteDifferences) {
  Rng rng(3, 0, Purpose::kTest, 1);
  for (int k = 1; k <= 4; ++k) {
    for (int rep = 0; rep < 5; ++rep) {
      std::vector<double> rad;
      for (int i = 0; i < 60; ++i) rad.push_back(rng.uniform(-kPi, 3 * kPi));
      std::vector<double> x(3 * k - 1);
      for (int j = 0; j < k; ++j) {
        x[j] = rng.uniform(-4, 4);                 // mu
        x[k + j] = rng.uniform(-2, std::log(80));  // eta = log kappa
      }
      for (int j = 0; j + 1 < k; ++j) x[2 * k + j] = rng.uniform(-2, 2);  // logits
      std::vector<double> g(x.size());
      mixture_loglik_params(rad, k, x.data(), g.data());
      for (size_t d = 0; d < x.size(); ++d) {
        const double h = 1e-6;
        std::vector<double> xp = x, xm = x;
        xp[d] += h;
        xm[d] -= h;
        const double fd = (mixture_loglik_params(rad, k, xp.data(), nullptr) -
                           mixture_loglik_params(rad, k, xm.data(), nullptr)) /
                          (2 * h);
        EXPECT_NEAR(g[d], fd, 1e-5 * std::max(1.0, std::fabs(fd)))
            << "k=" << k << " rep=" << rep << " param " << d;
      }
    }
  }
}

TEST(MixtureGradient, AgreesWithTheComponentForm) {
  // The parameterised log-likelihood equals Eq. 4 written out from the components.
  const std::vector<double> deg = {350, 5, 12, 100, 110, 200};
  const double x[] = {deg_to_rad(5.0), deg_to_rad(105.0), std::log(20.0), std::log(4.0), 0.3};
  const double p0 = std::exp(0.3) / (std::exp(0.3) + 1.0);
  const std::vector<VonMisesComponent> comps = {{5.0, 20.0, p0, 0}, {105.0, 4.0, 1 - p0, 0}};
  std::vector<double> rad;
  for (double d : deg) rad.push_back(deg_to_rad(d));
  double direct = 0;
  for (double d : deg) {
    direct +=
        std::log(p0 * std::exp(von_mises_log_density(deg_to_rad(d), deg_to_rad(5.0), 20)) +
                 (1 - p0) * std::exp(von_mises_log_density(deg_to_rad(d), deg_to_rad(105.0), 4)));
  }
  EXPECT_NEAR(mixture_loglik_params(rad, 2, x, nullptr), direct, 1e-10);
  EXPECT_NEAR(mixture_loglik(deg, comps), direct, 1e-10);
}

struct RecoveryCase {
  TrueMixture truth;
  int n;
};

class MixtureRecovery : public ::testing::TestWithParam<int> {};

TEST_P(MixtureRecovery, KnownParametersAreRecovered) {
  const std::vector<RecoveryCase> cases = {
      {{{355.0}, {20.0}, {1.0}}, 100},                   // K = 1 across 0
      {{{10.0, 190.0}, {30.0, 8.0}, {0.5, 0.5}}, 200},   // symmetric duplicates
      {{{330.0, 30.0}, {60.0, 40.0}, {0.6, 0.4}}, 150},  // two modes around 0
      {{{350.0, 100.0, 220.0}, {60.0, 25.0, 15.0}, {0.4, 0.3, 0.3}}, 300},
      {{{0.0, 120.0, 240.0}, {12.0, 12.0, 12.0}, {1 / 3.0, 1 / 3.0, 1 / 3.0}}, 300},
  };
  MixtureOptions opts;
  for (size_t c = 0; c < cases.size(); ++c) {
    const RecoveryCase& rc = cases[c];
    const std::vector<double> data = sample(rc.truth, rc.n, 100 + GetParam() * 31 + c);
    const MixtureFit fit = fit_mixture(data, opts);
    const size_t k = rc.truth.mu_deg.size();
    ASSERT_EQ(fit.k, static_cast<int>(k)) << "case " << c << " seed " << GetParam();
    // Means: each true mean has a fitted mean within 4 standard errors of the mean direction
    // (1 / sqrt(n_k kappa A(kappa)) rad), and at least 1 degree.
    for (size_t j = 0; j < k; ++j) {
      double best = 360;
      for (const auto& comp : fit.components) {
        best = std::min(best, dist_deg(comp.mu_deg, rc.truth.mu_deg[j]));
      }
      const double nk = rc.n * rc.truth.p[j];
      const double se = rad_to_deg(
          1.0 / std::sqrt(nk * rc.truth.kappa[j] * mean_resultant_length(rc.truth.kappa[j])));
      EXPECT_LT(best, std::max(1.0, 4 * se)) << "case " << c << " component " << j;
    }
    // Maximum likelihood: at least the likelihood of the parameters that generated the data.
    std::vector<VonMisesComponent> truth;
    for (size_t j = 0; j < k; ++j) {
      truth.push_back({rc.truth.mu_deg[j], rc.truth.kappa[j], rc.truth.p[j], 0});
    }
    EXPECT_GE(fit.loglik, mixture_loglik(data, truth) - 1e-9) << "case " << c;
    // ICL bookkeeping: the chosen K has the largest ICL of the candidates, and each candidate's
    // ICL is below its log-likelihood (entropy and penalty terms are both <= 0).
    for (const auto& cand : fit.candidates) {
      EXPECT_LE(cand.icl, fit.icl);
      EXPECT_LE(cand.icl, cand.loglik);
    }
    double psum = 0;
    for (const auto& comp : fit.components) {
      psum += comp.p;
      EXPECT_GE(comp.n_points, opts.min_points_per_component);
      EXPECT_LE(comp.kappa, opts.kappa_max);
    }
    EXPECT_NEAR(psum, 1.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, MixtureRecovery, ::testing::Values(0, 1, 2));

TEST(MixtureFit, IclMatchesItsDefinition) {
  const std::vector<double> data = sample({{40.0, 200.0}, {25.0, 25.0}, {0.5, 0.5}}, 120, 9);
  MixtureOptions opts;
  const MixtureFit fit = fit_mixture_fixed_k(data, 2, opts);
  ASSERT_EQ(fit.k, 2);
  // Recompute log L and sum_i log t_{i,z_i} from the returned components.
  double loglik = 0, entropy = 0;
  for (double d : data) {
    double terms[2], total = 0, best = 0;
    for (int j = 0; j < 2; ++j) {
      const auto& c = fit.components[j];
      terms[j] =
          c.p * std::exp(von_mises_log_density(deg_to_rad(d), deg_to_rad(c.mu_deg), c.kappa));
      total += terms[j];
      best = std::max(best, terms[j]);
    }
    loglik += std::log(total);
    entropy += std::log(best / total);
  }
  EXPECT_NEAR(fit.loglik, loglik, 1e-8);
  EXPECT_NEAR(fit.icl, loglik + entropy - 2.5 * std::log(120.0), 1e-8);
}

TEST(MixtureFit, UniformDataPrefersOneDiffuseComponent) {
  Rng rng(5, 0, Purpose::kTest, 2);
  std::vector<double> data;
  for (int i = 0; i < 200; ++i) data.push_back(360 * rng.uniform());
  const MixtureFit fit = fit_mixture(data, MixtureOptions{});
  EXPECT_EQ(fit.k, 1);
  EXPECT_LT(fit.components[0].kappa, 1.0);
}

TEST(MixtureFit, TinyAndDegenerateSamples) {
  MixtureOptions opts;
  EXPECT_EQ(fit_mixture({}, opts).k, 0);
  MixtureFit one = fit_mixture({123.0}, opts);
  ASSERT_EQ(one.k, 1);
  EXPECT_NEAR(one.components[0].mu_deg, 123.0, 1e-9);
  EXPECT_EQ(one.components[0].kappa, opts.kappa_max);
  EXPECT_EQ(one.components[0].n_points, 1);
  EXPECT_TRUE(std::isfinite(one.loglik));
  EXPECT_TRUE(std::isfinite(one.icl));
  MixtureFit two = fit_mixture({359.0, 1.0}, opts);
  ASSERT_EQ(two.k, 1);
  EXPECT_NEAR(dist_deg(two.components[0].mu_deg, 0.0), 0.0, 1e-9);
  // All points equal: one component at the cap, never a collapse into several.
  MixtureFit same = fit_mixture(std::vector<double>(50, 270.0), opts);
  ASSERT_EQ(same.k, 1);
  EXPECT_NEAR(same.components[0].mu_deg, 270.0, 1e-9);
  EXPECT_EQ(same.components[0].kappa, opts.kappa_max);
  EXPECT_EQ(same.candidates.size(), 1u);
  // Angles outside [0, 360) are the same angles.
  MixtureFit wrapped = fit_mixture({-10.0, 350.0, 710.0}, opts);
  EXPECT_NEAR(wrapped.components[0].mu_deg, 350.0, 1e-9);
  // Six points cannot support K = 3 with 3 points each, but may support K = 2.
  MixtureFit six = fit_mixture({0, 1, 2, 180, 181, 182}, opts);
  EXPECT_EQ(six.k, 2);
  for (const auto& c : six.candidates) EXPECT_LE(c.k, 2);
  EXPECT_EQ(fit_mixture_fixed_k({0, 1, 2, 180, 181}, 2, opts).k, 0);  // 2 points can't be a mode
}

TEST(MixtureFit, StraddlingDataGivesOneModeAtZero) {
  const std::vector<double> data = sample({{0.0}, {40.0}, {1.0}}, 150, 77);
  const MixtureFit fit = fit_mixture(data, MixtureOptions{});
  ASSERT_EQ(fit.k, 1);
  EXPECT_LT(dist_deg(fit.components[0].mu_deg, 0.0), 2.0);
  EXPECT_NEAR(fit.components[0].kappa, 40.0, 12.0);
}

TEST(MixtureFit, IsDeterministic) {
  const std::vector<double> data = sample({{20.0, 150.0}, {15.0, 30.0}, {0.3, 0.7}}, 200, 4);
  const MixtureFit a = fit_mixture(data, MixtureOptions{});
  const MixtureFit b = fit_mixture(data, MixtureOptions{});
  ASSERT_EQ(a.k, b.k);
  EXPECT_EQ(a.loglik, b.loglik);
  for (int j = 0; j < a.k; ++j) EXPECT_EQ(a.components[j].mu_deg, b.components[j].mu_deg);
}

// Known answers: two components of equal kappa at 0 and 180 degrees. Half way (90 degrees) their
// densities are equal, so the posteriors are the proportions; at 0 they are p_k e^(+-kappa)
// normalised. Sharp components (kappa 500, e^-1000 apart) give 1 and 0, not NaN.
TEST(ComponentPosteriors, MatchTheClosedFormAndStayFiniteForSharpComponents) {
  const std::vector<VonMisesComponent> two = {{0.0, 2.0, 0.25, 0}, {180.0, 2.0, 0.75, 0}};
  const std::vector<double> half = component_posteriors(deg_to_rad(90.0), two);
  ASSERT_EQ(half.size(), 2u);
  EXPECT_NEAR(half[0], 0.25, 1e-12);
  EXPECT_NEAR(half[1], 0.75, 1e-12);
  const std::vector<double> at0 = component_posteriors(0.0, two);
  const double a = 0.25 * std::exp(2.0), b = 0.75 * std::exp(-2.0);
  EXPECT_NEAR(at0[0], a / (a + b), 1e-12);
  EXPECT_NEAR(at0[1], b / (a + b), 1e-12);
  const std::vector<VonMisesComponent> sharp = {{0.0, 500.0, 0.25, 0}, {180.0, 500.0, 0.75, 0}};
  const std::vector<double> s = component_posteriors(0.0, sharp);
  EXPECT_NEAR(s[0], 1.0, 1e-12);
  EXPECT_GE(s[1], 0.0);
  EXPECT_LT(s[1], 1e-300);
  EXPECT_TRUE(component_posteriors(0.0, {}).empty());
}

}  // namespace
}  // namespace graspcue::learning
