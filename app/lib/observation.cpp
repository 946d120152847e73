#include "app/lib/observation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.h"

namespace graspcue::app {

Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey,
                                   const ServoOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  return graspcue::segment_by_difference(grey, empty_grey, options.relative, options.min_diff);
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
