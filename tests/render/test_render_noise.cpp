// The sensor model: read noise of `noise` grey levels, photon noise with the configured gain, sRGB
// encoding and rounding, optical blur.
#include <gtest/gtest.h>

#include <cmath>

#include "core/image.h"
#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {
using testing::stats_of;

double srgb(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }

TEST(Noise, Noise8AddsZeroMeanNoiseWithStd8) {
  RenderOptions o = testing::fast_options(4);
  o.blur_sigma_px = 0.0;  // isolate the noise: blur is part of the degradation that noise 0 removes
  o.noise = 8.0;
  const Renderer noisy(o);
  o.noise = 0.0;
  const Renderer clean(o);
  const SceneDesc scene{make_builtin_object("cylinder"), {0.01, 0.02, 0}};
  const auto a = noisy.render(scene, 3, 0), b = clean.render(scene, 3, 0);
  // Photon noise at the default gain (10000 e- full scale) adds about 1 grey level in quadrature:
  // sqrt(64 + 1) = 8.06. Pixels near black or white (clipping) would shrink the spread: none here.
  for (int c = 0; c < 3; ++c) {
    const auto st = stats_of(a.rgb.data.size() / 3, [&](size_t i) {
      return double(a.rgb.data[3 * i + c]) - double(b.rgb.data[3 * i + c]);
    });
    EXPECT_NEAR(st.mean, 0.0, 0.15) << "channel " << c;
    EXPECT_NEAR(st.stddev, 8.0, 0.35) << "channel " << c;
  }
  const ImageF ga = to_grey(a.rgb), gb = to_grey(b.rgb);
  const auto st =
      stats_of(ga.data.size(), [&](size_t i) { return double(ga.data[i]) - gb.data[i]; });
  EXPECT_NEAR(st.mean, 0.0, 0.15);
  EXPECT_NEAR(st.stddev, 8.0, 0.35);
}

TEST(Noise, NoiseZeroIsPlainSrgbQuantisation) {
  ImageF lin(64, 8, 3);
  for (size_t i = 0; i < lin.data.size(); ++i) lin.data[i] = static_cast<float>(i % 193) / 160.0f;
  RenderOptions o;
  o.noise = 0.0;
  const Image8 out = apply_sensor(lin, o, 1, 0);
  for (size_t i = 0; i < lin.data.size(); ++i) {
    const double expected = std::round(255.0 * srgb(std::min(1.0, double(lin.data[i]))));
    ASSERT_NEAR(out.data[i], expected, 1.0) << i;  // LUT interpolation may flip a .5 rounding
  }
}

TEST(Noise, PhotonNoiseFollowsTheGain) {
  // Constant linear 0.25 with 400 electrons at full scale: 100 electrons, relative std 0.1, so a
  // linear std of 0.025; the sRGB slope at 0.25 is (1.055 / 2.4) 0.25^(1/2.4 - 1) = 0.987, which
  // makes 0.025 * 0.987 * 255 = 6.29 grey levels. Read noise is negligible (0.001).
  ImageF lin(200, 200, 3, 0.25f);
  RenderOptions o;
  o.noise = 0.001;
  o.blur_sigma_px = 0.0;
  o.photon_gain = 400.0;
  const Image8 out = apply_sensor(lin, o, 11, 0);
  const double base = 255.0 * srgb(0.25);
  const auto st = stats_of(out.data.size(), [&](size_t i) { return out.data[i] - base; });
  EXPECT_NEAR(st.stddev, 6.29, 0.3);
  EXPECT_NEAR(st.mean, 0.0, 0.3);  // curvature of the sRGB curve biases the mean only slightly
  // Four times the gain halves it.
  o.photon_gain = 1600.0;
  const Image8 out4 = apply_sensor(lin, o, 11, 0);
  const auto st4 = stats_of(out4.data.size(), [&](size_t i) { return out4.data[i] - base; });
  EXPECT_NEAR(st4.stddev, 6.29 / 2, 0.25);
}

TEST(Noise, BlurSpreadsAStepLikeAGaussian) {
  // A vertical step from 0.04 to 0.64 linear; blurred with sigma 1 px, the pixel just right of the
  // step (distance 0.5 px from the edge) holds Phi(0.5) = 0.691 of the way up, in linear terms.
  ImageF lin(40, 8, 3);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 40; ++x) {
      for (int c = 0; c < 3; ++c) lin.at(x, y, c) = x < 20 ? 0.04f : 0.64f;
    }
  }
  RenderOptions o;
  o.noise = 1e-9;  // degradation on, noise negligible
  o.photon_gain = 1e8;
  o.blur_sigma_px = 1.0;
  const Image8 out = apply_sensor(lin, o, 1, 0);
  // The discrete kernel sampled at integers: weights of offsets <= -1 on the left values.
  double left = 0, total = 0;
  for (int i = -3; i <= 3; ++i) {
    const double w = std::exp(-0.5 * i * i);
    total += w;
    if (i <= -1) left += w;
  }
  const double v = (left * 0.04 + (total - left) * 0.64) / total;
  EXPECT_NEAR(out.at(20, 4, 1), 255.0 * srgb(v), 1.0);
  EXPECT_NEAR(out.at(5, 4, 1), 255.0 * srgb(0.04), 1.0);
  EXPECT_NEAR(out.at(35, 4, 1), 255.0 * srgb(0.64), 1.0);
}

}  // namespace
}  // namespace graspcue::render
