#include "app/lib/records.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "core/angles.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

const char* kColumns[] = {"fold",
                          "phase",
                          "trial",
                          "controller",
                          "object",
                          "object_x_m",
                          "object_y_m",
                          "object_yaw_deg",
                          "fingers",
                          "initial_orientation_deg",
                          "recommended_orientation_deg",
                          "final_orientation_deg",
                          "error_deg",
                          "correction_deg",
                          "correct",
                          "mu0",
                          "probes",
                          "stable",
                          "outlier",
                          "recorded_orientation_deg",
                          "feature_id",
                          "model_features",
                          "hand_center_error_m",
                          "sim_steps",
                          "new_features",
                          "oracle_optima",
                          "oracle_mu0",
                          "train_pass",
                          "scene_object",
                          "scene_grasp",
                          "blocked_descents",
                          "recommended_offset_x_m",
                          "recommended_offset_y_m",
                          "final_offset_x_m",
                          "final_offset_y_m",
                          "best_offset_x_m",
                          "best_offset_y_m",
                          "recommended_azimuth_0_deg",
                          "recommended_azimuth_1_deg",
                          "recommended_azimuth_2_deg",
                          "final_azimuth_0_deg",
                          "final_azimuth_1_deg",
                          "final_azimuth_2_deg",
                          "best_azimuth_0_deg",
                          "best_azimuth_1_deg",
                          "best_azimuth_2_deg",
                          "sim_warning"};
constexpr int kNumColumns = sizeof(kColumns) / sizeof(kColumns[0]);

// The position of a column by its name (a name missing from kColumns is a programming error).
int column(const char* name) {
  for (int i = 0; i < kNumColumns; ++i) {
    if (std::string(kColumns[i]) == name) return i;
  }
  throw std::logic_error(std::string("trials.csv has no column ") + name);
}

std::string num(double x, int decimals) {
  // Large enough for any finite double in %f (309 integer digits) plus the decimals.
  char buf[400];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) {
    // Normalise negative zero so equal values print equally.
    std::snprintf(buf, sizeof buf, "%.*f", decimals, 0.0);
    s = buf;
  }
  return s;
}
std::string opt(const std::optional<double>& x, int decimals) {
  return x ? num(*x, decimals) : std::string();
}
std::string opt_int(const std::optional<int>& x) { return x ? std::to_string(*x) : std::string(); }

// A CSV field that may need quoting (object names are mesh paths and may contain commas).
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::string trials_csv_header() {
  std::string s;
  for (int i = 0; i < kNumColumns; ++i) s += (i ? "," : "") + std::string(kColumns[i]);
  return s + "\n";
}

std::string trials_csv_row(const TrialRecord& r) {
  std::ostringstream o;
  o << r.fold << ',' << r.phase << ',' << r.trial << ',' << r.controller << ',' << field(r.object)
    << ',' << num(r.object_x_m, 6) << ',' << num(r.object_y_m, 6) << ',' << num(r.object_yaw_deg, 4)
    << ',' << r.fingers << ',' << num(r.initial_orientation_deg, 4) << ','
    << opt(r.recommended_orientation_deg, 4) << ',' << num(r.final_orientation_deg, 4) << ','
    << opt(r.error_deg, 4) << ',' << opt(r.correction_deg, 4) << ','
    << (r.correct ? (*r.correct ? "1" : "0") : "") << ',' << opt(r.mu0, 6) << ',' << r.probes << ','
    << (r.stable_measured ? (r.stable ? "1" : "0") : "") << ',' << (r.outlier ? 1 : 0) << ','
    << opt(r.recorded_orientation_deg, 4) << ',' << r.feature_id << ',' << r.model_features << ','
    << num(r.hand_center_error_m, 6) << ',' << r.sim_steps << ',' << (r.new_features ? 1 : 0) << ','
    << (r.oracle_all_optimal ? std::string("all") : opt_int(r.oracle_optima)) << ','
    << opt(r.oracle_mu0, 6) << ',' << (r.train_pass > 0 ? std::to_string(r.train_pass) : "") << ','
    << r.scene_object << ',' << r.scene_grasp << ',' << r.blocked_descents << ','
    << opt(r.recommended_offset_x_m, 6) << ',' << opt(r.recommended_offset_y_m, 6) << ','
    << num(r.final_offset_x_m, 6) << ',' << num(r.final_offset_y_m, 6) << ','
    << opt(r.best_offset_x_m, 6) << ',' << opt(r.best_offset_y_m, 6) << ',';
  for (const std::optional<double>& a : r.recommended_azimuth_deg) o << opt(a, 4) << ',';
  for (const std::optional<double>& a : r.final_azimuth_deg) o << opt(a, 4) << ',';
  for (const std::optional<double>& a : r.best_azimuth_deg) o << opt(a, 4) << ',';
  o << field(r.sim_warning) << '\n';
  return o.str();
}

