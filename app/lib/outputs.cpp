#include "app/lib/outputs.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <set>

#include "app/lib/report.h"
#include "app/version.h"
#include "core/atomic_file.h"
#include "core/sha256.h"

namespace graspcue::app {
namespace fs = std::filesystem;

namespace {

std::vector<const TrialRecord*> select(const std::vector<TrialRecord>& records,
                                       const std::function<bool(const TrialRecord&)>& keep) {
  std::vector<const TrialRecord*> out;
  for (const auto& r : records) {
    if (keep(r)) out.push_back(&r);
  }
  return out;
}

// Rows that measure the vision controller's predictions: crossval test rows; for online runs the
// stream itself (each trial is predicted before it is learned from).
bool is_vision_eval(const ExperimentConfig& c, const TrialRecord& r) {
  if (r.controller != "vision") return false;
  return c.kind == ExperimentKind::kOnline ? r.phase == "train" : r.phase == "test";
}

}  // namespace

std::string trials_csv(const std::vector<TrialRecord>& records) {
  std::string out = trials_csv_header();
  for (const auto& r : records) out += trials_csv_row(r);
  return out;
}

namespace {

// Scenes with several objects (docs/physics.md, "Grasping in clutter"): the grasps of each place
// in a scene's sequence (the first grasp meets all N objects, the last one alone), per controller,
// with the share of grasps the neighbours kept from starting at all.
nlohmann::json scene_grasp_results(const ExperimentConfig& c,
                                   const std::vector<TrialRecord>& records) {
  nlohmann::json out = nlohmann::json::array();
  for (int k = 0; k < c.scene.objects_per_scene; ++k) {
    nlohmann::json g;
    g["scene_grasp"] = k;
    g["objects_on_table"] = c.scene.objects_per_scene - k;
    g["vision_test"] = error_stats(select(
        records, [&](const TrialRecord& r) { return is_vision_eval(c, r) && r.scene_grasp == k; }));
    nlohmann::json ctrls = nlohmann::json::object();
    for (const Controller controller : c.compare.controllers) {
      const std::string ctrl = to_string(controller);
      const auto rows = select(records, [&](const TrialRecord& r) {
        if (r.controller != ctrl || r.scene_grasp != k) return false;
        return controller == Controller::kVision ? is_vision_eval(c, r) : true;
      });
      if (rows.empty()) continue;
      nlohmann::json st = controller_stats(rows);
      int blocked_start = 0, met_neighbour = 0;
      for (const TrialRecord* r : rows) {
        blocked_start += r->blocked_descents > 0 && r->probes == r->blocked_descents;
        met_neighbour += r->blocked_descents > 0;
      }
      const double n = static_cast<double>(rows.size());
      st["blocked_start_fraction"] = number_or_null(blocked_start / n);
      st["lowered_onto_neighbour_fraction"] = number_or_null(met_neighbour / n);
      ctrls[ctrl] = st;
    }
    g["controllers"] = ctrls;
    out.push_back(g);
  }
  return out;
}

}  // namespace

nlohmann::json make_results(const ExperimentConfig& c, const std::vector<TrialRecord>& records) {
  nlohmann::json j;
  j["schema"] = 1;
  j["name"] = c.name;
  j["kind"] = to_string(c.kind);
  int warnings = 0;  // trials whose simulation failed a health check (docs/physics.md)
  for (const auto& r : records) warnings += !r.sim_warning.empty();
  j["sim_warnings"] = warnings;
  j["folds"] = nlohmann::json::array();
  std::set<int> fold_ids;
  for (const auto& r : records) {
    if (r.controller == "vision") fold_ids.insert(r.fold);
  }
  for (int k : fold_ids) {
    nlohmann::json f;
    f["fold"] = k;
    f["train"] = error_stats(select(records, [&](const TrialRecord& r) {
      return r.controller == "vision" && r.phase == "train" && r.fold == k;
    }));
    f["test"] = error_stats(
        select(records, [&](const TrialRecord& r) { return is_vision_eval(c, r) && r.fold == k; }));
    j["folds"].push_back(f);
  }
  const auto eval = select(records, [&](const TrialRecord& r) { return is_vision_eval(c, r); });
  // Pooled over the objects whose rows have an error (docs/evaluation.md): an object on which
  // every orientation is optimal has nothing to predict and is left out, and the pool is named.
  const nlohmann::json all = error_stats(eval);
  auto pooled = [&](const char* key) { return all.is_null() ? nlohmann::json(nullptr) : all[key]; };
  nlohmann::json summary;
  summary["test_median_error_deg"] = pooled("median_error_deg");
  summary["test_correct_rate"] = pooled("correct_rate");
  summary["test_mean_abs_error_deg"] = pooled("mean_abs_error_deg");
  summary["test_trials"] = all.is_null() ? nlohmann::json(0) : all["trials"];
  summary["pooled_objects"] = all.is_null() ? nlohmann::json::array() : all["objects"];
  int recommended = 0;
  for (const TrialRecord* r : eval) recommended += r->recommended_orientation_deg.has_value();
  summary["test_recommended_rate"] =
      eval.empty() ? nlohmann::json(nullptr)
                   : nlohmann::json(std::round(1e9 * recommended / double(eval.size())) / 1e9);
  summary["per_object"] = nlohmann::json::object();
  summary["finger_choice"] = nlohmann::json::object();
  for (const std::string& obj : c.scene.objects) {
    const auto rows = select(
        records, [&](const TrialRecord& r) { return is_vision_eval(c, r) && r.object == obj; });
    nlohmann::json st = error_stats(rows);
    int rec = 0, two = 0, three = 0;
    for (const TrialRecord* r : rows) {
      rec += r->recommended_orientation_deg.has_value();
      (r->fingers == 2 ? two : three)++;
    }
    // Null stays null: every orientation is optimal, there is nothing to predict.
    if (!st.is_null()) {
      st["recommended_rate"] =
          rows.empty() ? nlohmann::json(nullptr)
                       : nlohmann::json(std::round(1e9 * rec / double(rows.size())) / 1e9);
    }
    summary["per_object"][obj] = st;
    summary["finger_choice"][obj] = {{"2", two}, {"3", three}};
  }
  j["summary"] = summary;
  nlohmann::json ctrls = nlohmann::json::object();
  for (const Controller controller : c.compare.controllers) {
    const std::string ctrl = to_string(controller);
    auto keep = [&](const TrialRecord& r) {
      if (r.controller != ctrl) return false;
      return controller == Controller::kVision ? is_vision_eval(c, r) : true;
    };
    const auto rows = select(records, keep);
    if (rows.empty()) continue;
    nlohmann::json st = controller_stats(rows);
    st["per_object"] = nlohmann::json::object();
    for (const std::string& obj : c.scene.objects) {
      st["per_object"][obj] = controller_stats(
          select(records, [&](const TrialRecord& r) { return keep(r) && r.object == obj; }));
    }
    ctrls[ctrl] = st;
  }
  j["controllers"] = ctrls;
  if (c.scene.objects_per_scene > 1) j["scene_grasps"] = scene_grasp_results(c, records);
  return j;
}

void write_final_outputs(const fs::path& dir, const ExperimentConfig& config,
                         const std::string& config_toml, const std::vector<TrialRecord>& records,
                         const std::map<int, nlohmann::json>& models) {
  std::vector<std::string> files = {"config.toml"};
  write_file_atomic(dir / "trials.csv", trials_csv(records));
  files.push_back("trials.csv");
  const nlohmann::json results = make_results(config, records);
  write_file_atomic(dir / "results.json", results.dump(2) + "\n");
  files.push_back("results.json");
  for (const std::string& f : write_report(dir, config, records, models, results)) {
    files.push_back(f);
  }
  nlohmann::json manifest;
  manifest["schema"] = 1;
  manifest["program"] = "graspcue";
  manifest["program_version"] = kVersion;
  manifest["name"] = config.name;
  manifest["seed"] = config.seed;
  manifest["kind"] = to_string(config.kind);
  manifest["config_sha256"] = sha256_hex(config_toml);
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  manifest["host"] = host;
  std::error_code ec;
  manifest["out_dir"] = fs::absolute(dir, ec).string();
  const std::time_t now = std::time(nullptr);
  char stamp[64];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  manifest["written_at"] = stamp;
  nlohmann::json hashes = nlohmann::json::object();
  for (const std::string& f : files) hashes[f] = sha256_hex(read_file(dir / f, "manifest"));
  manifest["files"] = hashes;
  write_file_atomic(dir / "manifest.json", manifest.dump(2) + "\n");
}

}  // namespace graspcue::app
