#include "app/trial/observe.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace graspcue::trial {

size_t Observation::bytes() const {
  return rgb.data.size() * sizeof(rgb.data[0]) + grey.data.size() * sizeof(grey.data[0]) +
         depth_mm.data.size() * sizeof(depth_mm.data[0]) + mask.data.size() * sizeof(mask.data[0]) +
         hit_id.data.size() * sizeof(hit_id.data[0]);
}

double region_radius_m(const render::Camera& camera, const std::vector<int>& region,
                       const Eigen::Vector2d& centre_xy) {
  double farthest = 0;
  for (const int index : region) {
    double px = 0, py = 0;
    const int col = index % camera.width, row = index / camera.width;
    camera.pixel_to_table(col, row, &px, &py);
    farthest = std::max(farthest, std::hypot(px - centre_xy.x(), py - centre_xy.y()));
  }
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  camera.pixel_to_table(0, 0, &x0, &y0);
  camera.pixel_to_table(1, 1, &x1, &y1);
  return farthest + std::hypot(x1 - x0, y1 - y0);
}

Observation observe(const render::Renderer& renderer, const TrialScene& scene,
                    const ServoOptions& options, bool keep_labels,
                    const std::optional<render::Camera>& image_camera) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  Observation obs;
  const auto trial = static_cast<uint64_t>(scene.index);
  render::SceneDesc desc(scene.object, scene.pose, image_camera);
  desc.further_objects = scene.further_objects;
  render::RenderOutput img = renderer.render(desc, scene.seed, trial, render::kSceneExposure);
  // The empty table is a second exposure with its own path samples and sensor noise
  // (docs/rendering.md, "Determinism").
  const render::RenderOutput empty = renderer.render(
      {nullptr, scene.pose, image_camera}, scene.seed, trial, render::kEmptyTableExposure);
  obs.render_seconds = img.seconds + empty.seconds;
  obs.grey = to_grey(img.rgb);
  std::vector<int> region;
  obs.segmentation = segment_by_difference(obs.grey, to_grey(empty.rgb), options.rule(), &region);
  obs.rgb = std::move(img.rgb);
  if (keep_labels) {
    obs.depth_mm = std::move(img.depth_mm);
    obs.mask = std::move(img.mask);
    obs.hit_id = std::move(img.hit_id);
  }
  const render::Camera& camera = image_camera ? *image_camera : renderer.camera();
  double x = 0, y = 0;
  if (obs.segmentation.found) {
    camera.pixel_to_table(obs.segmentation.centroid_col, obs.segmentation.centroid_row, &x, &y);
  }
  obs.hand_center_xy = {x, y};
  if (obs.segmentation.found) obs.region_radius_m = region_radius_m(camera, region, {x, y});
  return obs;
}

}  // namespace graspcue::trial
