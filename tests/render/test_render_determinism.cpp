// Same (seed, trial) -> same bytes on any thread count; another seed -> other noise; within one
// exposure index the empty table shares the object image's samples and noise wherever the object
// does not reach (the servoing's empty table is another exposure: docs/rendering.md).
#include <gtest/gtest.h>

#include <cstdio>

#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {

RenderOptions with_threads(int threads) {
  RenderOptions o = testing::fast_options(4);
  o.threads = threads;
  return o;
}

TEST(Determinism, OneAndTwoThreadsGiveIdenticalBytes) {
  const Renderer one(with_threads(1)), two(with_threads(2)), all(with_threads(0));
  for (const char* name : {"box", "cylinder"}) {
    const SceneDesc scene{make_builtin_object(name), {0.013, -0.021, 41.0}};
    const auto a = one.render(scene, 7, 3);
    const auto b = two.render(scene, 7, 3);
    const auto c = all.render(scene, 7, 3);
    EXPECT_EQ(a.rgb.data, b.rgb.data) << name;
    EXPECT_EQ(a.depth_mm.data, b.depth_mm.data) << name;
    EXPECT_EQ(a.mask.data, b.mask.data) << name;
    EXPECT_EQ(a.rgb.data, c.rgb.data) << name;
    EXPECT_EQ(a.rays, b.rays) << name;
  }
}

TEST(Determinism, CachedBvhAndOtherPosesDoNotChangeAnImage) {
  const Renderer r(with_threads(2));
  const auto box = make_builtin_object("box");
  const auto first = r.render({box, {0.01, 0.0, 10.0}}, 5, 0);
  r.render({box, {-0.02, 0.02, 80.0}}, 5, 1);
  r.render({make_builtin_object("triangle"), {0, 0, 0}}, 5, 0);
  const auto again = r.render({box, {0.01, 0.0, 10.0}}, 5, 0);
  EXPECT_EQ(first.rgb.data, again.rgb.data);
  // A fresh renderer (fresh BVH) agrees too.
  const Renderer fresh(with_threads(1));
  EXPECT_EQ(first.rgb.data, fresh.render({box, {0.01, 0.0, 10.0}}, 5, 0).rgb.data);
}

TEST(Determinism, AnotherSeedOrTrialGivesOtherNoiseSameGeometry) {
  const Renderer r(with_threads(2));
  const SceneDesc scene{make_builtin_object("box"), {0, 0, 0}};
  const auto a = r.render(scene, 1, 0);
  const auto b = r.render(scene, 2, 0);
  const auto c = r.render(scene, 1, 1);
  auto differing = [](const Image8& x, const Image8& y) {
    size_t n = 0;
    for (size_t i = 0; i < x.data.size(); ++i) n += x.data[i] != y.data[i];
    return static_cast<double>(n) / x.data.size();
  };
  // Read noise of 4 grey levels: two independent draws agree in one channel with probability about
  // 1 / (sqrt(4 pi) * 4) = 0.07 (difference ~ N(0, 32), rounded to 0).
  EXPECT_GT(differing(a.rgb, b.rgb), 0.8);
  EXPECT_GT(differing(a.rgb, c.rgb), 0.8);
  EXPECT_EQ(a.mask.data, b.mask.data);
  EXPECT_EQ(a.depth_mm.data, b.depth_mm.data);
}

TEST(Determinism, EmptyTableSharesTheNoiseAwayFromTheObject) {
  const Renderer r(with_threads(2));
  const auto box = make_builtin_object("box");
  const auto img = r.render({box, {0, 0, 0}}, 9, 4);
  const auto empty = r.render({nullptr, {0, 0, 0}}, 9, 4);
  const auto other = r.render({nullptr, {0, 0, 0}}, 9, 5);  // independent noise, for comparison
  // Far from the object (> 40 px from its silhouette's bounding box) a pixel can differ only
  // through the few bounce rays that reach the object (light reflected off it): the sensor noise is
  // the same draw, so most pixels are byte-identical and the rest differ by little. With
  // independent noise (4 grey levels, one draw for the three channels) only ~7% of pixels would
  // match.
  size_t far = 0, same = 0, same_other = 0;
  int max_diff = 0;
  double sum_diff = 0;
  for (int y = 0; y < img.rgb.height; ++y) {
    for (int x = 0; x < img.rgb.width; ++x) {
      if (std::abs(x - 159.5) < 42 + 40 && std::abs(y - 119.5) < 26 + 40) continue;
      ++far;
      bool eq = true, eq_other = true;
      for (int c = 0; c < 3; ++c) {
        const int d = std::abs(img.rgb.at(x, y, c) - empty.rgb.at(x, y, c));
        max_diff = std::max(max_diff, d);
        sum_diff += d;
        eq = eq && d == 0;
        eq_other = eq_other && other.rgb.at(x, y, c) == empty.rgb.at(x, y, c);
      }
      same += eq;
      same_other += eq_other;
    }
  }
  ASSERT_GT(far, 10000u);
  EXPECT_GT(static_cast<double>(same) / far, 0.6) << same << " of " << far;
  EXPECT_LT(static_cast<double>(same_other) / far, 0.15) << same_other << " of " << far;
  // Light reflected off the object is small on average; at 4 spp a single bounce ray that finds the
  // object's glossy top can still add a few grey levels to an isolated pixel.
  const double mean_diff = sum_diff / (3.0 * far);
  std::printf("far from the object: %.1f%% identical, mean |diff| %.3f, max %d grey levels\n",
              100.0 * same / far, mean_diff, max_diff);
  EXPECT_LT(mean_diff, 0.5);
  EXPECT_LE(max_diff, 25);
}

}  // namespace
}  // namespace graspcue::render
