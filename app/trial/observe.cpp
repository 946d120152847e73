#include "app/trial/observe.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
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

namespace {

// The scene image and the empty table: two exposures of the same (seed, image key), each with its
// own path samples and sensor noise (docs/rendering.md, "Determinism").
struct Exposures {
  render::RenderOutput scene, empty;
};

Exposures expose(const render::Renderer& renderer, const TrialScene& scene,
                 const std::optional<render::Camera>& image_camera) {
  const uint64_t key = scene.image_key();
  render::SceneDesc desc(scene.object, scene.pose, image_camera);
  for (const SceneObject& o : scene.further_objects)
    desc.further_objects.push_back({o.object, o.pose});
  Exposures out;
  out.scene = renderer.render(desc, scene.seed, key, render::kSceneExposure);
  out.empty = renderer.render({nullptr, scene.pose, image_camera}, scene.seed, key,
                              render::kEmptyTableExposure);
  return out;
}

// Visual servoing on one segmented region: the hand centre on the table under its centroid, the
// opening from its extent. Nothing found: the image centre (the table origin), no opening.
void servo_on(const render::Camera& camera, const Segmentation& segmentation,
              const std::vector<int>& region, Observation* obs) {
  obs->segmentation = segmentation;
  obs->camera = camera;
  double x = 0, y = 0;
  if (segmentation.found) {
    camera.pixel_to_table(segmentation.centroid_col, segmentation.centroid_row, &x, &y);
  }
  obs->hand_center_xy = {x, y};
  if (segmentation.found) obs->region_radius_m = region_radius_m(camera, region, {x, y});
}

// Around the region's farthest pixel: the features' finest filters reach a few pixels beyond an
// edge, and the region's rim may fall below the threshold.
constexpr double kWindowMarginPx = 4.0;

double window_radius_px(const Segmentation& segmentation, const std::vector<int>& region,
                        int width) {
  double farthest = 0;
  for (const int index : region) {
    const int col = index % width, row = index / width;
    farthest = std::max(
        farthest, std::hypot(col - segmentation.centroid_col, row - segmentation.centroid_row));
  }
  return farthest + kWindowMarginPx;
}

// What an observation keeps of its two exposures (after the grey image was taken from the
// scene's): the render time, the colour image and, with keep_labels, the renderer's labels.
void take_exposures(Exposures* img, bool keep_labels, Observation* obs) {
  obs->render_seconds = img->scene.seconds + img->empty.seconds;
  obs->rgb = std::move(img->scene.rgb);
  if (keep_labels) {
    obs->depth_mm = std::move(img->scene.depth_mm);
    obs->mask = std::move(img->scene.mask);
    obs->hit_id = std::move(img->scene.hit_id);
  }
}

}  // namespace

Observation observe(const render::Renderer& renderer, const TrialScene& scene,
                    const ServoOptions& options, bool keep_labels,
                    const std::optional<render::Camera>& image_camera) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  Exposures img = expose(renderer, scene, image_camera);
  Observation obs = observe_images(img.scene.rgb, img.empty.rgb,
                                   image_camera ? *image_camera : renderer.camera(), options);
  take_exposures(&img, keep_labels, &obs);
  return obs;
}

Observation observe_images(const Image8& scene_rgb, const Image8& empty_rgb,
                           const render::Camera& camera, const ServoOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  Observation obs;
  obs.grey = to_grey(scene_rgb);
  std::vector<int> region;
  const Segmentation segmentation =
      segment_by_difference(obs.grey, to_grey(empty_rgb), options.rule(), &region);
  servo_on(camera, segmentation, region, &obs);
  return obs;
}

size_t SceneObservation::bytes() const {
  size_t total = 0;
  for (const Observation& o : stages) total += o.bytes();
  return total;
}

