// `graspcue features`: a primitive's steered response at one pixel (--at), with whether matching
// can reach that pixel and the nearest pixel it can, the strength, location and orientation of a
// feature on an image (--match), or a learned model's recommendation on an image with its whole
// configuration (--model). CONTRACT.md fixes the outputs.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "app/command.h"
#include "app/lib/json_file.h"
#include "app/trial/perceive.h"
#include "core/errors.h"
#include "core/image.h"
#include "learning/learner.h"
#include "render/renderer.h"
#include "vision/vision.h"

namespace graspcue::app {
namespace {

struct FeaturesArgs {
  std::string image;
  std::string at;
  std::string kind;
  std::string match;
  std::string model;
  std::string empty;
  int fingers = 0;
  bool json = false;
};

// "X,Y" with two integers.
void parse_pixel(const std::string& text, int* x, int* y) {
  const auto comma = text.find(',');
  auto parse_int = [&](const std::string& s) {
    size_t used = 0;
    long v = 0;
    try {
      v = std::stol(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size() || v < -1000000 || v > 1000000) {
      throw BadInput("--at: '" + text + "' is not a pixel X,Y (two integers: column, row)");
    }
    return static_cast<int>(v);
  };
  if (comma == std::string::npos)
    throw BadInput("--at: '" + text + "' is not a pixel X,Y (two integers: column, row)");
  *x = parse_int(text.substr(0, comma));
  *y = parse_int(text.substr(comma + 1));
}

// The feature of a --match file.
vision::Feature read_feature(const std::string& path) {
  const nlohmann::json j = read_json_file(path, "--match");
  try {
    return vision::Feature::from_json(j);
  } catch (const BadInput& e) {
    throw BadInput("--match: " + path + ": " + e.what());
  }
}

// --at: the primitive response at pixel (x, y), with a warning when the pixel is not salient.
nlohmann::json response_json(const vision::ImagePlanes& planes, int x, int y,
                             vision::PrimitiveKind kind) {
  nlohmann::json out;
  double theta = 0;
  const std::vector<float> v = vision::response_at(planes, x, y, kind, &theta);
  nlohmann::json vec = nlohmann::json::array();
  for (float f : v) vec.push_back(static_cast<double>(f));
  out = {{"kind", vision::kind_name(kind)}, {"vector", vec}, {"orientation_deg", theta}};
  // Matching scans salient pixels only: a feature taken elsewhere does not reach strength 1
  // on this image. Not bad input (exit 0), but worth a line naming where to take it instead.
  const bool salient = planes.is_salient(y * planes.width() + x);
  const auto nearest = vision::nearest_salient(planes, x, y);
  out["salient"] = salient;
  out["nearest_salient"] =
      nearest ? nlohmann::json::array({nearest->first, nearest->second}) : nlohmann::json(nullptr);
  if (!salient) {
    const std::string pixel = "(" + std::to_string(x) + ", " + std::to_string(y) + ")";
    std::cerr << "features: warning: pixel " << pixel
              << " is not salient: matching scans salient pixels only, so a feature taken "
                 "there does not reach strength 1 on this image; "
              << (nearest ? "the nearest salient pixel is (" + std::to_string(nearest->first) +
                                ", " + std::to_string(nearest->second) + ")"
                          : std::string("the image has no salient pixel"))
              << "\n";
  }
  return out;
}

// --match: the feature's best match on the image.
nlohmann::json match_json(const vision::Feature& feature, const vision::ImagePlanes& planes,
                          const vision::VisionOptions& options) {
  nlohmann::json out;
  const vision::Match m = vision::evaluate(feature, planes, options);
  out["strength"] = m.strength;
  if (m.found) {
    out["location"] = {static_cast<int>(m.x), static_cast<int>(m.y)};
    out["orientation_deg"] = m.orientation_deg;
  } else {  // nothing to evaluate (no salient pixel): no location, no orientation
    out["location"] = nullptr;
    out["orientation_deg"] = nullptr;
  }
  return out;
}

// --model: a learner's model file (the JSON Learner::save writes, or a run's checkpoint, which
// holds one under "learner").
learning::Learner read_model(const std::string& path) {
  nlohmann::json j = read_json_file(path, "--model");
  if (j.is_object() && j.contains("learner")) j = j["learner"];
  const std::string what = "--model: " + path;
  return learning::Learner::from_json(j, learning::Learner::stored_options(j, what), what);
}

// --model: the model's recommendation on the image (docs/learning.md, "The configuration"). The
// matches are mapped onto the table through the renderer's default straight-down camera at the
// image's size, as `graspcue render` takes it.
nlohmann::json model_json(const learning::Learner& learner, int fingers,
                          const vision::ImagePlanes& planes, const vision::VisionOptions& options,
                          const Image8& image, const std::string& image_path,
                          const std::optional<Image8>& empty) {
  render::RenderOptions ro;
  ro.width = image.width;
  ro.height = image.height;
  std::string why;
  if (!ro.IsValid(&why, "render.")) {
    throw BadInput("--image: " + image_path + ": a " + std::to_string(image.width) + " x " +
                   std::to_string(image.height) + " image does not fit the default camera (" + why +
                   ")");
  }
  // With --empty the region is segmented and servoed on as in a trial (the anchor of a model with
  // learning.configuration_anchor = "region"); without it only the camera is known.
  trial::Observation obs;
  if (empty) {
    obs = trial::observe_images(image, *empty, render::Camera(ro), trial::ServoOptions{});
  } else {
    obs.camera = render::Camera(ro);
  }
  const learning::FingerModel& model = learner.model(fingers);
  trial::FeatureStore store;
  store.sync(model);
  const trial::ModelResponses responses = trial::respond(store, planes, options);
  // Without the empty table there is no segmentation here, so a model anchored at the region
  // (learning.configuration_anchor = "region") gives no configuration, only the orientation.
  const learning::Recommendation rec =
      model.recommend(responses.for_learner(&obs, model.options().configuration_anchor));
  nlohmann::json out;
  out["fingers"] = fingers;
  out["features"] = model.num_features();
  if (empty) {
    out["servo_xy_m"] =
        obs.segmentation.found
            ? nlohmann::json::array({obs.hand_center_xy.x(), obs.hand_center_xy.y()})
            : nlohmann::json(nullptr);
  }
  if (!rec.has_value) {
    out["recommendation"] = nullptr;
    return out;
  }
  nlohmann::json r;
  r["feature_id"] = rec.feature_id;
  r["theta_hand_deg"] = rec.theta_hand_deg;
  r["mode"] = rec.mode;
  r["kappa"] = rec.kappa;
  r["ksd"] = rec.ksd;
  const vision::Match& m = responses.matches.at(rec.feature_id);
  r["location"] = {static_cast<int>(m.x), static_cast<int>(m.y)};
  r["orientation_deg"] = m.orientation_deg;
  if (rec.has_configuration) {
    const learning::GraspConfiguration& c = rec.configuration;
    double u = 0, v = 0;
    obs.camera->project(c.hand_x_m, c.hand_y_m, 0.0, &u, &v);
    r["configuration"] = {{"hand_xy_m", {c.hand_x_m, c.hand_y_m}},
                          {"hand_px", {u, v}},
                          {"finger_azimuths_deg", c.finger_azimuths_deg}};
  } else {
    r["configuration"] = nullptr;
  }
  out["recommendation"] = r;
  return out;
}

void add_features(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "features",
      "Primitive response at a pixel (--at), a feature's match on an image (--match), or a "
      "learned model's recommendation on an image (--model)");
  auto opts = std::make_shared<FeaturesArgs>();
  sub->add_option("--image", opts->image, "grey or colour image (PNG, JPEG, ...)")->required();
  sub->add_option("--at", opts->at, "pixel X,Y (column, row; row 0 at the top)");
  sub->add_option("--kind", opts->kind, "edgel or texel (with --at)");
  sub->add_option("--match", opts->match,
                  "feature JSON (from features --at --json, or a model's feature)");
  sub->add_option("--model", opts->model,
                  "a learned model (a run's .state/train-foldK.json, or a saved learner)");
  sub->add_option("--fingers", opts->fingers, "which of the model's finger counts (2 or 3)");
  sub->add_option("--empty", opts->empty,
                  "with --model: the empty table's image, to segment the object and servo on it "
                  "as a trial does (the anchor of a region-anchored model)");
  sub->add_flag("--json", opts->json, "print one JSON object on stdout");
  sub->callback([opts] {
    const bool at = !opts->at.empty(), match = !opts->match.empty(),
               with_model = !opts->model.empty();
    if (int{at} + int{match} + int{with_model} != 1) {
      throw BadInput(
          "features: give exactly one of --at X,Y, --match FEATURE.json and --model MODEL.json");
    }
    if (with_model && opts->fingers != 2 && opts->fingers != 3) {
      throw BadInput("--fingers: required with --model, 2 or 3 (got " +
                     std::to_string(opts->fingers) + ")");
    }
    if (!with_model && opts->fingers != 0) {
      throw BadInput("--fingers: only applies to --model");
    }
    if (!with_model && !opts->empty.empty()) {
      throw BadInput("--empty: only applies to --model");
    }
    vision::PrimitiveKind kind = vision::PrimitiveKind::kTexel;
    int x = 0, y = 0;
    vision::Feature feature;
    if (at) {
      if (opts->kind.empty()) throw BadInput("--kind: required with --at (edgel or texel)");
      kind = vision::parse_kind(opts->kind, "--kind");
      parse_pixel(opts->at, &x, &y);
    } else if (!opts->kind.empty()) {
      throw BadInput("--kind: only applies to --at (a feature file names its kinds)");
    }
    if (match) feature = read_feature(opts->match);
    std::optional<learning::Learner> learner;
    if (with_model) learner = read_model(opts->model);
    const Image8 image = read_image8(opts->image, "--image", 1);
    std::optional<Image8> empty;
    if (!opts->empty.empty()) {
      empty = read_image8(opts->empty, "--empty", 1);
      if (empty->width != image.width || empty->height != image.height) {
        throw BadInput("--empty: " + opts->empty + " is " + std::to_string(empty->width) + " x " +
                       std::to_string(empty->height) + ", the --image " +
                       std::to_string(image.width) + " x " + std::to_string(image.height));
      }
    }
    const vision::VisionOptions options;
    if (at && (x < 0 || y < 0 || x >= image.width || y >= image.height)) {
      throw BadInput("--at: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                     ") is outside the " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " image " + opts->image);
    }
    const vision::ImagePlanes planes = vision::compute_planes(to_grey(image), options);
    const nlohmann::json out =
        at      ? response_json(planes, x, y, kind)
        : match ? match_json(feature, planes, options)
                : model_json(*learner, opts->fingers, planes, options, image, opts->image, empty);
    emit_result(out, opts->json);
  });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_features);
}  // namespace graspcue::app
