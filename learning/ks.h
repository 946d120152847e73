#pragma once
// The feature threshold t_f of paper section 4.1: the strength value that maximises the
// Kolmogorov-Smirnov distance between the strengths of correct and of false predictions.
//
// ECDFs count values <= t (scipy.stats.ks_2samp's convention), and t ranges over the pooled sample
// values, so `distance` equals ks_2samp(correct, false).statistic. Among the values that attain the
// maximum the smallest is the threshold. Counts are compared as exact integers
// (|c n_f - f n_c|), so ties are decided without rounding. An empty class gives distance 0 and no
// threshold; so does a distance of exactly 0 (no value separates the classes).
#include <vector>

namespace graspcue::learning {

struct KsThreshold {
  bool has_threshold = false;
  double threshold = 0;  // the feature fires when s > threshold
  double distance = 0;   // in [0, 1]
  int n_correct = 0;
  int n_false = 0;
  // At the threshold, F_false(t) > F_correct(t): responses stronger than t are relatively more
  // often correct than false. The two-sided maximum can sit where the weak responses are the
  // better ones; the learner does not consult a feature whose threshold points that way.
  bool correct_above = false;
};

// Two-sided: D = max_t |F_correct(t) - F_false(t)| (the `graspcue ks` command).
KsThreshold ks_threshold(const std::vector<double>& strengths, const std::vector<bool>& correct);

// One-sided: D+ = max_t (F_false(t) - F_correct(t)), the largest excess of correct predictions
// among responses stronger than t (the KS "greater" alternative). No threshold when D+ = 0.
KsThreshold ks_threshold_upper(const std::vector<double>& strengths,
                               const std::vector<bool>& correct);

}  // namespace graspcue::learning
