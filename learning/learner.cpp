#include "learning/learner.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "learning/circular.h"
#include "learning/ks.h"

namespace graspcue::learning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The usable mode the recommender takes: >= min points, kappa >= kappa_min, the largest kappa
// (ties: more points, then the lower index).
int choose_mode(const MixtureFit& m, const LearnerOptions& o) {
  int best = -1;
  for (int k = 0; k < static_cast<int>(m.components.size()); ++k) {
    const VonMisesComponent& c = m.components[k];
    if (c.n_points < o.min_points_per_mode || c.kappa < o.kappa_min) continue;
    if (best < 0 || c.kappa > m.components[best].kappa ||
        (c.kappa == m.components[best].kappa && c.n_points > m.components[best].n_points)) {
      best = k;
    }
  }
  return best;
}

MixtureOptions mixture_options(const LearnerOptions& o) {
  MixtureOptions mo;
  mo.kmax = o.kmax;
  mo.kappa_max = o.kappa_max;
  mo.min_points_per_component = o.min_points_per_mode;
  mo.restarts = o.mixture_restarts;
  mo.stop_after_worse = o.mixture_stop_after_worse;
  return mo;
}

nlohmann::json num_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}
double num_from(const nlohmann::json& j) { return j.is_null() ? kNaN : j.get<double>(); }

nlohmann::json mixture_to_json(const MixtureFit& m) {
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& c : m.components) {
    comps.push_back(
        {{"mu_deg", c.mu_deg}, {"kappa", c.kappa}, {"p", c.p}, {"n_points", c.n_points}});
  }
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : m.candidates) {
    cands.push_back({{"k", c.k}, {"loglik", c.loglik}, {"icl", c.icl}});
  }
  return {{"k", m.k},
          {"n", m.n},
          {"components", comps},
          {"loglik", num_or_null(m.loglik)},
          {"icl", num_or_null(m.icl)},
          {"candidates", cands}};
}

MixtureFit mixture_from_json(const nlohmann::json& j) {
  MixtureFit m;
  m.k = j.at("k").get<int>();
  m.n = j.at("n").get<int>();
  for (const auto& c : j.at("components")) {
    VonMisesComponent v;
    v.mu_deg = c.at("mu_deg").get<double>();
    v.kappa = c.at("kappa").get<double>();
    v.p = c.at("p").get<double>();
    v.n_points = c.at("n_points").get<int>();
    m.components.push_back(v);
  }
  m.loglik = num_from(j.at("loglik"));
  m.icl = num_from(j.at("icl"));
  for (const auto& c : j.at("candidates")) {
    m.candidates.push_back(
        {c.at("k").get<int>(), c.at("loglik").get<double>(), c.at("icl").get<double>()});
  }
  if (m.k != static_cast<int>(m.components.size())) {
    throw std::invalid_argument("mixture k does not match its components");
  }
  return m;
}

// Writes LearnerOptions fields into JSON (the options protocol's visitor); enums by name.
struct OptionsToJson {
  nlohmann::json* out;
  template <class T, class... Rest>
  void field(const char* key, T& value, const char* /*doc*/, Rest&&... /*range*/) {
    (*out)[key] = value;
  }
  template <class E>
  void field(const char* key, E& value, const char* /*doc*/, const EnumNames<E>& names) {
    const char* name = enum_name(names, value);
    (*out)[key] = name != nullptr ? nlohmann::json(name) : nlohmann::json(nullptr);
  }
};

// Whether a JSON number is an integer that T holds exactly.
template <class T>
bool fits_in(const nlohmann::json& v) {
  if (v.is_number_unsigned()) {
    return v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max());
  }
  if (!v.is_number_integer()) return false;
  const int64_t i = v.get<int64_t>();
  return i >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
         (i < 0 ||
          static_cast<uint64_t>(i) <= static_cast<uint64_t>(std::numeric_limits<T>::max()));
}