namespace {

// The scene's objects in one list: 0 = scene.object, k = scene.further_objects[k - 1].
std::vector<SceneObject> scene_objects(const TrialScene& scene) {
  std::vector<SceneObject> all{{scene.object, scene.pose, scene.surface}};
  all.insert(all.end(), scene.further_objects.begin(), scene.further_objects.end());
  return all;
}

// The scene with only the objects `shown` (indices into scene_objects()), the first of them as
// TrialScene::object.
TrialScene with_objects(const TrialScene& scene, const std::vector<SceneObject>& all,
                        const std::vector<int>& shown, int first, int stage) {
  TrialScene out = scene;
  out.stage = stage;
  const SceneObject& main = all[static_cast<size_t>(first)];
  out.object = main.object;
  out.pose = main.pose;
  out.surface = main.surface;
  out.further_objects.clear();
  for (const int k : shown) {
    if (k != first) out.further_objects.push_back(all[static_cast<size_t>(k)]);
  }
  return out;
}

}  // namespace

Observation observe_stage(const render::Renderer& renderer, const TrialScene& shot,
                          const ServoOptions& options, GraspOrder order, bool keep_labels) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  const render::Camera& camera = renderer.camera();
  const std::vector<SceneObject> objects = scene_objects(shot);
  Exposures img = expose(renderer, shot, std::nullopt);
  Observation obs;
  obs.grey = to_grey(img.scene.rgb);
  const SegmentedImage regions = segment_regions(obs.grey, to_grey(img.empty.rgb), options.rule());
  const SegmentedRegion* grasped = nullptr;
  if (!regions.regions.empty()) {
    grasped =
        order == GraspOrder::kLargestFirst ? &regions.regions.front() : &regions.regions.back();
    servo_on(camera, grasped->stats, grasped->pixels, &obs);
    obs.window_radius_px = window_radius_px(grasped->stats, grasped->pixels, camera.width);
  } else {
    servo_on(camera, regions.none, {}, &obs);
  }
  // The object the grasp meets: the hit id most of the region's pixels show (hit id j + 1 is
  // object j of the shot), else the one nearest to the hand centre.
  std::vector<int> votes(objects.size() + 1, 0);
  if (grasped) {
    for (const int p : grasped->pixels) {
      const int hit = img.scene.hit_id.data[static_cast<size_t>(p)];
      if (hit > 0 && hit <= static_cast<int>(objects.size())) ++votes[static_cast<size_t>(hit)];
    }
  }
  int met = 0;
  int best_votes = 0;
  for (size_t j = 1; j < votes.size(); ++j) {
    if (votes[j] > best_votes) {
      best_votes = votes[j];
      met = static_cast<int>(j) - 1;
    }
  }
  if (best_votes == 0) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < objects.size(); ++j) {
      const Pose2D& p = objects[j].pose;
      const double d = std::hypot(p.x - obs.hand_center_xy.x(), p.y - obs.hand_center_xy.y());
      if (d < nearest) {
        nearest = d;
        met = static_cast<int>(j);
      }
    }
  }
  obs.on_table.resize(objects.size());
  for (size_t j = 0; j < objects.size(); ++j) obs.on_table[j] = static_cast<int>(j);
  obs.scene_object = met;
  take_exposures(&img, keep_labels, &obs);
  return obs;
}

SceneObservation observe_scene(const render::Renderer& renderer, const TrialScene& scene,
                               const ServoOptions& options, GraspOrder order, bool keep_labels) {
  SceneObservation out;
  if (scene.further_objects.empty()) {
    out.stages.push_back(observe(renderer, scene, options, keep_labels));
    return out;
  }
  const std::vector<SceneObject> all = scene_objects(scene);
  std::vector<int> left(all.size());
  for (size_t k = 0; k < all.size(); ++k) left[k] = static_cast<int>(k);
  for (int stage = 0; !left.empty(); ++stage) {
    Observation obs = observe_stage(renderer, with_objects(scene, all, left, left.front(), stage),
                                    options, order, keep_labels);
    // From the shot's objects (left, in order) to the scene's.
    const auto met = static_cast<size_t>(obs.scene_object);
    obs.scene_object = left[met];
    obs.on_table = left;
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(met));
    out.stages.push_back(std::move(obs));
  }
  return out;
}

TrialScene stage_scene(const TrialScene& scene, const Observation& obs, int stage) {
  if (scene.further_objects.empty()) return scene;
  return with_objects(scene, scene_objects(scene), obs.on_table, obs.scene_object, stage);
}

}  // namespace graspcue::trial
