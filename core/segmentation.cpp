#include "core/segmentation.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace graspcue {

namespace {

// The k-th smallest value of v (a copy is partially sorted).
float kth(std::vector<float> v, size_t k) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// Mean of the signed difference over a side x side box window (clipped at the border), in
// absolute value. side = 1 is |d| itself.
std::vector<float> averaged_abs(const std::vector<float>& d, int w, int h, int side) {
  const size_t n = d.size();
  std::vector<float> out(n);
  if (side <= 1) {
    for (size_t i = 0; i < n; ++i) out[i] = std::fabs(d[i]);
    return out;
  }
  const int r = side / 2;
  // Summed-area table in double (exact enough for 8-bit differences on 4096 x 4096 pixels).
  std::vector<double> sat(static_cast<size_t>(w + 1) * (h + 1), 0.0);
  for (int y = 0; y < h; ++y) {
    double row = 0;
    for (int x = 0; x < w; ++x) {
      row += d[static_cast<size_t>(y) * w + x];
      sat[static_cast<size_t>(y + 1) * (w + 1) + x + 1] =
          sat[static_cast<size_t>(y) * (w + 1) + x + 1] + row;
    }
  }
  for (int y = 0; y < h; ++y) {
    const int y0 = std::max(0, y - r), y1 = std::min(h, y + r + 1);
    for (int x = 0; x < w; ++x) {
      const int x0 = std::max(0, x - r), x1 = std::min(w, x + r + 1);
      const auto at = [&](int xx, int yy) { return sat[static_cast<size_t>(yy) * (w + 1) + xx]; };
      const double s = at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
      out[static_cast<size_t>(y) * w + x] =
          static_cast<float>(std::fabs(s / ((x1 - x0) * (y1 - y0))));
    }
  }
  return out;
}

}  // namespace

Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey, double relative,
                                   double min_diff) {
  SegmentationRule rule;
  rule.relative = relative;
  rule.min_diff = min_diff;
  return segment_by_difference(grey, empty_grey, rule);
}

SegmentedImage segment_regions(const ImageF& grey, const ImageF& empty_grey,
                               const SegmentationRule& rule) {
  const int w = grey.width, h = grey.height;
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<float> signed_diff(n);
  for (size_t i = 0; i < n; ++i) signed_diff[i] = grey.data[i] - empty_grey.data[i];
  const size_t k99 = std::min(n - 1, static_cast<size_t>(0.99 * static_cast<double>(n)));

  // The noise of one difference pixel, robustly: the object covers a few per cent of the image at
  // most, so the median |difference| is that of the background, 0.6745 std for Gaussian noise.
  std::vector<float> diff = averaged_abs(signed_diff, w, h, 1);
  const double noise = 1.4826 * kth(diff, n / 2);

  Segmentation shared;
  shared.noise = noise;
  // The threshold from the object's own contrast: the 99th percentile is on the object only when
  // it covers more than 1% of the image; otherwise the maximum, so a small object is still found.
  // Averaging over a side x side window divides independent per-pixel noise by side and leaves the
  // inside of the object as it was (its edges blur symmetrically, so the centroid stays); take the
  // smallest window whose noise floor lies below the contrast threshold.
  double threshold = 0;
  int side = 1;
  for (;; side += 2) {
    if (side > 1) diff = averaged_abs(signed_diff, w, h, side);
    float ref = kth(diff, k99);
    if (ref <= rule.min_diff) ref = *std::max_element(diff.begin(), diff.end());
    const double contrast = std::max(rule.min_diff, rule.relative * ref);
    const double floor = rule.noise_sigmas * noise / side;
    threshold = std::max(contrast, floor);
    if (floor <= contrast || side >= 9) break;
  }
  shared.smoothing_px = side;
  shared.threshold = threshold;
  // An averaged noise blob covers about side x side pixels: a region must be larger than that too.
  const int min_pixels = std::max(rule.min_pixels, 4 * side * side);

  std::vector<int> label(n, 0);
  std::vector<int> stack;
  std::vector<SegmentedRegion> regions;
  std::vector<int> region_of_label(1, -1);  // label -> index into regions, -1 when too small
  int next_label = 0;
  for (size_t start = 0; start < n; ++start) {
    if (label[start] != 0 || diff[start] <= threshold) continue;
    ++next_label;
    double sx = 0, sy = 0;
    int count = 0;
    stack.assign(1, static_cast<int>(start));
    label[start] = next_label;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const int x = p % w, y = p / w;
      sx += x;
      sy += y;
      ++count;
      const int nbr[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const auto& q : nbr) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h) continue;
        const int qi = q[1] * w + q[0];
        if (label[qi] == 0 && diff[qi] > threshold) {
          label[qi] = next_label;
          stack.push_back(qi);
        }
      }
    }
    region_of_label.push_back(-1);
    if (count < min_pixels) continue;
    SegmentedRegion r;
    r.stats = shared;
    r.stats.found = true;
    r.stats.pixels = count;
    r.stats.centroid_col = sx / count;
    r.stats.centroid_row = sy / count;
    r.pixels.reserve(static_cast<size_t>(count));
    region_of_label.back() = static_cast<int>(regions.size());
    regions.push_back(std::move(r));
  }
  for (size_t i = 0; i < n; ++i) {
    if (label[i] != 0 && region_of_label[static_cast<size_t>(label[i])] >= 0) {
      regions[static_cast<size_t>(region_of_label[static_cast<size_t>(label[i])])].pixels.push_back(
          static_cast<int>(i));
    }
  }
  // Largest first; a tie keeps the order of the regions' first pixels (row-major).
  std::stable_sort(regions.begin(), regions.end(),
                   [](const SegmentedRegion& a, const SegmentedRegion& b) {
                     return a.stats.pixels > b.stats.pixels;
                   });
  return {shared, std::move(regions)};
}

Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey,
                                   const SegmentationRule& rule, std::vector<int>* region) {
  SegmentedImage image = segment_regions(grey, empty_grey, rule);
  if (region) region->clear();
  if (image.regions.empty()) return image.none;
  if (region) *region = std::move(image.regions.front().pixels);
  return image.regions.front().stats;
}

}  // namespace graspcue