// Reads the fields a model file stores back into LearnerOptions. A field the file lacks keeps its
// default: it was added after the file was written, and its default is the behaviour of the
// program that wrote it. A field of the wrong type throws BadInput naming it.
struct OptionsFromJson {
  const nlohmann::json* in;
  std::string what;
  template <class T, class... Rest>
  void field(const char* key, T& value, const char* /*doc*/, Rest&&... /*range*/) {
    if (!in->contains(key)) return;
    const nlohmann::json& v = (*in)[key];
    bool ok = false;
    if constexpr (std::is_same_v<T, bool>) {
      ok = v.is_boolean();
    } else if constexpr (std::is_integral_v<T>) {
      ok = fits_in<T>(v);  // a larger stored integer must not wrap into range
    } else {
      ok = v.is_number();
    }
    if (!ok) throw BadInput(what + ": options." + key + ": " + v.dump() + " has the wrong type");
    value = v.get<T>();
  }
  template <class E>
  void field(const char* key, E& value, const char* /*doc*/, const EnumNames<E>& names) {
    if (!in->contains(key)) return;
    const nlohmann::json& v = (*in)[key];
    if (fits_in<int>(v)) {  // files written before enums were stored by name
      const E e = static_cast<E>(v.get<int>());
      if (enum_name(names, e) != nullptr) {
        value = e;
        return;
      }
    }
    if (!v.is_string() || !enum_parse(names, v.get<std::string>(), &value)) {
      throw BadInput(what + ": options." + key + ": " + v.dump() +
                     " is not one of: " + join_choices(enum_choices(names)));
    }
  }
};

