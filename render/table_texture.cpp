#include "render/table_texture.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/rng.h"

namespace graspcue::render::detail {
namespace {

// Value noise on an integer lattice, hashed (no tables, no state: the same everywhere, forever).
float lattice(int64_t ix, int64_t iy, uint64_t salt) {
  const uint64_t h = mix64(static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ULL ^
                           mix64(static_cast<uint64_t>(iy) + salt));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

float value_noise(float x, float y, uint64_t salt) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const float tx = fade(x - fx), ty = fade(y - fy);
  const float a = lattice(ix, iy, salt), b = lattice(ix + 1, iy, salt);
  const float c = lattice(ix, iy + 1, salt), d = lattice(ix + 1, iy + 1, salt);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Fractal sum in [0, 1].
float fbm(float x, float y, uint64_t salt, int octaves) {
  float sum = 0.0f, amp = 0.5f, norm = 0.0f;
  for (int i = 0; i < octaves; ++i) {
    sum += amp * value_noise(x, y, salt + 17 * i);
    norm += amp;
    amp *= 0.5f;
    x *= 2.03f;
    y *= 2.03f;
  }
  return sum / norm;
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace

TableTexture::TableTexture(const RenderOptions& o, const Camera& cam)
    : mean_(static_cast<float>(o.table_albedo)), contrast_(static_cast<float>(o.texture_contrast)) {
  kind_ = o.table_texture == "cloth" ? Kind::kCloth
                                     : (o.table_texture == "flat" ? Kind::kFlat : Kind::kWood);
  // The table seen by the camera plus a margin: texels half a pixel wide (the 16 jittered samples
  // of a pixel then see the texture at twice the pixel rate), at most 2048 x 2048 texels.
  double xa, ya, xb, yb;
  cam.pixel_to_table(-0.5, -0.5, &xa, &ya);
  cam.pixel_to_table(cam.width - 0.5, cam.height - 0.5, &xb, &yb);
  const double margin = 0.02;
  const double lo_x = std::min(xa, xb) - margin, hi_x = std::max(xa, xb) + margin;
  const double lo_y = std::min(ya, yb) - margin, hi_y = std::max(ya, yb) + margin;
  const double pixel = cam.height_m / cam.focal_px;
  const double texel = std::max(pixel / 2.0, std::max(hi_x - lo_x, hi_y - lo_y) / 2048.0);
  x0_ = static_cast<float>(lo_x);
  y0_ = static_cast<float>(lo_y);
  texel_ = static_cast<float>(texel);
  inv_texel_ = 1.0f / texel_;
  nx_ = static_cast<int>(std::ceil((hi_x - lo_x) / texel)) + 1;
  ny_ = static_cast<int>(std::ceil((hi_y - lo_y) / texel)) + 1;
  cache_.resize(static_cast<size_t>(nx_) * ny_ * 3);
  tbb::parallel_for(0, ny_, [&](int j) {  // each texel is a pure function of its position
    for (int i = 0; i < nx_; ++i) {
      const auto a = procedural(x0_ + i * texel_, y0_ + j * texel_);
      float* c = &cache_[(static_cast<size_t>(j) * nx_ + i) * 3];
      c[0] = a[0];
      c[1] = a[1];
      c[2] = a[2];
    }
  });
}

std::array<float, 3> TableTexture::albedo(float x, float y) const {
  const float u = (x - x0_) * inv_texel_, v = (y - y0_) * inv_texel_;
  if (!(u >= 0.0f && v >= 0.0f && u < nx_ - 1 && v < ny_ - 1)) return procedural(x, y);
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const float fu = u - i, fv = v - j;
  const float* c00 = &cache_[(static_cast<size_t>(j) * nx_ + i) * 3];
  const float* c10 = c00 + 3;
  const float* c01 = c00 + static_cast<size_t>(nx_) * 3;
  const float* c11 = c01 + 3;
  std::array<float, 3> out;
  for (int k = 0; k < 3; ++k) {
    const float top = c00[k] + (c10[k] - c00[k]) * fu;
    const float bot = c01[k] + (c11[k] - c01[k]) * fu;
    out[k] = top + (bot - top) * fv;
  }
  return out;
}

std::array<float, 3> TableTexture::procedural(float x, float y) const {
  float v = 1.0f;
  // Tints with luma 1, so mean_ is the mean luma albedo.
  std::array<float, 3> tint = {1.0f, 1.0f, 1.0f};
  switch (kind_) {
    case Kind::kWood: {
      // Grain at 12 degrees to the image axes (no feature should find a preferred axis for free);
      // annual rings warped by noise, darker latewood bands, fine streaks along the grain.
      const float c = 0.9781476f, s = 0.2079117f;
      const float a = x * c + y * s, b = -x * s + y * c;
      const float warp = fbm(a * 4.0f, b * 10.0f, 101, 3);
      const float t = b * 110.0f + 3.0f * warp + 0.8f * std::sin(a * 7.0f + 1.0f);
      const float ring = t - std::floor(t);
      const float late = smoothstep(0.5f, 0.72f, ring) * (1.0f - smoothstep(0.82f, 1.0f, ring));
      const float streak = fbm(a * 12.0f, b * 600.0f, 202, 2);
      v = 1.0f + contrast_ * (1.2f * (0.2f - late) + 1.0f * (streak - 0.5f));
      tint = {1.45f / 1.0456f, 0.93f / 1.0456f, 0.58f / 1.0456f};
      break;
    }
    case Kind::kCloth: {
      // Coarse plain weave (canvas, 3 mm thread pitch) with slub (thickness variation).
      const float pitch = 0.003f;
      const float u = x / pitch, w = y / pitch;
      const float fu = std::floor(u), fw = std::floor(w);
      const bool over = (static_cast<int64_t>(fu) + static_cast<int64_t>(fw)) & 1;
      const float profile =
          over ? std::sin(3.14159265f * (w - fw)) : std::sin(3.14159265f * (u - fu));
      const float slub = fbm(x * 60.0f, y * 60.0f, 303, 3);
      v = 1.0f + contrast_ * (1.2f * (profile - 0.64f) + 1.0f * (slub - 0.5f));
      tint = {0.55f / 0.713f, 0.75f / 0.713f, 0.95f / 0.713f};
      break;
    }
    case Kind::kFlat:
      tint = {1.2f / 1.0313f, 1.0f / 1.0313f, 0.75f / 1.0313f};
      break;
  }
  v = std::max(v, 0.0f);
  return {std::min(1.0f, mean_ * v * tint[0]), std::min(1.0f, mean_ * v * tint[1]),
          std::min(1.0f, mean_ * v * tint[2])};
}

}  // namespace graspcue::render::detail
