#pragma once
// What the camera tells the loop about one scene: the overhead image and the hand centre found by
// visual servoing. Servoing uses only images: the object region is segmented by differencing the
// scene image against an image of the empty table taken once per scene (same sensor noise), and
// the hand is centred over the region's centroid. Neither the simulator's pose nor the renderer's
// mask is used.
#include <Eigen/Core>

#include "core/image.h"
#include "core/object.h"
#include "core/options.h"
#include "core/segmentation.h"
#include "render/renderer.h"

namespace graspcue::app {

struct ServoOptions {
  // A pixel belongs to the object when its grey difference from the empty table exceeds
  // max(min_diff, relative * (99th percentile of the differences)): the object differs strongly,
  // its soft shadow only a little.
  double relative = 0.35;
  double min_diff = 6.0;
  template <class V>
  void visit(V& v) {
    v.field("relative", relative,
            "segmentation threshold as a share of the 99th-percentile difference", 0.01, 1.0);
    v.field("min_diff", min_diff, "smallest grey difference that can count as object", 0.0, 255.0);
  }
  // The ranges of visit() (no rules between the two fields); false with *error naming the key.
  bool IsValid(std::string* error, const std::string& prefix = "servo.") const {
    return check_ranges(*this, prefix, error);
  }
};

// Largest 4-connected region of |grey - empty_grey| above the threshold (core/segmentation.h).
Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey,
                                   const ServoOptions& options);

struct Observation {
  Image8 rgb;  // the degraded overhead image
  ImageF grey;
  Segmentation segmentation;
  Eigen::Vector2d hand_center_xy = Eigen::Vector2d::Zero();  // table point under the centroid
  double render_seconds = 0;
};

// Renders the scene and the empty table with the same (seed, scene) noise and servos on the
// difference. When nothing is segmented the hand goes to the image centre (the table origin).
Observation observe_scene(const render::Renderer& renderer, const ObjectPtr& object,
                          const Pose2D& pose, uint64_t seed, uint64_t scene_index,
                          const ServoOptions& options);

}  // namespace graspcue::app
