#include "app/trial/observe.h"

#include <string>
#include <utility>

#include "core/errors.h"

namespace graspcue::trial {

size_t Observation::bytes() const {
  return rgb.data.size() * sizeof(rgb.data[0]) + grey.data.size() * sizeof(grey.data[0]) +
         depth_mm.data.size() * sizeof(depth_mm.data[0]) + mask.data.size() * sizeof(mask.data[0]);
}

Observation observe(const render::Renderer& renderer, const TrialScene& scene,
                    const ServoOptions& options, bool keep_labels) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  Observation obs;
  const auto trial = static_cast<uint64_t>(scene.index);
  render::RenderOutput img =
      renderer.render({scene.object, scene.pose}, scene.seed, trial, render::kSceneExposure);
  // The empty table is a second exposure with its own path samples and sensor noise
  // (docs/rendering.md, "Determinism").
  const render::RenderOutput empty =
      renderer.render({nullptr, scene.pose}, scene.seed, trial, render::kEmptyTableExposure);
  obs.render_seconds = img.seconds + empty.seconds;
  obs.grey = to_grey(img.rgb);
  obs.segmentation = segment_by_difference(obs.grey, to_grey(empty.rgb), options.rule());
  obs.rgb = std::move(img.rgb);
  if (keep_labels) {
    obs.depth_mm = std::move(img.depth_mm);
    obs.mask = std::move(img.mask);
  }
  double x = 0, y = 0;
  if (obs.segmentation.found) {
    renderer.camera().pixel_to_table(obs.segmentation.centroid_col, obs.segmentation.centroid_row,
                                     &x, &y);
  }
  obs.hand_center_xy = {x, y};
  return obs;
}

}  // namespace graspcue::trial
