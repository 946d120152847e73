#pragma once
// The learner's tunables: TOML section [learning] (core/options.h protocol). The config layer adds
// training_signal_noise_deg, outlier_fraction and sample_window_px to the same section; they belong
// to the experiment, not to the learner.
#include <string>

#include "core/options.h"

namespace graspcue::learning {

// What a grasp starts from (learning.recommend; docs/learning.md, "The configuration"): the
// recommended hand orientation alone (the paper), or the whole recommended configuration (the
// hand's position and the fingers' azimuths too, when the recommending mode has them).
enum class RecommendWhat { kOrientation, kConfiguration };

inline const EnumNames<RecommendWhat>& recommend_what_names() {
  static const EnumNames<RecommendWhat> names = {{RecommendWhat::kOrientation, "orientation"},
                                                 {RecommendWhat::kConfiguration, "configuration"}};
  return names;
}

// How the features that fire give one configuration (learning.configuration_combine;
// docs/learning.md, "The configuration"): the recommending feature's mode alone, or the product of
// the Gaussians of every firing feature whose theta_h agrees with the recommended one.
enum class ConfigurationCombine { kWinner, kPrecision };

inline const EnumNames<ConfigurationCombine>& configuration_combine_names() {
  static const EnumNames<ConfigurationCombine> names = {
      {ConfigurationCombine::kWinner, "winner"}, {ConfigurationCombine::kPrecision, "precision"}};
  return names;
}

// Where a configuration record is anchored (learning.configuration_anchor; docs/learning.md, "The
// configuration"): at the feature's match on the table, or at the segmented region's centroid on
// the table (the servoing centre), in either case turned by the feature's theta_f.
enum class ConfigurationAnchor { kMatch, kRegion };

inline const EnumNames<ConfigurationAnchor>& configuration_anchor_names() {
  static const EnumNames<ConfigurationAnchor> names = {{ConfigurationAnchor::kMatch, "match"},
                                                       {ConfigurationAnchor::kRegion, "region"}};
  return names;
}

struct LearnerOptions {
  double error_threshold_deg = 15.0;  // t_e: a prediction with error < t_e is correct
  double kappa_min = 15.0;            // a mode is usable only with kappa >= kappa_min
  double kappa_max = 500.0;           // cap on every kappa (the likelihood is unbounded)
  int kmax = 5;                       // largest number of mixture components tried
  int min_points_per_mode = 3;        // a component must keep this many points; a usable mode too
  int mixture_restarts = 3;           // deterministic restarts per K >= 2
  int mixture_stop_after_worse = 2;  // stop raising K after this many K below the best ICL (0: off)
  int em_passes = 3;                 // E (labels, KSD) / M (mixture) passes per re-estimation
  bool require_correct_above = true;  // consult a feature only if s > t_f is enriched in correct
  int prune_every = 25;               // prune every this many learned grasps (per finger model)
  int prune_unused_after = 100;       // drop features not used for this many grasps (and that old)
  int max_features = 500;             // per finger model; the longest-unused is evicted beyond it
  // E^[M0] for the finger choice: 0 = Eq. 5 of the recommending feature; k = the k nearest images
  // (docs/learning.md, "Finger choice"). Chosen on tuning seeds 1-5 (docs/reproduction.md,
  // "Tuning"): the right count for 70 % of box and triangle test scenes with Eq. 5, 89 % with 5
  // neighbours, 94 % with 10, 99 % with 20 and with 40.
  int finger_neighbours = 20;
  // Orientation: on evaluation seeds 101-105 the whole configuration does not beat it
  // (docs/reproduction.md, "Beyond the paper").
  RecommendWhat recommend = RecommendWhat::kOrientation;
  ConfigurationCombine configuration_combine = ConfigurationCombine::kWinner;
  // Chosen on tuning seeds 1-2 (docs/reproduction.md, "Beyond the paper"): anchored at the
  // matches, the recommended positions lay a median 1.2-4.4 cm from the best one; at the region,
  // 0.5-0.7 mm on the L and the T (the hammer: its centroid, 2.8 cm).
  ConfigurationAnchor configuration_anchor = ConfigurationAnchor::kRegion;

  template <class V>
  void visit(V& v) {
    v.field("error_threshold_deg", error_threshold_deg,
            "t_e: a prediction whose error (the haptic correction) is below this is correct", 0.1,
            180.0);
    v.field("kappa_min", kappa_min,
            "smallest von Mises concentration of a mode the recommender may use (15 ~ 15 deg "
            "spread)",
            0.0, 1e4);
    v.field("kappa_max", kappa_max, "cap on every fitted von Mises concentration", 1.0, 1e5);
    v.field("kmax", kmax, "largest number of von Mises components tried per feature (ICL picks)", 1,
            20);
    v.field("min_points_per_mode", min_points_per_mode,
            "points a mixture component must keep, and that a mode needs to be used", 1, 1000);
    v.field("mixture_restarts", mixture_restarts, "deterministic restarts per K >= 2", 1, 50);
    v.field("mixture_stop_after_worse", mixture_stop_after_worse,
            "stop trying larger K after this many consecutive K below the best ICL (0 = try all)",
            0, 20);
    v.field("em_passes", em_passes,
            "label/threshold (E) and mixture (M) passes per feature re-estimation", 1, 10);
    v.field("require_correct_above", require_correct_above,
            "consult a feature only if its super-threshold responses are relatively more often "
            "correct than false (the KS maximum can point the other way)");
    v.field("prune_every", prune_every, "prune unused features every this many learned grasps", 1,
            1000000);
    v.field("prune_unused_after", prune_unused_after,
            "a feature not chosen for this many grasps (and at least that old) is discarded", 1,
            10000000);
    v.field("max_features", max_features,
            "features per finger model; beyond it the longest-unused one is evicted", 1, 1000000);
    v.field("finger_neighbours", finger_neighbours,
            "E^[M0] of a finger count for the finger choice: 0 = Eq. 5 over the recommending "
            "feature's instances (the paper); k > 0 = mean mu0 of the k training grasps whose "
            "images gave the model's features the most similar strengths",
            0, 1000);
    v.field("recommend", recommend,
            "what a grasp starts from: the recommended orientation, or the whole recommended "
            "configuration (hand position and finger azimuths too)",
            recommend_what_names());
    v.field("configuration_combine", configuration_combine,
            "how the firing features give the recommended configuration: the recommending "
            "feature's mode alone (winner), or the precision-weighted product of the Gaussians of "
            "every firing feature whose theta_h agrees with the recommended one within t_e "
            "(precision)",
            configuration_combine_names());
    v.field("configuration_anchor", configuration_anchor,
            "where a configuration record is anchored before it is turned by theta_f: the "
            "feature's match on the table (match), or the segmented region's centroid on the "
            "table, the servoing centre (region)",
            configuration_anchor_names());
  }

  // The ranges of visit() and the rule kappa_min <= kappa_max (above the cap no mode could ever be
  // usable). False with *error naming `prefix`key (docs/configuration.md, "Validation").
  bool IsValid(std::string* error, const std::string& prefix = "learning.") const {
    return check_ranges(*this, prefix, error) &&
           check_not_above(prefix, "kappa_min", kappa_min, "kappa_max", kappa_max, error);
  }
};

}  // namespace graspcue::learning