TrialRecord parse_trials_csv_row(const std::string& line_in, const std::string& origin) {
  std::string line = line_in;
  if (!line.empty() && line.back() == '\n') line.pop_back();
  const std::vector<std::string> f = split_csv(line);
  if (static_cast<int>(f.size()) != kNumColumns) {
    throw BadInput(origin + ": expected " + std::to_string(kNumColumns) + " columns, got " +
                   std::to_string(f.size()));
  }
  // Every numeric column holds a bounded quantity (metres, degrees, counts); a magnitude above
  // 1e12 cannot come from trials_csv_row and would not print back identically.
  auto number = [&](int i) {
    char* end = nullptr;
    const double v = std::strtod(f[i].c_str(), &end);
    if (f[i].empty() || *end != '\0' || !std::isfinite(v) || std::fabs(v) > 1e12) {
      throw BadInput(origin + ": column " + kColumns[i] + ": '" + f[i] + "' is not a number");
    }
    return v;
  };
  // Integer columns, each within the range its field can hold and trials_csv_row can print.
  auto integer = [&](int i, long long lo, long long hi) {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(f[i].c_str(), &end, 10);
    if (f[i].empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
      throw BadInput(origin + ": column " + kColumns[i] + ": '" + f[i] +
                     "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "]");
    }
    return v;
  };
  constexpr long long kIntMax = 2147483647LL;
  auto flag = [&](int i) {
    if (f[i] != "0" && f[i] != "1") {
      throw BadInput(origin + ": column " + kColumns[i] + ": '" + f[i] + "' is not 0 or 1");
    }
    return f[i] == "1";
  };
  auto optional = [&](int i) -> std::optional<double> {
    if (f[i].empty()) return std::nullopt;
    return number(i);
  };
  const std::string& phase = f[column("phase")];
  if (phase != "train" && phase != "test") {
    throw BadInput(origin + ": column phase: '" + phase + "' is not train or test");
  }
  const std::string& controller = f[column("controller")];
  if (controller != "native2" && controller != "native3" && controller != "vision") {
    throw BadInput(origin + ": column controller: '" + controller +
                   "' is not native2, native3 or vision");
  }
  TrialRecord r;
  auto at = [&](const char* name) { return column(name); };
  r.fold = static_cast<int>(integer(at("fold"), 0, kIntMax));
  r.phase = f[at("phase")];
  r.trial = static_cast<int>(integer(at("trial"), 0, kIntMax));
  r.controller = f[at("controller")];
  r.object = f[at("object")];
  r.object_x_m = number(at("object_x_m"));
  r.object_y_m = number(at("object_y_m"));
  r.object_yaw_deg = number(at("object_yaw_deg"));
  r.fingers = static_cast<int>(integer(at("fingers"), 2, 3));
  r.initial_orientation_deg = number(at("initial_orientation_deg"));
  r.recommended_orientation_deg = optional(at("recommended_orientation_deg"));
  r.final_orientation_deg = number(at("final_orientation_deg"));
  r.error_deg = optional(at("error_deg"));
  r.correction_deg = optional(at("correction_deg"));
  if (!f[at("correct")].empty()) r.correct = flag(at("correct"));
  r.mu0 = optional(at("mu0"));
  r.probes = static_cast<int>(integer(at("probes"), 0, kIntMax));
  r.stable_measured = !f[at("stable")].empty();
  if (r.stable_measured) r.stable = flag(at("stable"));
  r.outlier = flag(at("outlier"));
  r.recorded_orientation_deg = optional(at("recorded_orientation_deg"));
  r.feature_id = static_cast<int>(integer(at("feature_id"), -1, kIntMax));
  r.model_features = static_cast<int>(integer(at("model_features"), 0, kIntMax));
  r.hand_center_error_m = number(at("hand_center_error_m"));
  r.sim_steps = integer(at("sim_steps"), 0, 1000000000000000LL);
  r.new_features = flag(at("new_features"));
  const int optima = at("oracle_optima");
  if (f[optima] == "all") {
    r.oracle_all_optimal = true;
  } else if (!f[optima].empty()) {
    r.oracle_optima = static_cast<int>(integer(optima, 0, kIntMax));
  }
  r.oracle_mu0 = optional(at("oracle_mu0"));
  if (!f[at("train_pass")].empty()) {
    r.train_pass = static_cast<int>(integer(at("train_pass"), 1, kIntMax));
  }
  r.scene_object = static_cast<int>(integer(at("scene_object"), 0, 7));
  r.scene_grasp = static_cast<int>(integer(at("scene_grasp"), 0, 7));
  r.blocked_descents = static_cast<int>(integer(at("blocked_descents"), 0, kIntMax));
  r.recommended_offset_x_m = optional(at("recommended_offset_x_m"));
  r.recommended_offset_y_m = optional(at("recommended_offset_y_m"));
  r.final_offset_x_m = number(at("final_offset_x_m"));
  r.final_offset_y_m = number(at("final_offset_y_m"));
  r.best_offset_x_m = optional(at("best_offset_x_m"));
  r.best_offset_y_m = optional(at("best_offset_y_m"));
  for (int k = 0; k < 3; ++k) {
    const std::string n = std::to_string(k);
    r.recommended_azimuth_deg[k] = optional(column(("recommended_azimuth_" + n + "_deg").c_str()));
    r.final_azimuth_deg[k] = optional(column(("final_azimuth_" + n + "_deg").c_str()));
    r.best_azimuth_deg[k] = optional(column(("best_azimuth_" + n + "_deg").c_str()));
  }
  r.sim_warning = f[at("sim_warning")];
  return r;
}

