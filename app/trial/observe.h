#pragma once
// Stage 1 of a trial, observe: the overhead image of the scene and visual servoing. The object
// region is segmented by differencing the scene image against an image of the empty table, and the
// hand is centred over the region's centroid (docs/architecture.md, "One trial"). Neither the
// simulator's pose nor the renderer's mask is used.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/object.h"
#include "core/options.h"
#include "core/segmentation.h"
#include "render/renderer.h"

namespace graspcue::physics {
class ObjectSurface;
}

namespace graspcue::trial {

// A further object of a scene with several objects: rendered beside the grasped one and, in the
// grasp's world, a fixed obstacle (physics::GraspObstacle).
struct SceneObject {
  ObjectPtr object;
  Pose2D pose;
  std::shared_ptr<const physics::ObjectSurface> surface;  // null: not grasped (datasets)
};

// One scene of a run: the object at its pose, and the keys of every random stream it uses.
struct TrialScene {
  uint64_t seed = 1;  // the run's master seed
  int index = 0;      // the scene's index in its run
  ObjectPtr object;
  Pose2D pose;
  // The object's simulated surface, built once per run (physics::build_object_surface); null: the
  // grasp builds its own.
  std::shared_ptr<const physics::ObjectSurface> surface;
  // A training stream's pass over the scene (crossval.train_passes; 0 = the first). A later pass
  // grasps the same image again with draws of its own.
  int pass = 0;
  // In a scene with several objects, the grasp's place in the scene's sequence (0 = the first;
  // each later one is a new image of what is left, observe_scene()).
  int stage = 0;
  // The "trial" key of the images: the index, and the stage above bit 40 (so a scene's first
  // image keeps the keys it always had).
  uint64_t image_key() const {
    return static_cast<uint64_t>(index) + (static_cast<uint64_t>(stage) << 40);
  }
  // The "trial" key of every random stream of the grasp and the learning step: the image's key,
  // and the pass above bit 32.
  uint64_t key() const { return image_key() + (static_cast<uint64_t>(pass) << 32); }
  // Further objects on the table (scene.objects_per_scene > 1; docs/datasets.md, docs/physics.md
  // "Grasping in clutter"): rendered (hit ids 2, 3, ...) and fixed obstacles of the grasp.
  std::vector<SceneObject> further_objects = {};
};

// Which region of an image with several objects is grasped first (scene.grasp_order).
enum class GraspOrder { kLargestFirst, kSmallestFirst };

struct ServoOptions {
  // A pixel belongs to the object when its grey difference from the empty table exceeds
  // max(min_diff, relative * (99th percentile of the differences), noise_sigmas * the difference's
  // noise): the object differs strongly, its soft shadow only a little, and the two exposures'
  // independent noise must not count. The largest such region is the object if it has at least
  // min_pixels pixels (docs/physics.md, "Segmentation by differencing").
  double relative = 0.35;
  double min_diff = 6.0;
  double noise_sigmas = 4.0;
  int min_pixels = 30;
  template <class V>
  void visit(V& v) {
    v.field("relative", relative,
            "segmentation threshold as a share of the 99th-percentile difference", 0.01, 1.0);
    v.field("min_diff", min_diff, "smallest grey difference that can count as object", 0.0, 255.0);
    v.field("noise_sigmas", noise_sigmas,
            "segmentation threshold at least this many noise stds of the difference", 0.0, 20.0);
    v.field("min_pixels", min_pixels, "smallest region (pixels) that can be the object", 1,
            1000000);
  }
  // The ranges of visit() (no rules between the fields); false with *error naming the key.
  bool IsValid(std::string* error, const std::string& prefix = "servo.") const {
    return check_ranges(*this, prefix, error);
  }
  SegmentationRule rule() const { return {relative, min_diff, noise_sigmas, min_pixels}; }
};

struct Observation {
  Image8 rgb;  // the degraded overhead image
  ImageF grey;
  Segmentation segmentation;
  Eigen::Vector2d hand_center_xy = Eigen::Vector2d::Zero();  // table point under the centroid
  // The segmented region's extent on the table (m): the largest distance from hand_center_xy to
  // the table point under a pixel of the region, plus one pixel's diagonal on the table (the
  // farthest pixel's own area, and a rim pixel the threshold may drop at a blurred edge). Empty
  // when nothing was segmented. The hand opens to it (act.h): docs/physics.md, "The scene".
  std::optional<double> region_radius_m;
  // The camera the image was servoed through: it maps a feature's match onto the table (the
  // configuration record, learning/configuration.h).
  std::optional<render::Camera> camera;
  double render_seconds = 0;
  // Scenes with several objects (observe_scene()): the radius (pixels) around the region's centroid
  // within which the features are evaluated (perceive()); empty for a scene with one object, whose
  // features are evaluated over the whole image.
  std::optional<double> window_radius_px;
  // The world's side of a scene with several objects, for the simulator and the scorer only: the
  // objects in this image (indices into the scene's objects, 0 = TrialScene::object, k = its
  // further_objects[k - 1]) and the one the grasp meets (the object most of the grasped region's
  // pixels show; stage_scene()).
  std::vector<int> on_table = {0};
  int scene_object = 0;
  // The renderer's labels of the scene image, kept only when observe() is asked to (datasets):
  // they are ground truth and never reach servoing, vision or learning.
  Image16 depth_mm;
  Image8 mask;
  Image16 hit_id;  // 0 = table, k = the scene's object k - 1 (render::RenderOutput::hit_id)

