// Validation of the experiment configuration (docs/configuration.md, "Validation"): the range
// and choice of one key, and the rules between keys (ExperimentConfig::IsValid).
#include <algorithm>
#include <cmath>
#include <string>

#include "app/lib/config.h"
#include "app/lib/config_parts.h"
#include "core/errors.h"

namespace graspcue::app {

namespace config_parts {

[[noreturn]] void bad(const std::string& origin, const std::string& key, const std::string& what) {
  throw BadInput(origin + ": key '" + key + "' " + what);
}

void check_range(const std::string& origin, const FieldInfo& f, double v, const std::string& text) {
  if (v < f.lo || v > f.hi) {
    std::string lo = std::holds_alternative<double*>(f.ref) ? format_double(f.lo)
                                                            : std::to_string(int64_t(f.lo));
    std::string hi = std::holds_alternative<double*>(f.ref) ? format_double(f.hi)
                                                            : std::to_string(int64_t(f.hi));
    bad(origin, f.key, "= " + text + " is out of range [" + lo + ", " + hi + "]");
  }
}

void check_choice(const std::string& origin, const FieldInfo& f, const std::string& v) {
  if (f.choices.empty()) return;
  if (std::find(f.choices.begin(), f.choices.end(), v) == f.choices.end()) {
    bad(origin, f.key, "= \"" + v + "\" is not one of: " + join(f.choices));
  }
}

}  // namespace config_parts

bool ExperimentConfig::IsValid(std::string* error) const {
  if (!check_ranges(*this, "", error) || !render.IsValid(error) || !grasp.IsValid(error) ||
      !servo.IsValid(error) || !vision.IsValid(error) || !learning.IsValid(error) ||
      !dataset.IsValid(error)) {
    return false;
  }
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  // A tilted dataset camera must still see the table in every pixel: the ray to the image
  // corner farthest from the principal point leaves the axis by `corner`, so the tilt plus it
  // stays at most 80 degrees from straight down.
  {
    const double f = render.width * render.camera_height_m / render.view_width_m;
    const double du = 0.5 * render.width + std::fabs(render.principal_dx_px);
    const double dv = 0.5 * render.height + std::fabs(render.principal_dy_px);
    const double corner = std::atan(std::hypot(du, dv) / f) * 180.0 / 3.14159265358979323846;
    if (dataset.camera_tilt_max_deg + corner > 80.0) {
      return fail("dataset.camera_tilt_max_deg: " + option_value_text(dataset.camera_tilt_max_deg) +
                  " degrees plus the view's " + option_value_text(std::round(corner * 10) / 10) +
                  " degrees from the axis to the image corner is above 80: the table would leave "
                  "the view");
    }
  }
  for (const PolygonSpec& p : scene.polygons) {
    const auto n = std::count(scene.objects.begin(), scene.objects.end(), p.name);
    if (n != 1) {
      return fail("scene.objects: the polygon \"" + p.name +
                  "\" must be listed exactly once, not " + std::to_string(n) + " times");
    }
  }
  const auto& ctrls = compare.controllers;
  for (size_t i = 0; i < ctrls.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (ctrls[i] == ctrls[j]) {
        return fail("compare.controllers: \"" + to_string(ctrls[i]) + "\" is listed twice");
      }
    }
  }
  // A native run grasps with the native controllers only: without one it would run nothing.
  if (kind == ExperimentKind::kNative && std::find_if(ctrls.begin(), ctrls.end(), [](Controller c) {
                                           return c != Controller::kVision;
                                         }) == ctrls.end()) {
    return fail("compare.controllers: kind = \"native\" needs native2 or native3 in the list");
  }
  // The learning-curve and test-outlier keys shape a cross-validation's folds.
  const CrossvalOptions defaults;
  if (kind != ExperimentKind::kCrossval) {
    if (crossval.train_scenes != defaults.train_scenes) {
      return fail("crossval.train_scenes: needs kind = \"crossval\"");
    }
    if (crossval.train_passes != defaults.train_passes) {
      return fail("crossval.train_passes: needs kind = \"crossval\"");
    }
    if (crossval.test_outliers != defaults.test_outliers) {
      return fail("crossval.test_outliers: needs kind = \"crossval\"");
    }
  }
  return true;
}

}  // namespace graspcue::app