void check_response(const FeatureResponse& r) {
  if (!std::isfinite(r.strength) || !std::isfinite(r.orientation_deg)) {
    throw std::invalid_argument("learning: non-finite feature response");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Free functions

double expected_mu0(const std::vector<double>& offsets_deg, const std::vector<double>& mu0,
                    double mode_mu_deg, double kappa) {
  if (offsets_deg.size() != mu0.size()) {
    throw std::invalid_argument("expected_mu0: offsets and mu0 differ in length");
  }
  // f_vM(theta_i) is proportional to exp(kappa cos(theta_i - mu)); the normaliser cancels, and
  // subtracting the largest exponent keeps the weights finite for any kappa.
  std::vector<double> logw;
  std::vector<double> vals;
  double lmax = -HUGE_VAL;
  for (size_t i = 0; i < mu0.size(); ++i) {
    if (!std::isfinite(mu0[i]) || !std::isfinite(offsets_deg[i])) continue;
    const double l = kappa * std::cos(deg_to_rad(offsets_deg[i] - mode_mu_deg));
    logw.push_back(l);
    vals.push_back(mu0[i]);
    lmax = std::max(lmax, l);
  }
  if (vals.empty()) return kNaN;
  double sw = 0, swm = 0;
  for (size_t i = 0; i < vals.size(); ++i) {
    const double w = std::exp(logw[i] - lmax);
    sw += w;
    swm += w * vals[i];
  }
  return swm / sw;
}

int choose_fingers(const Recommendation& two, const Recommendation& three) {
  if (!two.has_value && !three.has_value) return 0;
  if (!three.has_value) return 2;
  if (!two.has_value) return 3;
  const double e2 = std::isfinite(two.expected_mu0) ? two.expected_mu0 : HUGE_VAL;
  const double e3 = std::isfinite(three.expected_mu0) ? three.expected_mu0 : HUGE_VAL;
  return e3 < e2 ? 3 : 2;
}

// ---------------------------------------------------------------------------------------------
// FingerModel

FingerModel::FingerModel(int fingers, LearnerOptions options)
    : fingers_(fingers), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw BadInput(error);
}

std::vector<int> FingerModel::feature_ids() const {
  std::vector<int> ids;
  ids.reserve(features_.size());
  for (const auto& f : features_) ids.push_back(f.id);
  return ids;
}

int FingerModel::find_index(int id) const {
  auto it = std::lower_bound(features_.begin(), features_.end(), id,
                             [](const Feature& f, int v) { return f.id < v; });
  if (it == features_.end() || it->id != id) return -1;
  return static_cast<int>(it - features_.begin());
}

const nlohmann::json& FingerModel::feature_definition(int id) const {
  const int i = find_index(id);
  if (i < 0) throw std::out_of_range("no feature " + std::to_string(id));
  return features_[i].definition;
}

FeatureSummary FingerModel::feature_summary(int id) const {
  const int i = find_index(id);
  if (i < 0) throw std::out_of_range("no feature " + std::to_string(id));
  const Feature& f = features_[i];
  FeatureSummary s;
  s.id = f.id;
  s.observations = static_cast<int>(f.observations.size());
  s.has_threshold = f.has_threshold;
  s.threshold = f.threshold;
  s.ksd = f.ksd;
  s.correct_above = f.correct_above;
  s.mixture = f.mixture;
  s.best_mode = f.best_mode;
  s.created_at = f.created_at;
  s.last_used = f.last_used;
  s.uses = f.uses;
  return s;
}

std::vector<FeatureResponse> FingerModel::aligned(const Responses& responses) const {
  if (responses.size() != features_.size()) {
    throw std::invalid_argument("learning: got " + std::to_string(responses.size()) +
                                " feature responses for " + std::to_string(features_.size()) +
                                " features");
  }
  std::vector<FeatureResponse> out;
  out.reserve(features_.size());
  for (const Feature& f : features_) {
    const auto it = responses.find(f.id);
    if (it == responses.end()) {
      throw std::invalid_argument("learning: no response for feature " + std::to_string(f.id));
    }
    check_response(it->second);
    out.push_back(it->second);
  }
  return out;
}

int FingerModel::add_feature(nlohmann::json definition, std::optional<InstanceResponse> observed) {
  if (observed) {
    check_response(observed->response);
    if (observed->instance < 0 || observed->instance >= num_instances()) {
      throw std::invalid_argument("add_feature: instance " + std::to_string(observed->instance) +
                                  " was never recorded");
    }
  }
  while (static_cast<int>(features_.size()) >= options_.max_features && !features_.empty()) {
    // Evict the longest-unused feature (ties: the lower KSD, then the older one).
    size_t victim = 0;
    for (size_t i = 1; i < features_.size(); ++i) {
      const Feature& a = features_[i];
      const Feature& b = features_[victim];
      if (a.last_used < b.last_used || (a.last_used == b.last_used && a.ksd < b.ksd)) victim = i;
    }
    features_.erase(features_.begin() + static_cast<std::ptrdiff_t>(victim));
  }
  Feature f;
  f.id = next_id_++;
  f.definition = std::move(definition);
  f.created_at = num_instances();
  f.last_used = f.created_at;
  if (observed) {
    Observation o;
    o.instance = observed->instance;
    o.strength = observed->response.strength;
    o.orientation_deg = wrap_deg(observed->response.orientation_deg);
    o.x_m = observed->response.x_m;
    o.y_m = observed->response.y_m;
    f.observations.push_back(o);
  }
  features_.push_back(std::move(f));
  return features_.back().id;
}

bool FingerModel::may_recommend(const Feature& f, const FeatureResponse& r) const {
  if (!f.has_threshold || f.best_mode < 0) return false;
  if (options_.require_correct_above && !f.correct_above) return false;
  return r.strength > f.threshold;
}

Recommendation FingerModel::recommend(const Responses& by_id) const {
  const std::vector<FeatureResponse> responses = aligned(by_id);
  int best = -1;
  for (size_t i = 0; i < features_.size(); ++i) {
    const Feature& f = features_[i];
    if (!may_recommend(f, responses[i])) continue;
    if (best < 0 || f.ksd > features_[best].ksd) best = static_cast<int>(i);
  }
  Recommendation rec;
  if (best < 0) return rec;
  const Feature& f = features_[best];
  const VonMisesComponent& c = f.mixture.components[f.best_mode];
  rec.has_value = true;
  rec.feature_id = f.id;
  rec.mode = f.best_mode;
  rec.kappa = c.kappa;
  rec.delta_theta_deg = c.mu_deg;
  rec.ksd = f.ksd;
  rec.mode_points = c.n_points;
  rec.theta_hand_deg = wrap_deg(responses[best].orientation_deg + c.mu_deg);
  const FeatureResponse& at = responses[best];
  if (std::isfinite(at.x_m) && std::isfinite(at.y_m)) {
    const ConfigurationModel m = mode_configuration(f, f.best_mode);
    if (m.valid) {
      rec.has_configuration = true;
      if (options_.configuration_combine == ConfigurationCombine::kPrecision) {
        rec.configuration = combined_configuration(responses, best, rec.theta_hand_deg, m);
      } else {
        const ConfigurationPrediction p =
            predict_configuration(m, at.x_m, at.y_m, at.orientation_deg);
        rec.configuration = {p.x_m, p.y_m, p.azimuth_deg};
      }
    }
  }
  if (options_.finger_neighbours > 0) {
    rec.expected_mu0 = nearest_images_mu0(by_id, options_.finger_neighbours);
    return rec;
  }
  // Eq. 5 over this feature's super-threshold instances.
  std::vector<double> offsets, mu0s;
  for (const Observation& o : f.observations) {
    if (!(o.strength > f.threshold)) continue;
    const Instance& in = instances_[static_cast<size_t>(o.instance)];
    offsets.push_back(in.theta_hand_deg - o.orientation_deg);
    mu0s.push_back(in.mu0);
  }
  rec.expected_mu0 = expected_mu0(offsets, mu0s, c.mu_deg, c.kappa);
  return rec;
}

double FingerModel::nearest_images_mu0(const Responses& by_id, int k) const {
  const std::vector<FeatureResponse> responses = aligned(by_id);
  if (k < 1) throw std::invalid_argument("nearest_images_mu0: k must be at least 1");
  const size_t n = instances_.size();
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  for (size_t i = 0; i < features_.size(); ++i) {
    for (const Observation& o : features_[i].observations) {
      sum[static_cast<size_t>(o.instance)] += std::fabs(o.strength - responses[i].strength);
      ++count[static_cast<size_t>(o.instance)];
    }
  }
  std::vector<std::pair<double, size_t>> d;
  for (size_t j = 0; j < n; ++j) {
    if (count[j] > 0 && std::isfinite(instances_[j].mu0)) d.emplace_back(sum[j] / count[j], j);
  }
  if (d.empty()) return kNaN;
  const size_t take = std::min(d.size(), static_cast<size_t>(k));
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(take), d.end());
  double total = 0;
  for (size_t i = 0; i < take; ++i) total += instances_[d[i].second].mu0;
  return total / static_cast<double>(take);
}

