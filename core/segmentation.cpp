#include "core/segmentation.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace graspcue {

Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey, double relative,
                                   double min_diff, std::vector<int>* region) {
  const int w = grey.width, h = grey.height;
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<float> diff(n);
  for (size_t i = 0; i < n; ++i) diff[i] = std::fabs(grey.data[i] - empty_grey.data[i]);
  std::vector<float> sorted = diff;
  const size_t k = std::min(n - 1, static_cast<size_t>(0.99 * static_cast<double>(n)));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
  // The 99th percentile is on the object only when it covers more than 1% of the image; otherwise
  // fall back to the maximum so a small object is still found.
  float ref = sorted[k];
  if (ref <= min_diff) ref = *std::max_element(diff.begin(), diff.end());
  const double threshold = std::max(min_diff, relative * ref);
  std::vector<int> label(n, 0);
  std::vector<int> stack;
  Segmentation best;
  int best_label = 0;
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
    if (count > best.pixels) {
      best.found = true;
      best.pixels = count;
      best.centroid_col = sx / count;
      best.centroid_row = sy / count;
      best_label = next_label;
    }
  }
  if (region) {
    region->clear();
    if (best.found) {
      region->reserve(static_cast<size_t>(best.pixels));
      for (size_t i = 0; i < n; ++i) {
        if (label[i] == best_label) region->push_back(static_cast<int>(i));
      }
    }
  }
  return best;
}

}  // namespace graspcue
