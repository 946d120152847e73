// The sensor model, applied to the path tracer's linear image: optical blur, photon (Poisson)
// noise, sRGB encoding, read (Gaussian) noise in 8-bit grey levels, quantisation.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "render/renderer.h"

namespace graspcue::render {
namespace {

double srgb_encode_exact(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

// sRGB transfer curve as a table with linear interpolation (4096 intervals: < 0.01 grey levels
// off).
class SrgbTable {
 public:
  SrgbTable() {
    for (int i = 0; i <= kN; ++i) table_[i] = static_cast<float>(srgb_encode_exact(double(i) / kN));
  }
  float operator()(float v) const {  // v in [0, 1]
    const float x = v * kN;
    const int i = std::min(static_cast<int>(x), kN - 1);
    return table_[i] + (table_[i + 1] - table_[i]) * (x - i);
  }

 private:
  static constexpr int kN = 4096;
  std::array<float, kN + 1> table_{};
};

// Two independent standard normals (Box-Muller, both outputs used).
void normal_pair(Rng& rng, float* a, float* b) {
  double u1;
  do {
    u1 = rng.uniform();
  } while (u1 <= 0.0);
  const double r = std::sqrt(-2.0 * std::log(u1)), phi = 6.283185307179586 * rng.uniform();
  *a = static_cast<float>(r * std::cos(phi));
  *b = static_cast<float>(r * std::sin(phi));
}

// Separable Gaussian blur of an interleaved float image, edges clamped.
ImageF blur(const ImageF& in, double sigma) {
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<float> k(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = -r; i <= r; ++i) {
    k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / sum);
  }
  const int w = in.width, h = in.height, ch = in.channels;
  ImageF tmp(w, h, ch), out(w, h, ch);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < ch; ++c) {
        float acc = 0.0f;
        for (int i = -r; i <= r; ++i) acc += k[i + r] * in.at(std::clamp(x + i, 0, w - 1), y, c);
        tmp.at(x, y, c) = acc;
      }
    }
  });
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < ch; ++c) {
        float acc = 0.0f;
        for (int i = -r; i <= r; ++i) acc += k[i + r] * tmp.at(x, std::clamp(y + i, 0, h - 1), c);
        out.at(x, y, c) = acc;
      }
    }
  });
  return out;
}

Image8 sensor(const ImageF& linear, const RenderOptions& o, uint64_t seed, uint64_t trial,
              uint32_t exposure_index) {
  static const SrgbTable srgb;
  const bool degrade = o.noise > 0.0;
  const ImageF img = (degrade && o.blur_sigma_px > 0.0) ? blur(linear, o.blur_sigma_px) : linear;
  const int w = img.width, h = img.height, ch = img.channels;
  Image8 out(w, h, ch);
  const float gain = static_cast<float>(o.photon_gain);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const uint64_t pixel = static_cast<uint64_t>(y) * w + x;
      // The read-noise draw is shared by the channels (luminance noise), so the grey image and each
      // channel carry exactly `noise` grey levels. It is the first draw of the pixel's stream, so
      // it is the same for the same (seed, trial, exposure, pixel) whatever the pixel's brightness;
      // another exposure (the empty table, exposure 1) draws its own (docs/rendering.md,
      // "Determinism").
      Rng rng(seed, trial, Purpose::kSensorNoise, exposure_stream_index(exposure_index, pixel));
      float z[4] = {0.0f, 0.0f, 0.0f, 0.0f};
      if (degrade) {
        normal_pair(rng, &z[0], &z[1]);
        normal_pair(rng, &z[2], &z[3]);
      }
      const float read = static_cast<float>(o.noise) * z[0];
      for (int c = 0; c < ch; ++c) {
        float v = std::clamp(img.at(x, y, c), 0.0f, 4.0f);
        if (degrade) {
          // Photon noise: Poisson(electrons); above 64 electrons its normal approximation with
          // continuity correction (as Rng::poisson), from the pixel's pre-drawn normals.
          const double electrons = double(v) * gain;
          double counted;
          if (electrons >= 64.0) {
            counted =
                std::max(0.0, std::floor(electrons + std::sqrt(electrons) * z[1 + c % 3] + 0.5));
          } else {
            counted = static_cast<double>(rng.poisson(electrons));
          }
          v = static_cast<float>(counted / gain);
        }
        v = std::min(v, 1.0f);  // saturation
        const float s = srgb(v) * 255.0f + read;
        out.at(x, y, c) = static_cast<uint8_t>(std::clamp(std::lround(s), 0L, 255L));
      }
    }
  });
  return out;
}

}  // namespace

Image8 apply_sensor(const ImageF& linear, const RenderOptions& o, uint64_t seed, uint64_t trial,
                    uint32_t exposure_index) {
  if (o.threads > 0) {
    tbb::task_arena arena(o.threads);
    return arena.execute([&] { return sensor(linear, o, seed, trial, exposure_index); });
  }
  return sensor(linear, o, seed, trial, exposure_index);
}

}  // namespace graspcue::render