void FingerModel::reestimate_feature(Feature* f) const {
  const LearnerOptions& o = options_;
  const MixtureOptions mo = mixture_options(o);
  bool has_unlabelled = false;
  for (const Observation& ob : f->observations) {
    if (!std::isfinite(ob.stored_error_deg)) has_unlabelled = true;
  }
  std::vector<double> strengths, offsets;
  std::vector<bool> correct;
  for (int pass = 0; pass < std::max(1, o.em_passes); ++pass) {
    // E: labels. An instance recorded while the feature had a usable model keeps the error that
    // model made (the paper's stored e_f); one recorded before is labelled by the current model.
    strengths.clear();
    correct.clear();
    const double delta = f->best_mode >= 0 ? f->mixture.components[f->best_mode].mu_deg : kNaN;
    for (const Observation& ob : f->observations) {
      double e = ob.stored_error_deg;
      if (!std::isfinite(e) && f->best_mode >= 0) {
        const double theta_hand = instances_[static_cast<size_t>(ob.instance)].theta_hand_deg;
        e = dist_deg(theta_hand, ob.orientation_deg + delta);
      }
      if (!std::isfinite(e)) continue;
      strengths.push_back(ob.strength);
      correct.push_back(e < o.error_threshold_deg);
    }
    const KsThreshold ks = ks_threshold(strengths, correct);
    const bool changed =
        ks.has_threshold != f->has_threshold || (ks.has_threshold && ks.threshold != f->threshold);
    f->has_threshold = ks.has_threshold;
    f->threshold = ks.has_threshold ? ks.threshold : 0.0;
    f->ksd = ks.distance;
    f->correct_above = ks.correct_above;
    if (pass > 0 && !changed) break;
    // M: the mixture of the participating (super-threshold; all without a threshold) offsets.
    offsets.clear();
    for (const Observation& ob : f->observations) {
      if (f->has_threshold && !(ob.strength > f->threshold)) continue;
      offsets.push_back(instances_[static_cast<size_t>(ob.instance)].theta_hand_deg -
                        ob.orientation_deg);
    }
    f->mixture = fit_mixture(offsets, mo);
    f->best_mode = choose_mode(f->mixture, o);
    if (!has_unlabelled) break;  // labels do not depend on the model: one pass is exact
  }
}

