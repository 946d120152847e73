#pragma once
// Primitive and compound features (paper section 3, docs/features.md): definition, JSON form,
// matching against the planes of an image, sampling and expansion. Features are plain data; the
// learner treats them as opaque and stores them through to_json()/from_json().
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/rng.h"
#include "vision/options.h"
#include "vision/planes.h"

namespace graspcue::vision {

const char* kind_name(PrimitiveKind kind);
// "edgel" or "texel"; throws BadInput naming `what` otherwise.
PrimitiveKind parse_kind(const std::string& name, const std::string& what);

// A pattern vector steered to its own orientation: 2 numbers (edgel) or 18 (texel).
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kTexel;
  std::vector<float> pattern;
};

// A primitive (order 1) or a compound (order 2..): parts[0] sits at the match location l with the
// local orientation theta0 = theta_l; part j >= 1 is expected at
//   x_j = l + d_px (cos(theta0 + phi_deg), sin(theta0 + phi_deg))   (image axes, y up)
// with orientation theta0 + psi_deg, and is compared there with its vector steered to that
// expected orientation. parts[0]'s d_px, phi_deg, psi_deg are 0.
struct Feature {
  struct Part {
    Primitive prim;
    double d_px = 0, phi_deg = 0, psi_deg = 0;
  };
  std::vector<Part> parts;

  int order() const { return static_cast<int>(parts.size()); }
  // Order 1: {"kind", "vector"}; order >= 2: {"order", "parts": [{"kind", "vector", "d_px",
  // "phi_deg", "psi_deg"}, ...]}. docs/features.md documents the format.
  nlohmann::json to_json() const;
  // Accepts both forms above (and the output of `features --at --json`, whose "orientation_deg"
  // is ignored). Throws BadInput("feature: ...") when malformed.
  static Feature from_json(const nlohmann::json& j);
  static Feature primitive(PrimitiveKind kind, std::vector<float> pattern);
};

// Where and how strongly a feature is present. x, y are the pixel (column, row) of parts[0].
struct Match {
  double strength = 0;
  double x = 0, y = 0;
  double orientation_deg = 0;  // theta_f = theta_l at the location, [0, 360)
  bool found = false;          // false when the image has no pixel to evaluate
};

// s_f = max over the evaluation pixels of s_f(l); ties go to the first pixel in row-major order,
// so the result is a pure function of (feature, planes, options).
Match evaluate(const Feature& feature, const ImagePlanes& planes, const VisionOptions& options);
// The same for a whole model, in parallel (TBB) over blocks of features; identical results for
// any thread count.
std::vector<Match> evaluate_all(const std::vector<Feature>& features, const ImagePlanes& planes,
                                const VisionOptions& options);
// s_f(l) at one pixel (any pixel inside, salient or not), with theta_l there.
Match evaluate_at(const Feature& feature, const ImagePlanes& planes, int x, int y,
                  const VisionOptions& options);

// A primitive whose pattern is the steered vector at a random salient pixel (one draw of
// rng.below). The source pixel is returned through source_x/source_y when given. Falls back to the
// strongest-gradient pixel when nothing is salient; throws RunFailure on an image with no gradient.
Feature sample_primitive(const ImagePlanes& planes, PrimitiveKind kind, Rng& rng,
                         const VisionOptions& options, int* source_x = nullptr,
                         int* source_y = nullptr);

// The same within a window: a random salient pixel at most radius_px from (center_x, center_y)
// (pixel coordinates, column and row; one draw of rng.below over those pixels in row-major order).
// Falls back to sample_primitive over the whole image when radius_px <= 0 or the window holds no
// salient pixel.
Feature sample_primitive_in_window(const ImagePlanes& planes, PrimitiveKind kind, double center_x,
                                   double center_y, double radius_px, Rng& rng,
                                   const VisionOptions& options, int* source_x = nullptr,
                                   int* source_y = nullptr);

// Adds one primitive at a random salient pixel between expand_min_radius_px and expand_radius_px
// from the best match (kind: texel with probability expand_texel_probability), recording its
// (d, phi, psi) relative to the match's position and orientation. nullopt when the feature already
// has max_order parts, the match was not found, or nothing salient lies in that ring.
std::optional<Feature> expand(const Feature& feature, const Match& best_match,
                              const ImagePlanes& planes, Rng& rng, const VisionOptions& options);

}  // namespace graspcue::vision
