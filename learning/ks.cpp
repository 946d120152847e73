#include "learning/ks.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace graspcue::learning {
namespace {

// one_sided: false -> max |F_c - F_f|, true -> max (F_f - F_c).
KsThreshold sweep(const std::vector<double>& strengths, const std::vector<bool>& correct,
                  bool one_sided) {
  if (strengths.size() != correct.size()) {
    throw std::invalid_argument("ks_threshold: strengths and flags differ in length");
  }
  KsThreshold out;
  const size_t n = strengths.size();
  for (size_t i = 0; i < n; ++i) (correct[i] ? out.n_correct : out.n_false)++;
  if (out.n_correct == 0 || out.n_false == 0) return out;
  // Sorting (strength, flag) pairs directly is cache-friendlier than sorting indices.
  std::vector<std::pair<double, bool>> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = {strengths[i], correct[i]};
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const int64_t nc = out.n_correct, nf = out.n_false;
  int64_t cc = 0, cf = 0;  // counts <= t
  int64_t best = 0;
  double best_t = 0;
  bool best_above = false;
  size_t i = 0;
  while (i < n) {
    const double t = v[i].first;
    while (i < n && v[i].first == t) {
      (v[i].second ? cc : cf)++;
      ++i;
    }
    // F_c - F_f = (cc nf - cf nc) / (nc nf): exact in integers.
    const int64_t signed_diff = cf * nc - cc * nf;  // (F_f - F_c) * nc nf
    const int64_t diff = (!one_sided && signed_diff < 0) ? -signed_diff : signed_diff;
    if (diff > best) {  // strict: the smallest t attaining the maximum wins
      best = diff;
      best_t = t;
      best_above = signed_diff > 0;
    }
  }
  out.distance = static_cast<double>(best) / (static_cast<double>(nc) * static_cast<double>(nf));
  if (best > 0) {
    out.has_threshold = true;
    out.threshold = best_t;
    out.correct_above = best_above;
  }
  return out;
}

}  // namespace

KsThreshold ks_threshold(const std::vector<double>& strengths, const std::vector<bool>& correct) {
  return sweep(strengths, correct, false);
}

KsThreshold ks_threshold_upper(const std::vector<double>& strengths,
                               const std::vector<bool>& correct) {
  return sweep(strengths, correct, true);
}

}  // namespace graspcue::learning