GraspConfiguration FingerModel::combined_configuration(
    const std::vector<FeatureResponse>& responses, size_t winner, double theta_hand_deg,
    const ConfigurationModel& winner_model) const {
  // Widens every covariance (docs/learning.md, "The configuration"): the table is mapped from
  // pixels of about a millimetre, so no feature knows the position better than that.
  constexpr double kPositionFloorM = 1e-3;
  std::vector<ConfigurationPrediction> predictions;
  const FeatureResponse& at = responses[winner];
  predictions.push_back(predict_configuration(winner_model, at.x_m, at.y_m, at.orientation_deg));
  for (size_t i = 0; i < features_.size(); ++i) {
    if (i == winner) continue;
    const Feature& g = features_[i];
    const FeatureResponse& r = responses[i];
    if (!may_recommend(g, r) || !std::isfinite(r.x_m) || !std::isfinite(r.y_m)) continue;
    // Only features that predict the same grasp: another mode's configuration is another grasp.
    const double theta_h = r.orientation_deg + g.mixture.components[g.best_mode].mu_deg;
    if (!(dist_deg(theta_h, theta_hand_deg) < options_.error_threshold_deg)) continue;
    const ConfigurationModel m = mode_configuration(g, g.best_mode);
    if (!m.valid || m.azimuth_mean_deg.size() != winner_model.azimuth_mean_deg.size()) continue;
    predictions.push_back(predict_configuration(m, r.x_m, r.y_m, r.orientation_deg));
  }
  return combine_predictions(predictions, kPositionFloorM);
}

ConfigurationModel FingerModel::mode_configuration(const Feature& f, int mode) const {
  std::vector<ConfigurationRecord> records;
  std::vector<double> weights;
  const std::vector<VonMisesComponent>& comps = f.mixture.components;
  for (const Observation& ob : f.observations) {
    if (f.has_threshold && !(ob.strength > f.threshold)) continue;
    const Instance& in = instances_[static_cast<size_t>(ob.instance)];
    if (!in.configuration || !std::isfinite(ob.x_m) || !std::isfinite(ob.y_m)) continue;
    records.push_back(
        record_in_feature_frame(*in.configuration, ob.x_m, ob.y_m, ob.orientation_deg));
    // The mode's posterior of this offset.
    const double offset_rad = deg_to_rad(in.theta_hand_deg - ob.orientation_deg);
    weights.push_back(component_posteriors(offset_rad, comps)[static_cast<size_t>(mode)]);
  }
  return fit_configuration(records, weights, options_.kappa_max);
}

void FingerModel::reestimate_all() {
  const size_t n = features_.size();
  auto body = [this](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) reestimate_feature(&features_[i]);
  };
  if (max_threads_ > 0) {
    tbb::task_arena arena(max_threads_);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), body); });
  } else {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1), body);
  }
}

std::vector<int> FingerModel::prune() {
  std::vector<int> removed;
  const int64_t now = num_instances();
  std::vector<Feature> kept;
  kept.reserve(features_.size());
  for (Feature& f : features_) {
    if (now - f.last_used >= options_.prune_unused_after) {
      removed.push_back(f.id);
    } else {
      kept.push_back(std::move(f));
    }
  }
  features_ = std::move(kept);
  return removed;
}

