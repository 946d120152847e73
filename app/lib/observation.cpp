#include "app/lib/observation.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace graspcue::app {

Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey,
                                   const ServoOptions& options) {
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
  if (ref <= options.min_diff) ref = *std::max_element(diff.begin(), diff.end());
  const double threshold = std::max(options.min_diff, options.relative * ref);
  std::vector<int> label(n, 0);
  std::vector<int> stack;
  Segmentation best;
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
    }
  }
  return best;
}

Observation observe_scene(const render::Renderer& renderer, const ObjectPtr& object,
                          const Pose2D& pose, uint64_t seed, uint64_t scene_index,
                          const ServoOptions& options) {
  Observation obs;
  render::RenderOutput img = renderer.render({object, pose}, seed, scene_index);
  render::RenderOutput empty = renderer.render({nullptr, pose}, seed, scene_index);
  obs.render_seconds = img.seconds + empty.seconds;
  obs.grey = to_grey(img.rgb);
  obs.segmentation = segment_by_difference(obs.grey, to_grey(empty.rgb), options);
  obs.rgb = std::move(img.rgb);
  double x = 0, y = 0;
  if (obs.segmentation.found) {
    renderer.camera().pixel_to_table(obs.segmentation.centroid_col, obs.segmentation.centroid_row,
                                     &x, &y);
  }
  obs.hand_center_xy = {x, y};
  return obs;
}

}  // namespace graspcue::app