void sort_records(std::vector<TrialRecord>& records) {
  auto key = [](const TrialRecord& r) {
    return std::make_tuple(r.fold, r.phase == "train" ? 0 : 1, r.train_pass, r.controller, r.trial,
                           r.scene_grasp, r.fingers);
  };
  std::stable_sort(records.begin(), records.end(),
                   [&](const TrialRecord& a, const TrialRecord& b) { return key(a) < key(b); });
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

nlohmann::json number_or_null(double x) {
  if (!std::isfinite(x)) return nullptr;
  // Round to 1e-9 so the JSON text does not carry summation noise.
  return std::round(x * 1e9) / 1e9;
}

nlohmann::json error_stats(const std::vector<const TrialRecord*>& rows) {
  std::vector<double> errors;
  std::set<std::string> objects;
  int correct = 0, outliers = 0, poor_outliers = 0;
  bool nothing_to_predict = false;
  for (const TrialRecord* r : rows) {
    nothing_to_predict = nothing_to_predict || r->oracle_all_optimal;
    if (!r->error_deg) continue;
    errors.push_back(*r->error_deg);
    objects.insert(r->object);
    const bool right = r->correct && *r->correct;
    correct += right ? 1 : 0;
    outliers += r->outlier ? 1 : 0;
    poor_outliers += (r->outlier && !right) ? 1 : 0;
  }
  if (errors.empty() && nothing_to_predict) return nullptr;
  double sum = 0;
  for (double e : errors) sum += std::fabs(e);
  nlohmann::json j;
  j["trials"] = errors.size();
  j["median_error_deg"] = number_or_null(median(errors));
  j["correct_rate"] =
      errors.empty() ? nlohmann::json(nullptr) : number_or_null(double(correct) / errors.size());
  j["mean_abs_error_deg"] =
      errors.empty() ? nlohmann::json(nullptr) : number_or_null(sum / errors.size());
  j["objects"] = objects;
  // The paper's "most poor recommendations occur on outliers" (docs/evaluation.md).
  j["outliers"] = outliers;
  const size_t poor = errors.size() - static_cast<size_t>(correct);
  j["poor_on_outliers"] =
      poor == 0 ? nlohmann::json(nullptr) : number_or_null(double(poor_outliers) / poor);
  return j;
}

std::optional<double> recommended_azimuth_error_deg(const TrialRecord& r) {
  double worst = -1;
  for (size_t k = 0; k < r.best_azimuth_deg.size(); ++k) {
    const bool has_best = r.best_azimuth_deg[k].has_value();
    if (has_best != r.recommended_azimuth_deg[k].has_value()) return std::nullopt;
    if (has_best) {
      worst =
          std::max(worst, dist_deg(*r.recommended_azimuth_deg[k], *r.best_azimuth_deg[k], 360.0));
    }
  }
  if (worst < 0) return std::nullopt;
  return worst;
}

nlohmann::json controller_stats(const std::vector<const TrialRecord*>& rows) {
  std::vector<double> mu0s, probes, final_error_m, recommended_error_m, azimuth_error_deg;
  int single = 0, over20 = 0, stable = 0, stable_measured = 0, infeasible = 0, warnings = 0;
  size_t scored = 0;
  for (const TrialRecord* r : rows) {
    if (!r->sim_warning.empty()) {
      ++warnings;  // never scored as a normal grasp
      continue;
    }
    ++scored;
    if (r->mu0) {
      mu0s.push_back(*r->mu0);
    } else {
      ++infeasible;
    }
    probes.push_back(r->probes);
    single += r->probes == 1;
    over20 += r->probes > 20;
    stable += r->stable_measured && r->stable;
    stable_measured += r->stable_measured;
    if (const std::optional<double> e = recommended_azimuth_error_deg(*r)) {
      azimuth_error_deg.push_back(*e);
    }
    if (r->best_offset_x_m && r->best_offset_y_m) {
      const double bx = *r->best_offset_x_m, by = *r->best_offset_y_m;
      final_error_m.push_back(std::hypot(r->final_offset_x_m - bx, r->final_offset_y_m - by));
      if (r->recommended_offset_x_m && r->recommended_offset_y_m) {
        recommended_error_m.push_back(
            std::hypot(*r->recommended_offset_x_m - bx, *r->recommended_offset_y_m - by));
      }
    }
  }
  const double n = static_cast<double>(scored);
  const bool none = scored == 0;
  nlohmann::json j;
  j["trials"] = scored;
  j["sim_warnings"] = warnings;
  j["mu0_median"] = number_or_null(median(mu0s));
  j["mu0_p90"] = number_or_null(quantile(mu0s, 0.9));
  j["probes_median"] = number_or_null(median(probes));
  j["single_probe_fraction"] = none ? nlohmann::json(nullptr) : number_or_null(single / n);
  j["over20_fraction"] = none ? nlohmann::json(nullptr) : number_or_null(over20 / n);
  // Over the rows whose stability was measured (grasp.hold_test); null when none was.
  j["stable_fraction"] = stable_measured == 0 ? nlohmann::json(nullptr)
                                              : number_or_null(double(stable) / stable_measured);
  j["infeasible_fraction"] = none ? nlohmann::json(nullptr) : number_or_null(infeasible / n);
  // The hand position against the oracle's best (docs/evaluation.md): where the palm axis ended,
  // and where the recommendation put it (rows with a recommended configuration only); metres.
  j["final_hand_error_median_m"] = number_or_null(median(final_error_m));
  j["recommended_hand_error_median_m"] = number_or_null(median(recommended_error_m));
  // The recommended finger azimuths against the oracle's placement: per row the largest circular
  // distance over the fingers (degrees), the median over the rows that have both.
  j["recommended_azimuth_error_median_deg"] = number_or_null(median(azimuth_error_deg));
  return j;
}

}  // namespace graspcue::app
