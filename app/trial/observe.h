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
  // The "trial" key of every random stream of the grasp and the learning step: the index, and
  // the pass above bit 32 (so the first pass keeps the keys it always had).
  uint64_t key() const {
    return static_cast<uint64_t>(index) + (static_cast<uint64_t>(pass) << 32);
  }
  // Further objects in the image (datasets with several objects per scene; docs/datasets.md): they
  // are rendered (hit ids 2, 3, ...) but never grasped. Empty in every experiment.
  std::vector<render::PlacedObject> further_objects = {};
};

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
  double render_seconds = 0;
  // The renderer's labels of the scene image, kept only when observe() is asked to (datasets):
  // they are ground truth and never reach servoing, vision or learning.
  Image16 depth_mm;
  Image8 mask;
  Image16 hit_id;  // 0 = table, k = the scene's object k - 1 (render::RenderOutput::hit_id)

  size_t bytes() const;  // memory held by the images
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

}  // namespace graspcue::trial
