#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <thread>
#include <vector>

#include "core/rng.h"

namespace graspcue {
namespace {

TEST(Rng, SameKeySameSequence) {
  Rng a(7, 3, Purpose::kScene), b(7, 3, Purpose::kScene);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, EachCoordinateChangesTheStream) {
  const uint64_t base = stream_key(7, 3, Purpose::kScene, 0);
  EXPECT_NE(base, stream_key(8, 3, Purpose::kScene, 0));
  EXPECT_NE(base, stream_key(7, 4, Purpose::kScene, 0));
  EXPECT_NE(base, stream_key(7, 3, Purpose::kRender, 0));
  EXPECT_NE(base, stream_key(7, 3, Purpose::kScene, 1));
  // Swapping trial and index must not collide (coordinates are mixed in order).
  EXPECT_NE(stream_key(1, 2, Purpose::kScene, 3), stream_key(1, 3, Purpose::kScene, 2));
}

TEST(Rng, StreamsAreIndependentOfThreadOrder) {
  // Draw 64 per-index streams sequentially and from two threads in interleaved order.
  std::vector<double> seq(64), par(64);
  for (int i = 0; i < 64; ++i) seq[i] = Rng(1, 0, Purpose::kRender, i).uniform();
  std::thread t1([&] {
    for (int i = 0; i < 64; i += 2) par[i] = Rng(1, 0, Purpose::kRender, i).uniform();
  });
  std::thread t2([&] {
    for (int i = 63; i >= 1; i -= 2) par[i] = Rng(1, 0, Purpose::kRender, i).uniform();
  });
  t1.join();
  t2.join();
  EXPECT_EQ(seq, par);
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(1, 0, Purpose::kTest);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);  // sd of the mean = 0.29 / sqrt(n) = 0.00065
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng r(2, 0, Purpose::kTest);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    double x = r.normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(sum4 / n, 3.0, 0.1);  // kurtosis of a Gaussian
}

TEST(Rng, PoissonMeanAndVariance) {
  for (double mean : {0.5, 4.0, 30.0, 200.0}) {
    Rng r(3, 0, Purpose::kTest, static_cast<uint64_t>(mean * 10));
    const int n = 50000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      double k = static_cast<double>(r.poisson(mean));
      sum += k;
      sum2 += k * k;
    }
    const double m = sum / n, v = sum2 / n - m * m;
    EXPECT_NEAR(m, mean, 4 * std::sqrt(mean / n) + 0.01) << mean;
    EXPECT_NEAR(v / mean, 1.0, 0.05) << mean;
  }
}

TEST(Rng, BelowIsUniformAndInRange) {
  Rng r(4, 0, Purpose::kTest);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    uint64_t k = r.below(7);
    ASSERT_LT(k, 7u);
    counts[k]++;
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Rng, HashStringIsStable) {
  EXPECT_EQ(hash_string("box"), hash_string("box"));
  EXPECT_NE(hash_string("box"), hash_string("cube"));
}

}  // namespace
}  // namespace graspcue
