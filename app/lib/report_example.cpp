// The example images of report.html: a test scene re-rendered through the trial's observe and
// perceive stages, with the recommending feature drawn where it matched.
#include <array>
#include <cctype>
#include <cmath>
#include <memory>

#include "app/lib/report_parts.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "render/renderer.h"
#include "vision/features.h"
#include "vision/planes.h"

namespace graspcue::app::report_parts {
namespace fs = std::filesystem;

namespace {

// Draws a filled disc / a line into an RGB image (clipped).
void put(Image8& img, int x, int y, const std::array<uint8_t, 3>& c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  for (int k = 0; k < 3; ++k) img.at(x, y, k) = c[k];
}
void disc(Image8& img, double cx, double cy, double r, const std::array<uint8_t, 3>& c) {
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r) + 1; ++y) {
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r) + 1; ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) put(img, x, y, c);
    }
  }
}
void line(Image8& img, double x0, double y0, double x1, double y1,
          const std::array<uint8_t, 3>& c) {
  const int n = static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) * 2)) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    put(img, static_cast<int>(std::lround(x0 + t * (x1 - x0))),
        static_cast<int>(std::lround(y0 + t * (y1 - y0))), c);
  }
}

// The recommended hand (docs/learning.md, "The configuration"), when the row has one: the palm
// axis at the servoing centre plus the recommended offset (white ring) and a 3 cm line along each
// recommended finger azimuth (white; the thumb's ends in a disc), all projected through the
// servoing camera. Returns whether it drew one.
bool draw_recommended_hand(const TrialRecord& r, const trial::Observation& obs, Image8* img) {
  if (!r.recommended_offset_x_m || !r.recommended_offset_y_m || !obs.camera) return false;
  const double hx = obs.hand_center_xy.x() + *r.recommended_offset_x_m;
  const double hy = obs.hand_center_xy.y() + *r.recommended_offset_y_m;
  double u = 0, v = 0;
  obs.camera->project(hx, hy, 0.0, &u, &v);
  const std::array<uint8_t, 3> white = {255, 255, 255};
  for (size_t k = 0; k < r.recommended_azimuth_deg.size(); ++k) {
    if (!r.recommended_azimuth_deg[k]) continue;
    const double a = deg_to_rad(*r.recommended_azimuth_deg[k]);
    double fu = 0, fv = 0;
    obs.camera->project(hx + 0.03 * std::cos(a), hy + 0.03 * std::sin(a), 0.0, &fu, &fv);
    line(*img, u, v, fu, fv, white);
    if (k == 0) disc(*img, fu, fv, 2.5, white);
  }
  for (int i = 0; i < 48; ++i) {  // a ring of radius 5 px
    const double t = 2 * kPi * i / 48;
    put(*img, static_cast<int>(std::lround(u + 5 * std::cos(t))),
        static_cast<int>(std::lround(v + 5 * std::sin(t))), white);
  }
  return true;
}

