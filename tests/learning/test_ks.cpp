// KSD thresholds: hand-worked cases, ties, empty classes, and equality with a brute-force
// evaluation of scipy's ks_2samp statistic (ECDFs counting values <= t over the pooled sample).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "learning/ks.h"

namespace graspcue::learning {
namespace {

// Brute force straight from the definition, in doubles.
struct Brute {
  double distance = 0;
  double threshold = 0;
  bool has = false;
};
Brute brute(const std::vector<double>& s, const std::vector<bool>& c, bool one_sided) {
  double nc = 0, nf = 0;
  for (bool b : c) (b ? nc : nf) += 1;
  Brute out;
  if (nc == 0 || nf == 0) return out;
  std::vector<double> d(s.size());
  for (size_t a = 0; a < s.size(); ++a) {
    double fc = 0, ff = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] <= s[a]) (c[i] ? fc : ff) += 1;
    }
    d[a] = one_sided ? ff / nf - fc / nc : std::fabs(fc / nc - ff / nf);
    out.distance = std::max(out.distance, d[a]);
  }
  if (out.distance <= 0) return out;
  out.has = true;
  out.threshold = HUGE_VAL;
  for (size_t a = 0; a < s.size(); ++a) {
    if (d[a] >= out.distance - 1e-12) out.threshold = std::min(out.threshold, s[a]);
  }
  return out;
}

TEST(Ks, HandWorked) {
  // Perfectly separated: correct {0.6, 0.7, 0.8}, false {0.1, 0.2, 0.3}: D = 1 at t = 0.3.
  KsThreshold k =
      ks_threshold({0.6, 0.1, 0.7, 0.2, 0.8, 0.3}, {true, false, true, false, true, false});
  EXPECT_TRUE(k.has_threshold);
  EXPECT_DOUBLE_EQ(k.distance, 1.0);
  EXPECT_DOUBLE_EQ(k.threshold, 0.3);
  EXPECT_EQ(k.n_correct, 3);
  EXPECT_EQ(k.n_false, 3);
  EXPECT_TRUE(k.correct_above);
  // correct {0.5, 0.9}, false {0.2, 0.5, 0.6}. At t = 0.2: |0 - 1/3| = 1/3; t = 0.5: |1/2 - 2/3| =
  // 1/6; t = 0.6: |1/2 - 1| = 1/2; t = 0.9: 0. D = 1/2 at t = 0.6 (the tie at 0.5 counts both).
  k = ks_threshold({0.5, 0.9, 0.2, 0.5, 0.6}, {true, true, false, false, false});
  EXPECT_DOUBLE_EQ(k.distance, 0.5);
  EXPECT_DOUBLE_EQ(k.threshold, 0.6);
  // Two values attain the maximum: correct {0.3, 0.7}, false {0.5, 0.9}: |F_c - F_f| is 1/2 at
  // t = 0.3 and at t = 0.7; the smallest wins.
  k = ks_threshold({0.3, 0.7, 0.5, 0.9}, {true, true, false, false});
  EXPECT_DOUBLE_EQ(k.distance, 0.5);
  EXPECT_DOUBLE_EQ(k.threshold, 0.3);
  // One-sided, same data: F_false - F_correct is -1/2, 0, -1/2, 0 at t = 0.3, 0.5, 0.7, 0.9. It is
  // never positive, so no threshold makes stronger responses more often correct.
  k = ks_threshold_upper({0.3, 0.7, 0.5, 0.9}, {true, true, false, false});
  EXPECT_FALSE(k.has_threshold);
  EXPECT_DOUBLE_EQ(k.distance, 0.0);
  // Correct responses stronger: both versions agree.
  k = ks_threshold_upper({0.6, 0.1, 0.7, 0.2, 0.8, 0.3}, {true, false, true, false, true, false});
  EXPECT_DOUBLE_EQ(k.distance, 1.0);
  EXPECT_DOUBLE_EQ(k.threshold, 0.3);
  // Correct responses weaker: the two-sided statistic is 1, the one-sided one 0.
  EXPECT_DOUBLE_EQ(ks_threshold({0.1, 0.9}, {true, false}).distance, 1.0);
  EXPECT_FALSE(ks_threshold({0.1, 0.9}, {true, false}).correct_above);
  EXPECT_FALSE(ks_threshold_upper({0.1, 0.9}, {true, false}).has_threshold);
}

TEST(Ks, EmptyClassGivesNoThreshold) {
  KsThreshold k = ks_threshold({0.1, 0.5, 0.9}, {true, true, true});
  EXPECT_FALSE(k.has_threshold);
  EXPECT_EQ(k.distance, 0.0);
  EXPECT_EQ(k.n_correct, 3);
  EXPECT_EQ(k.n_false, 0);
  k = ks_threshold({}, {});
  EXPECT_FALSE(k.has_threshold);
  EXPECT_EQ(k.n_correct + k.n_false, 0);
  // Identical samples: D = 0, no threshold.
  k = ks_threshold({0.4, 0.4}, {true, false});
  EXPECT_FALSE(k.has_threshold);
  EXPECT_EQ(k.distance, 0.0);
}

TEST(Ks, EqualsBruteForceOnRandomDataWithTies) {
  Rng rng(11, 0, Purpose::kTest, 3);
  for (int rep = 0; rep < 300; ++rep) {
    const int n = 1 + static_cast<int>(rng.below(60));
    const int levels = 1 + static_cast<int>(rng.below(12));  // few levels: many ties
    const double pc = rng.uniform();
    std::vector<double> s(n);
    std::vector<bool> c(n);
    for (int i = 0; i < n; ++i) {
      c[i] = rng.uniform() < pc;
      const double shift = c[i] ? 0.2 * rng.uniform() : 0.0;
      s[i] = std::min(1.0, std::floor((rng.uniform() + shift) * levels) / levels);
    }
    for (bool one_sided : {false, true}) {
      const KsThreshold k = one_sided ? ks_threshold_upper(s, c) : ks_threshold(s, c);
      const Brute b = brute(s, c, one_sided);
      EXPECT_NEAR(k.distance, b.distance, 1e-12) << rep;
      EXPECT_EQ(k.has_threshold, b.has) << rep;
      if (b.has) {
        EXPECT_EQ(k.threshold, b.threshold) << rep;
      }
    }
  }
}

}  // namespace
}  // namespace graspcue::learning
