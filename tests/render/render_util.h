#pragma once
// Helpers shared by the render tests: image statistics, rotations, segmentation by differencing.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/image.h"
#include "core/object.h"
#include "core/segmentation.h"
#include "render/renderer.h"

namespace graspcue::render::testing {

inline RenderOptions fast_options(int spp = 4) {
  RenderOptions o;
  o.spp = spp;
  return o;
}

struct Centroid {
  double col = 0, row = 0;
  int pixels = 0;
};

inline Centroid mask_centroid(const Image8& mask) {
  Centroid c;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y) == 0) continue;
      c.col += x;
      c.row += y;
      ++c.pixels;
    }
  }
  if (c.pixels > 0) {
    c.col /= c.pixels;
    c.row /= c.pixels;
  }
  return c;
}

// Rotates a mask counterclockwise (image y up) by `deg` about continuous point (cu, cv) (nearest
// neighbour, inverse mapping).
inline Image8 rotate_mask(const Image8& in, double deg, double cu, double cv) {
  Image8 out(in.width, in.height, 1);
  const double a = deg * 3.14159265358979323846 / 180.0, c = std::cos(a), s = std::sin(a);
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      const double X = x + 0.5 - cu, Y = -(y + 0.5 - cv);    // y up
      const double sx = c * X + s * Y, sy = -s * X + c * Y;  // rotate back by -deg
      const int ix = static_cast<int>(std::floor(cu + sx)),
                iy = static_cast<int>(std::floor(cv - sy));
      if (ix >= 0 && iy >= 0 && ix < in.width && iy < in.height) out.at(x, y) = in.at(ix, iy);
    }
  }
  return out;
}

inline double iou(const Image8& a, const Image8& b) {
  int inter = 0, uni = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const bool pa = a.data[i] != 0, pb = b.data[i] != 0;
    inter += pa && pb;
    uni += pa || pb;
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / uni;
}

// The experiment's visual servoing (core/segmentation.h) as a Centroid.
inline Centroid segment_by_difference(const ImageF& grey, const ImageF& empty, double relative,
                                      double min_diff) {
  const Segmentation s = graspcue::segment_by_difference(grey, empty, relative, min_diff);
  return {s.centroid_col, s.centroid_row, s.pixels};
}

struct Stats {
  double mean = 0, stddev = 0;
  size_t n = 0;
};

template <class F>
Stats stats_of(size_t n, F value) {
  double s = 0, s2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double v = value(i);
    s += v;
    s2 += v * v;
  }
  Stats st;
  st.n = n;
  st.mean = s / n;
  st.stddev = std::sqrt(std::max(0.0, s2 / n - st.mean * st.mean));
  return st;
}

}  // namespace graspcue::render::testing