// The first evaluated vision grasp of `object` that followed a recommendation, re-rendered with
// the recommending feature drawn where it matched: its first primitive (yellow disc), its
// orientation theta_f (yellow line; image angles have y up), its other parts (cyan), the
// recommended thumb direction from the feature (red), and the recommended hand when the row has a
// configuration (white). Returns false when there is none.
bool example_image(const ExperimentConfig& config, const std::vector<TrialRecord>& records,
                   const std::map<int, nlohmann::json>& models, const std::string& object,
                   Image8* out, std::string* caption) {
  // Made on first need, once per call: the object (a mesh is imported only then) and the camera.
  ObjectPtr obj;
  std::unique_ptr<render::Renderer> renderer;
  for (const auto& r : records) {
    if (!is_evaluated(config, r) || r.object != object || !r.recommended_orientation_deg ||
        r.feature_id < 0)
      continue;
    // In a scene with several objects only its last grasp's image (the object alone on the table)
    // can be re-rendered from the row (docs/physics.md, "Grasping in clutter").
    const int last_grasp = config.scene.objects_per_scene - 1;
    if (r.scene_grasp != last_grasp) continue;
    auto mit = models.find(r.fold);
    if (mit == models.end()) continue;
    const nlohmann::json* def = nullptr;
    for (const auto& m : mit->second["models"]) {
      if (m["fingers"].get<int>() != r.fingers) continue;
      for (const auto& f : m["features"]) {
        if (f["id"].get<int>() == r.feature_id) def = &f["definition"];
      }
    }
    if (!def) continue;
    const vision::Feature feature = vision::Feature::from_json(*def);
    if (!obj) {
      obj = resolve_scene_object(config, object);
      renderer = std::make_unique<render::Renderer>(config.render);
    }
    Pose2D pose{r.object_x_m, r.object_y_m, r.object_yaw_deg};
    trial::TrialScene scene{static_cast<uint64_t>(config.seed), r.trial, obj, pose, nullptr};
    scene.stage = r.scene_grasp;
    const trial::Observation obs =
        last_grasp == 0
            ? trial::observe(*renderer, scene, config.servo)
            : trial::observe_stage(*renderer, scene, config.servo, config.scene.grasp_order);
    const vision::ImagePlanes planes = trial::perceive(obs, config.vision);
    const vision::Match m = vision::evaluate(feature, planes, config.vision);
    if (!m.found) continue;
    *out = obs.rgb;
    const double th = deg_to_rad(m.orientation_deg);
    for (size_t j = 1; j < feature.parts.size(); ++j) {
      const auto& part = feature.parts[j];
      const double a = th + deg_to_rad(part.phi_deg);
      const double px = m.x + part.d_px * std::cos(a), py = m.y - part.d_px * std::sin(a);
      line(*out, m.x, m.y, px, py, {0, 200, 255});
      disc(*out, px, py, 2.5, {0, 200, 255});
    }
    line(*out, m.x, m.y, m.x + 22 * std::cos(th), m.y - 22 * std::sin(th), {255, 230, 0});
    const double hand = deg_to_rad(*r.recommended_orientation_deg);
    line(*out, m.x, m.y, m.x + 30 * std::cos(hand), m.y - 30 * std::sin(hand), {255, 40, 40});
    disc(*out, m.x, m.y, 3.5, {255, 230, 0});
    const bool drew_hand = draw_recommended_hand(r, obs, out);
    *caption =
        "Test scene " + std::to_string(r.trial) +
        (last_grasp > 0 ? ", its last grasp (the object alone on the table)" : "") + " (" + object +
        ", yaw " + fmt(r.object_yaw_deg, 1) + " deg, " + std::to_string(r.fingers) +
        " fingers): feature " + std::to_string(r.feature_id) + " of order " +
        std::to_string(feature.order()) + " matched with strength " + fmt(m.strength, 3) +
        " at orientation " + fmt(m.orientation_deg, 1) +
        " deg (yellow; other parts cyan); the red line is the "
        "recommended thumb direction, " +
        fmt(*r.recommended_orientation_deg, 1) + " deg; the grasp ended at " +
        fmt(r.final_orientation_deg, 1) + " deg." +
        (drew_hand
             ? " White: the recommended hand, its palm axis (ring) " +
                   fmt(1000 * std::hypot(*r.recommended_offset_x_m, *r.recommended_offset_y_m), 1) +
                   " mm from the servoing centre and its fingers' directions (3 cm "
                   "lines, the thumb's ending in a disc)."
             : std::string());
    return true;
  }
  return false;
}

}  // namespace

std::vector<Plot> write_examples(const fs::path& plots, const ExperimentConfig& config,
                                 const std::vector<TrialRecord>& records,
                                 const std::map<int, nlohmann::json>& models,
                                 std::vector<std::string>& written) {
  std::vector<Plot> examples;
  for (const std::string& obj : config.scene.objects) {
    Image8 img;
    std::string caption;
    if (!example_image(config, records, models, obj, &img, &caption)) continue;
    std::string tag = obj;
    for (char& ch : tag) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    }
    const std::string name = "example_" + tag + ".png";
    write_file_atomic(plots / name, encode_png(img));
    written.push_back("plots/" + name);
    examples.push_back({name, "Example: " + obj, caption});
  }
  return examples;
}

}  // namespace graspcue::app::report_parts