  size_t bytes() const;  // memory held by the images
};

// The images of one scene, one per grasp: a scene with one object has one; a scene with N objects
// has N, each taken after the previous grasp's object was lifted away.
struct SceneObservation {
  std::vector<Observation> stages;
  size_t bytes() const;
};

// The extent of a segmented region (pixel indices row * width + col) around centre_xy, as
// Observation::region_radius_m defines it.
double region_radius_m(const render::Camera& camera, const std::vector<int>& region,
                       const Eigen::Vector2d& centre_xy);

// Renders the scene and the empty table as two exposures of the same (seed, scene), each with its
// own path samples and sensor noise, and servos on the difference. When nothing is segmented the
// hand goes to the image centre (the table origin) and region_radius_m stays empty. A dataset may
// photograph the scene with another camera (`image_camera`, both exposures; servoing then maps
// the image through it); empty = the renderer's straight-down camera, as every experiment.
Observation observe(const render::Renderer& renderer, const TrialScene& scene,
                    const ServoOptions& options, bool keep_labels = false,
                    const std::optional<render::Camera>& image_camera = std::nullopt);

// The servoing of observe() on two given images of the same size (the scene and the empty table,
// RGB or grey), mapped through `camera`: what `graspcue features --model --empty` sees.
Observation observe_images(const Image8& scene_rgb, const Image8& empty_rgb,
                           const render::Camera& camera, const ServoOptions& options);

// Every image of a scene (docs/physics.md, "Grasping in clutter"). With no further objects it is
// observe() once. With further objects, stage k images the objects still on the table (two fresh
// exposures keyed by TrialScene::image_key()), segments every region, and takes the largest (or
// smallest) as the grasp's: the hand centre and opening come from that region, the features are
// evaluated within its window, and the object most of its pixels show (the renderer's hit ids:
// the world's side, never the controller's) is lifted away before stage k + 1. When nothing is
// segmented, the object nearest to the image centre is the one met.
SceneObservation observe_scene(const render::Renderer& renderer, const TrialScene& scene,
                               const ServoOptions& options, GraspOrder order,
                               bool keep_labels = false);

// One image of observe_scene(): the objects of `shot` (its TrialScene::object and further
// objects, all still on the table) photographed as image shot.stage, its grasped region chosen,
// servoed on and windowed; on_table and scene_object index the shot's objects (0 = its object).
Observation observe_stage(const render::Renderer& renderer, const TrialScene& shot,
                          const ServoOptions& options, GraspOrder order, bool keep_labels = false);

// The scene as stage `stage` of observe_scene() meets it: the object obs.scene_object at its pose,
// the other objects of obs.on_table as further objects.
TrialScene stage_scene(const TrialScene& scene, const Observation& obs, int stage);

}  // namespace graspcue::trial