LearnOutcome FingerModel::learn(const Responses& by_id, double theta_hand_deg, double mu0,
                                const Recommendation& used, Rng& rng,
                                std::optional<double> unrecommended_start_deg,
                                std::optional<GraspConfiguration> configuration) {
  const std::vector<FeatureResponse> responses = aligned(by_id);
  if (!std::isfinite(theta_hand_deg)) throw std::invalid_argument("learn: theta_H not finite");
  LearnOutcome out;
  const int64_t idx = num_instances();
  out.instance = idx;
  Instance in;
  in.theta_hand_deg = wrap_deg(theta_hand_deg);
  in.mu0 = std::isfinite(mu0) ? mu0 : kNaN;
  in.recommended = used.has_value;
  in.recommended_deg = used.has_value ? wrap_deg(used.theta_hand_deg) : 0.0;
  in.used_feature = used.has_value ? used.feature_id : -1;
  in.configuration = std::move(configuration);
  instances_.push_back(in);
  // Every feature's prediction error under the model it has now (before any re-estimation).
  for (size_t i = 0; i < features_.size(); ++i) {
    Feature& f = features_[i];
    Observation ob;
    ob.instance = idx;
    ob.strength = responses[i].strength;
    ob.orientation_deg = wrap_deg(responses[i].orientation_deg);
    ob.x_m = responses[i].x_m;
    ob.y_m = responses[i].y_m;
    if (f.best_mode >= 0) {
      const double theta_h = ob.orientation_deg + f.mixture.components[f.best_mode].mu_deg;
      ob.stored_error_deg = dist_deg(in.theta_hand_deg, theta_h);
    }
    f.observations.push_back(ob);
  }
  if (used.has_value) {
    out.error_deg = dist_deg(in.theta_hand_deg, used.theta_hand_deg);
    out.was_correct = out.error_deg < options_.error_threshold_deg;
    const int ui = find_index(used.feature_id);
    if (ui >= 0) {
      features_[ui].last_used = idx;
      features_[ui].uses++;
    }
  } else if (unrecommended_start_deg) {
    if (!std::isfinite(*unrecommended_start_deg)) {
      throw std::invalid_argument("learn: unrecommended start not finite");
    }
    out.error_deg = dist_deg(in.theta_hand_deg, *unrecommended_start_deg);
    out.was_correct = out.error_deg < options_.error_threshold_deg;
  }
  bool still_wrong = false;
  if (!out.was_correct) {
    reestimate_all();
    out.reestimated = true;
    out.reprediction = recommend(by_id);
    still_wrong = !(out.reprediction.has_value &&
                    dist_deg(in.theta_hand_deg, out.reprediction.theta_hand_deg) <
                        options_.error_threshold_deg);
  }
  ++learn_calls_;
  if (learn_calls_ % options_.prune_every == 0) out.pruned = prune();
  if (still_wrong) {
    out.new_features.push_back({FeatureRequest::Kind::kPrimitive, -1});
    // Expand a feature that responds to this image, drawn with probability proportional to its
    // strength here: the compound then grows around a strong match on the current object.
    double total = 0;
    std::vector<std::pair<int, double>> cand;
    for (size_t i = 0; i < features_.size(); ++i) {
      const Observation& ob = features_[i].observations.back();
      if (ob.instance == idx && ob.strength > 0) {
        cand.emplace_back(features_[i].id, ob.strength);
        total += ob.strength;
      }
    }
    if (total > 0) {
      double u = rng.uniform() * total;
      int expand_id = cand.back().first;
      for (const auto& [id, s] : cand) {
        u -= s;
        if (u < 0) {
          expand_id = id;
          break;
        }
      }
      out.new_features.push_back({FeatureRequest::Kind::kCompound, expand_id});
    }
  }
  return out;
}

nlohmann::json FingerModel::to_json() const {
  nlohmann::json inst = {{"theta_hand_deg", nlohmann::json::array()},
                         {"mu0", nlohmann::json::array()},
                         {"recommended_deg", nlohmann::json::array()},
                         {"used_feature", nlohmann::json::array()}};
  for (const Instance& in : instances_) {
    inst["theta_hand_deg"].push_back(in.theta_hand_deg);
    inst["mu0"].push_back(num_or_null(in.mu0));
    inst["recommended_deg"].push_back(in.recommended ? nlohmann::json(in.recommended_deg)
                                                     : nlohmann::json(nullptr));
    inst["used_feature"].push_back(in.used_feature);
  }
  // The configurations (docs/learning.md, "The configuration"), a column written only when some
  // instance has one: [hand x, hand y, azimuth...] or null.
  const bool any_configuration = std::any_of(instances_.begin(), instances_.end(),
                                             [](const Instance& in) { return in.configuration; });
  if (any_configuration) {
    nlohmann::json col = nlohmann::json::array();
    for (const Instance& in : instances_) {
      if (!in.configuration) {
        col.push_back(nullptr);
        continue;
      }
      nlohmann::json row = {in.configuration->hand_x_m, in.configuration->hand_y_m};
      for (const double az : in.configuration->finger_azimuths_deg) row.push_back(az);
      col.push_back(row);
    }
    inst["configuration"] = col;
  }
  nlohmann::json feats = nlohmann::json::array();
  for (const Feature& f : features_) {
    nlohmann::json obs = {{"instance", nlohmann::json::array()},
                          {"strength", nlohmann::json::array()},
                          {"orientation_deg", nlohmann::json::array()},
                          {"stored_error_deg", nlohmann::json::array()}};
    for (const Observation& o : f.observations) {
      obs["instance"].push_back(o.instance);
      obs["strength"].push_back(o.strength);
      obs["orientation_deg"].push_back(o.orientation_deg);
      obs["stored_error_deg"].push_back(num_or_null(o.stored_error_deg));
    }
    const bool any_location =
        std::any_of(f.observations.begin(), f.observations.end(),
                    [](const Observation& o) { return std::isfinite(o.x_m); });
    if (any_location) {
      obs["x_m"] = nlohmann::json::array();
      obs["y_m"] = nlohmann::json::array();
      for (const Observation& o : f.observations) {
        obs["x_m"].push_back(num_or_null(o.x_m));
        obs["y_m"].push_back(num_or_null(o.y_m));
      }
    }
    feats.push_back(
        {{"id", f.id},
         {"definition", f.definition},
         {"created_at", f.created_at},
         {"last_used", f.last_used},
         {"uses", f.uses},
         {"threshold", f.has_threshold ? nlohmann::json(f.threshold) : nlohmann::json(nullptr)},
         {"ksd", f.ksd},
         {"correct_above", f.correct_above},
         {"mixture", mixture_to_json(f.mixture)},
         {"best_mode", f.best_mode},
         {"observations", obs}});
  }
  return {{"fingers", fingers_},
          {"next_feature_id", next_id_},
          {"learn_calls", learn_calls_},
          {"instances", inst},
          {"features", feats}};
}

