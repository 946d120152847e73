#pragma once
// The [dataset] section: what `graspcue dataset` writes and the per-image camera variety
// (docs/datasets.md). Experiments never use the camera keys (run_experiment refuses them).
#include <algorithm>
#include <string>
#include <vector>

#include "core/options.h"

namespace graspcue::app {

struct DatasetOptions {
  // Output formats: "coco" (images/, depth/, masks/, instances/, coco.json) and "bop"
  // (bop/train_pbr/000000/ and bop/models/); labels.csv and manifest.json always.
  std::vector<std::string> format = {"coco", "bop"};
  // Per-image camera: tilt away from straight down and yaw about the vertical, each drawn
  // uniformly in [min, max] from Rng(seed, image, kDatasetCamera) (docs/rendering.md, "Camera").
  // Zero (the default) is the straight-down camera of every experiment.
  double camera_tilt_min_deg = 0.0;
  double camera_tilt_max_deg = 0.0;
  double camera_yaw_min_deg = 0.0;
  double camera_yaw_max_deg = 0.0;
  // The native grasps of every one-object image (their columns in labels.csv); false: images and
  // labels only, the grasp columns empty (an image with several objects is never grasped).
  bool grasps = true;

  // The supported tilt: up to 45 degrees the whole image still sees the table at the default
  // field of view, and the light still shines on what the camera sees.
  static constexpr double kMaxTiltDeg = 45.0;

  template <class V>
  void visit(V& v) {
    v.field("format", format, "dataset output formats: \"coco\", \"bop\" (one or both)",
            {"coco", "bop"}, 1);
    v.field("camera_tilt_min_deg", camera_tilt_min_deg,
            "dataset camera tilt from straight down, lower end of the per-image range (degrees)",
            0.0, kMaxTiltDeg);
    v.field("camera_tilt_max_deg", camera_tilt_max_deg,
            "dataset camera tilt from straight down, upper end of the per-image range (degrees)",
            0.0, kMaxTiltDeg);
    v.field("camera_yaw_min_deg", camera_yaw_min_deg,
            "dataset camera yaw about the vertical, lower end of the per-image range (degrees)",
            -360.0, 360.0);
    v.field("camera_yaw_max_deg", camera_yaw_max_deg,
            "dataset camera yaw about the vertical, upper end of the per-image range (degrees)",
            -360.0, 360.0);
    v.field("grasps", grasps,
            "simulate the native grasps of every one-object image (false: images and labels only)");
  }

  bool wants(const std::string& name) const {
    return std::find(format.begin(), format.end(), name) != format.end();
  }
  // Whether any image can get a camera other than the straight-down one.
  bool varies_camera() const {
    return camera_tilt_min_deg != 0.0 || camera_tilt_max_deg != 0.0 || camera_yaw_min_deg != 0.0 ||
           camera_yaw_max_deg != 0.0;
  }

  // The ranges of visit(), each range's min <= max, no format twice; false with *error naming
  // the key.
  bool IsValid(std::string* error, const std::string& prefix = "dataset.") const {
    if (!check_ranges(*this, prefix, error)) return false;
    auto fail = [&](const std::string& what) {
      if (error) *error = what;
      return false;
    };
    if (camera_tilt_min_deg > camera_tilt_max_deg) {
      return fail(prefix + "camera_tilt_max_deg: " + option_value_text(camera_tilt_max_deg) +
                  " is below " + prefix +
                  "camera_tilt_min_deg = " + option_value_text(camera_tilt_min_deg));
    }
    if (camera_yaw_min_deg > camera_yaw_max_deg) {
      return fail(prefix + "camera_yaw_max_deg: " + option_value_text(camera_yaw_max_deg) +
                  " is below " + prefix +
                  "camera_yaw_min_deg = " + option_value_text(camera_yaw_min_deg));
    }
    for (size_t i = 0; i < format.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (format[i] == format[j]) {
          return fail(prefix + "format: \"" + format[i] + "\" is listed twice");
        }
      }
    }
    return true;
  }
};

}  // namespace graspcue::app
