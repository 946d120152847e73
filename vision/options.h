#pragma once
// Tunables of the vision module, bound to the [vision] TOML section (core/options.h protocol).
// docs/features.md documents them and why they are defaults rather than the cited papers' values.
#include <string>
#include <vector>

#include "core/options.h"

namespace graspcue::vision {

struct VisionOptions {
  double sigma_fine_px = 2.0;    // scale of edgels and of the orientation theta_l
  double sigma_coarse_px = 4.0;  // second texel scale, an octave above
  // A pixel is salient when its scale-normalised gradient magnitude sigma * |grad I| (grey levels)
  // exceeds this floor and is a local maximum across the edge. Sensor noise of 4 grey levels gives
  // about 0.4 here at sigma = 2, the rendered table's wood grain up to about 5, an object's
  // silhouette 30 or more. A floor of 8 keeps object edges and drops texture and noise: measured
  // on box + triangle cross-validation (20 scenes per object and fold), a floor of 2 let
  // table-grain texels dominate every feature (strengths 0.99 on every image, correct rates
  // 0.68 / 0.78, finger choice near chance) while 8 gave 1.0 / 1.0 with the right finger count in
  // 72 of 80 test scenes (docs/reproduction.md).
  double salient_floor = 8.0;
  bool salient_only = true;               // evaluate s_f over salient pixels (false: every pixel)
  std::string compound_rule = "min";      // "min" or "product" of the constituents' similarities
  int match_radius_px = 1;                // constituents j >= 1 are searched within +-this of x_j
  int max_order = 4;                      // expand() stops at this many primitives
  double expand_radius_px = 30.0;         // expand() picks a salient pixel at most this far ...
  double expand_min_radius_px = 3.0;      // ... and at least this far from the best match
  double expand_texel_probability = 0.5;  // kind of the added primitive: texel with this chance

  template <class V>
  void visit(V& v) {
    v.field("sigma_fine_px", sigma_fine_px, "Gaussian scale of edgels and of orientations (px)",
            0.5, 16.0);
    v.field("sigma_coarse_px", sigma_coarse_px, "second Gaussian scale of texels (px)", 0.5, 32.0);
    v.field("salient_floor", salient_floor,
            "minimum scale-normalised gradient magnitude of a salient pixel (grey levels)", 0.0,
            1000.0);
    v.field("salient_only", salient_only,
            "evaluate feature strength over salient pixels only (false: all pixels)");
    v.field("compound_rule", compound_rule, "how constituent similarities combine",
            std::vector<std::string>{"min", "product"});
    v.field("match_radius_px", match_radius_px,
            "constituents of a compound are searched within +- this many pixels", 0, 4);
    v.field("max_order", max_order, "largest number of primitives in a compound feature", 1, 8);
    v.field("expand_radius_px", expand_radius_px,
            "largest distance of a primitive added by expansion (px)", 1.0, 1000.0);
    v.field("expand_min_radius_px", expand_min_radius_px,
            "smallest distance of a primitive added by expansion (px)", 1.0, 1000.0);
    v.field("expand_texel_probability", expand_texel_probability,
            "probability that an added primitive is a texel rather than an edgel", 0.0, 1.0);
  }

  // The ranges of visit() and the rules between fields: expand_min_radius_px <= expand_radius_px
  // (the ring of expand() is not empty), sigma_fine_px <= sigma_coarse_px. False with *error
  // naming `prefix`key (docs/configuration.md, "Validation").
  bool IsValid(std::string* error, const std::string& prefix = "vision.") const {
    return check_ranges(*this, prefix, error) &&
           check_not_above(prefix, "expand_min_radius_px", expand_min_radius_px, "expand_radius_px",
                           expand_radius_px, error) &&
           check_not_above(prefix, "sigma_fine_px", sigma_fine_px, "sigma_coarse_px",
                           sigma_coarse_px, error);
  }
};

}  // namespace graspcue::vision