FingerModel FingerModel::from_json(const nlohmann::json& j, const LearnerOptions& options,
                                   const std::string& what) {
  try {
    FingerModel m(j.at("fingers").get<int>(), options);
    m.next_id_ = j.at("next_feature_id").get<int>();
    m.learn_calls_ = j.at("learn_calls").get<int64_t>();
    const nlohmann::json& inst = j.at("instances");
    const size_t ni = inst.at("theta_hand_deg").size();
    if (inst.at("mu0").size() != ni || inst.at("recommended_deg").size() != ni ||
        inst.at("used_feature").size() != ni) {
      throw std::invalid_argument("instance columns differ in length");
    }
    if (inst.contains("configuration") && inst["configuration"].size() != ni) {
      throw std::invalid_argument("instance columns differ in length");
    }
    for (size_t i = 0; i < ni; ++i) {
      Instance in;
      in.theta_hand_deg = inst["theta_hand_deg"][i].get<double>();
      in.mu0 = num_from(inst["mu0"][i]);
      in.recommended = !inst["recommended_deg"][i].is_null();
      in.recommended_deg = in.recommended ? inst["recommended_deg"][i].get<double>() : 0.0;
      in.used_feature = inst["used_feature"][i].get<int>();
      if (inst.contains("configuration") && !inst["configuration"].at(i).is_null()) {
        const nlohmann::json& row = inst["configuration"][i];
        if (row.size() != 2 + static_cast<size_t>(m.fingers_)) {
          throw std::invalid_argument(
              "a configuration needs the hand x, y and one azimuth per finger");
        }
        GraspConfiguration c;
        c.hand_x_m = row[0].get<double>();
        c.hand_y_m = row[1].get<double>();
        for (size_t k = 2; k < row.size(); ++k)
          c.finger_azimuths_deg.push_back(row[k].get<double>());
        in.configuration = c;
      }
      m.instances_.push_back(in);
    }
    int prev_id = -1;
    for (const nlohmann::json& fj : j.at("features")) {
      Feature f;
      f.id = fj.at("id").get<int>();
      if (f.id <= prev_id || f.id >= m.next_id_) throw std::invalid_argument("bad feature id");
      prev_id = f.id;
      f.definition = fj.at("definition");
      f.created_at = fj.at("created_at").get<int64_t>();
      f.last_used = fj.at("last_used").get<int64_t>();
      f.uses = fj.at("uses").get<int>();
      f.has_threshold = !fj.at("threshold").is_null();
      f.threshold = f.has_threshold ? fj["threshold"].get<double>() : 0.0;
      f.ksd = fj.at("ksd").get<double>();
      f.correct_above = fj.at("correct_above").get<bool>();
      f.mixture = mixture_from_json(fj.at("mixture"));
      f.best_mode = fj.at("best_mode").get<int>();
      if (f.best_mode >= f.mixture.k || f.best_mode < -1) {
        throw std::invalid_argument("best_mode out of range");
      }
      const nlohmann::json& obs = fj.at("observations");
      const size_t no = obs.at("instance").size();
      if (obs.at("strength").size() != no || obs.at("orientation_deg").size() != no ||
          obs.at("stored_error_deg").size() != no) {
        throw std::invalid_argument("observation columns differ in length");
      }
      for (size_t i = 0; i < no; ++i) {
        Observation o;
        o.instance = obs["instance"][i].get<int64_t>();
        if (o.instance < 0 || o.instance >= static_cast<int64_t>(ni)) {
          throw std::invalid_argument("observation refers to a missing instance");
        }
        o.strength = obs["strength"][i].get<double>();
        o.orientation_deg = obs["orientation_deg"][i].get<double>();
        o.stored_error_deg = num_from(obs["stored_error_deg"][i]);
        if (obs.contains("x_m")) {
          o.x_m = num_from(obs["x_m"].at(i));
          o.y_m = num_from(obs.at("y_m").at(i));
        }
        f.observations.push_back(o);
      }
      m.features_.push_back(std::move(f));
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw BadInput(what + ": malformed finger model: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw BadInput(what + ": malformed finger model: " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Learner

Learner::Learner(LearnerOptions options) : options_(options) {
  models_.emplace_back(2, options_);
  models_.emplace_back(3, options_);
}

FingerModel& Learner::model(int fingers) {
  if (fingers != 2 && fingers != 3) throw std::invalid_argument("fingers must be 2 or 3");
  return models_[fingers - 2];
}

const FingerModel& Learner::model(int fingers) const {
  if (fingers != 2 && fingers != 3) throw std::invalid_argument("fingers must be 2 or 3");
  return models_[fingers - 2];
}

FingerChoice Learner::choose(const Responses& responses2, const Responses& responses3) const {
  FingerChoice c;
  c.two = models_[0].recommend(responses2);
  c.three = models_[1].recommend(responses3);
  c.fingers = choose_fingers(c.two, c.three);
  if (c.fingers == 2) c.recommendation = c.two;
  if (c.fingers == 3) c.recommendation = c.three;
  return c;
}

nlohmann::json Learner::to_json() const {
  nlohmann::json opts = nlohmann::json::object();
  OptionsToJson w{&opts};
  LearnerOptions copy = options_;
  copy.visit(w);
  nlohmann::json models = nlohmann::json::array();
  for (const FingerModel& m : models_) models.push_back(m.to_json());
  return {{"schema", kSchema}, {"version", kVersion}, {"options", opts}, {"models", models}};
}

Learner Learner::from_json(const nlohmann::json& j, const LearnerOptions& options,
                           const std::string& what) {
  if (!j.is_object() || !j.contains("schema") || j["schema"] != kSchema) {
    throw BadInput(what + ": not a graspcue learner model (schema must be \"" +
                   std::string(kSchema) + "\")");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() != kVersion) {
    throw BadInput(what + ": unsupported model version " +
                   (j.contains("version") ? j["version"].dump() : std::string("(missing)")) +
                   " (this program reads version " + std::to_string(kVersion) + ")");
  }
  Learner l(options);
  try {
    const nlohmann::json& models = j.at("models");
    if (!models.is_array() || models.size() != 2) {
      throw BadInput(what + ": \"models\" must hold the 2- and 3-finger models");
    }
    for (int i = 0; i < 2; ++i) {
      FingerModel m = FingerModel::from_json(models[i], options, what);
      if (m.fingers() != i + 2) throw BadInput(what + ": models out of order");
      l.models_[i] = std::move(m);
    }
  } catch (const nlohmann::json::exception& e) {
    throw BadInput(what + ": malformed model: " + e.what());
  }
  return l;
}

LearnerOptions Learner::stored_options(const nlohmann::json& j, const std::string& what) {
  LearnerOptions o;
  if (!j.is_object() || !j.contains("options")) return o;
  const nlohmann::json& stored = j["options"];
  if (!stored.is_object()) throw BadInput(what + ": \"options\" must be an object");
  OptionsFromJson r{&stored, what};
  o.visit(r);
  std::string why;
  if (!o.IsValid(&why, "options.")) throw BadInput(what + ": " + why);
  return o;
}

void Learner::save(const std::filesystem::path& path) const {
  write_file_atomic(path, to_json().dump() + "\n");
}

Learner Learner::load(const std::filesystem::path& path, const LearnerOptions& options) {
  const std::string text = read_file(path, "model file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw BadInput("model file " + path.string() + ": not JSON: " + e.what());
  }
  return from_json(j, options, "model file " + path.string());
}

}  // namespace graspcue::learning
