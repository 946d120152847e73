#pragma once
// Procedural test images for the vision tests (no photographs are available offline, and the
// render module is not a dependency of these unit tests).
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/image.h"
#include "core/rng.h"

namespace graspcue::vision::testing {

// Smooth value noise: random lattice values every `cell` pixels, bicubic-smooth interpolation.
inline float value_noise(const std::vector<float>& lattice, int lw, double x, double y,
                         double cell) {
  const double gx = x / cell, gy = y / cell;
  const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  const double fx = gx - ix, fy = gy - iy;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  auto at = [&](int i, int j) { return lattice[static_cast<size_t>(j) * lw + i]; };
  const double a = at(ix, iy) * (1 - sx) + at(ix + 1, iy) * sx;
  const double b = at(ix, iy + 1) * (1 - sx) + at(ix + 1, iy + 1) * sx;
  return static_cast<float>(a * (1 - sy) + b * sy);
}

inline float polygon_coverage(const std::vector<std::pair<double, double>>& poly, int x, int y);

// "Photograph-like": a 1/f-ish sum of octaves of smooth noise plus smooth random blobs, grey levels
// roughly 20..235.
inline ImageF photo_like(int w, int h, uint64_t seed) {
  Rng rng(seed, 0, Purpose::kTest, 1);
  ImageF img(w, h, 1, 128.f);
  for (int octave = 0; octave < 4; ++octave) {
    const double cell = 48.0 / (1 << octave);
    const double amp = 60.0 / (1 << octave);
    const int lw = static_cast<int>(w / cell) + 3, lh = static_cast<int>(h / cell) + 3;
    std::vector<float> lattice(static_cast<size_t>(lw) * lh);
    for (auto& v : lattice) v = static_cast<float>(rng.uniform(-1, 1));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at(x, y) += static_cast<float>(amp) * value_noise(lattice, lw, x, y, cell);
  }
  for (int b = 0; b < 12; ++b) {
    const double cx = rng.uniform(0, w), cy = rng.uniform(0, h), r = rng.uniform(4, 14);
    const double a = rng.uniform(-50, 50);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        img.at(x, y) += static_cast<float>(a * std::exp(-d2 / (2 * r * r)));
      }
  }
  // Clutter with sharp (anti-aliased) outlines, as objects in a photograph have.
  for (int q = 0; q < 14; ++q) {
    const double cx = rng.uniform(0, w), cy = rng.uniform(0, h), r = rng.uniform(6, 22);
    const int sides = 3 + static_cast<int>(rng.below(3));
    const double start = rng.uniform(0, 2 * M_PI);
    std::vector<std::pair<double, double>> poly;
    for (int i = 0; i < sides; ++i) {
      const double a = start + 2 * M_PI * (i + rng.uniform(-0.2, 0.2)) / sides;
      poly.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
    }
    const float level = static_cast<float>(rng.uniform(20, 235));
    for (int y = std::max(0, static_cast<int>(cy - r - 2));
         y < std::min(h, static_cast<int>(cy + r + 2)); ++y)
      for (int x = std::max(0, static_cast<int>(cx - r - 2));
           x < std::min(w, static_cast<int>(cx + r + 2)); ++x) {
        const float cov = polygon_coverage(poly, x, y);
        img.at(x, y) = img.at(x, y) * (1 - cov) + level * cov;
      }
  }
  for (auto& v : img.data) v = std::clamp(v, 0.f, 255.f);
  return img;
}

// Area coverage of pixel (x, y) by a convex polygon (pixel coordinates, rows down), by 8 x 8
// supersampling: anti-aliased edges as a renderer would give them.
inline float polygon_coverage(const std::vector<std::pair<double, double>>& poly, int x, int y) {
  double area2 = 0;  // twice the signed area: the inside test works for either winding
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area2 += a.first * b.second - b.first * a.second;
  }
  const double orient = area2 >= 0 ? 1.0 : -1.0;
  int inside = 0;
  for (int sy = 0; sy < 8; ++sy)
    for (int sx = 0; sx < 8; ++sx) {
      const double px = x - 0.5 + (sx + 0.5) / 8, py = y - 0.5 + (sy + 0.5) / 8;
      bool in = true;
      for (size_t i = 0; i < poly.size() && in; ++i) {
        const auto& a = poly[i];
        const auto& b = poly[(i + 1) % poly.size()];
        in = orient *
                 ((b.first - a.first) * (py - a.second) - (b.second - a.second) * (px - a.first)) >=
             0;
      }
      inside += in;
    }
  return inside / 64.f;
}

// "Rendered-like": a faintly textured table with a shaded box and a triangle on it.
inline ImageF rendered_like(int w, int h, uint64_t seed) {
  Rng rng(seed, 0, Purpose::kTest, 2);
  ImageF img(w, h, 1, 90.f);
  const double cell = 10.0;
  const int lw = static_cast<int>(w / cell) + 3, lh = static_cast<int>(h / cell) + 3;
  std::vector<float> lattice(static_cast<size_t>(lw) * lh);
  for (auto& v : lattice) v = static_cast<float>(rng.uniform(-1, 1));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) += 8.f * value_noise(lattice, lw, x, y, cell);
  auto rect = [](double cx, double cy, double hw, double hh, double yaw_deg) {
    const double c = std::cos(yaw_deg * M_PI / 180), s = std::sin(yaw_deg * M_PI / 180);
    std::vector<std::pair<double, double>> p;
    const double corners[4][2] = {{-hw, -hh}, {-hw, hh}, {hw, hh}, {hw, -hh}};
    for (auto& k : corners) p.push_back({cx + c * k[0] - s * k[1], cy + s * k[0] + c * k[1]});
    return p;
  };
  const auto box = rect(w * 0.38, h * 0.45, 22, 14, 20);
  std::vector<std::pair<double, double>> tri = {
      {w * 0.62, h * 0.30}, {w * 0.58, h * 0.62}, {w * 0.80, h * 0.55}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float cb = polygon_coverage(box, x, y), ct = polygon_coverage(tri, x, y);
      const float shade_box = 190.f + 0.3f * (x - w * 0.38f);
      const float shade_tri = 150.f - 0.2f * (y - h * 0.45f);
      float v = img.at(x, y);
      v = v * (1 - cb) + shade_box * cb;
      v = v * (1 - ct) + shade_tri * ct;
      img.at(x, y) = v;
    }
  return img;
}

}  // namespace graspcue::vision::testing
