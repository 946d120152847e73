#include "app/lib/experiment.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "app/lib/config.h"
#include "app/lib/outputs.h"
#include "app/lib/parallel.h"
#include "app/lib/progress.h"
#include "app/lib/run_plan.h"
#include "app/lib/run_store.h"
#include "app/lib/run_units.h"
#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The journal of single-grasp units (DIR/.state/journal, run_store.h): one trials.csv row per
// unit id. A row that no longer parses counts as damaged, so the unit is redone.
class TrialJournal {
 public:
  TrialJournal(const fs::path& path, double sync_interval_s, bool writable)
      : origin_(path.string()),
        journal_(path, sync_interval_s, writable, [origin = origin_](const std::string& row) {
          try {
            parse_trials_csv_row(row, origin);
            return true;
          } catch (const BadInput&) {
            return false;
          }
        }) {}

  // As a resumed run reads it back, so results never depend on whether a unit was run by this
  // process or loaded from the journal.
  std::optional<TrialRecord> find(const std::string& id) const {
    const std::optional<std::string> row = journal_.find(id);
    if (!row) return std::nullopt;
    return parse_trials_csv_row(*row, origin_);
  }

  void append(const std::string& id, const TrialRecord& r) {
    std::string row = trials_csv_row(r);
    row.pop_back();  // newline
    journal_.append(id, row);
  }

  void sync() { journal_.sync(); }

 private:
  std::string origin_;
  Journal journal_;
};

// ---------------------------------------------------------------------------------------------
// The run folder (its checks and files are in run_store.h): lock.

// The run folder's lock (DIR/.lock), held while a process writes the folder.
FolderLock lock_run_folder(const fs::path& dir) {
  return FolderLock(dir / ".lock",
                    "--out: " + dir.string() + " is in use by another graspcue process");
}

struct Collected {
  std::vector<TrialRecord> records;
  std::map<int, nlohmann::json> models;
};

// Reads the committed state of `units` from a run folder; returns false if any is missing.
bool collect_state(const fs::path& dir, const ExperimentConfig& c, const std::vector<Unit>& units,
                   const TrialJournal& journal, Collected* out) {
  bool complete = true;
  for (const Unit& u : units) {
    if (u.kind == UnitKind::kTrain) {
      TrainState st;
      if (!load_train_state(state_dir(dir) / (u.id + ".json"), c, &st)) {
        complete = false;
        continue;
      }
      out->records.insert(out->records.end(), st.records.begin(), st.records.end());
      out->models[u.fold] = st.model->learner().to_json();
    } else {
      std::optional<TrialRecord> r = journal.find(u.id);
      if (!r) {
        complete = false;
        continue;
      }
      out->records.push_back(*r);
    }
  }
  return complete;
}

}  // namespace

void parse_shard(const std::string& text, int* index0, int* count) {
  const auto slash = text.find('/');
  auto parse = [&](const std::string& s) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v <= 0 || v > 100000) {
      throw BadInput("--shard: expected I/N with 1 <= I <= N, got '" + text + "'");
    }
    return static_cast<int>(v);
  };
  if (slash == std::string::npos) {
    throw BadInput("--shard: expected I/N with 1 <= I <= N, got '" + text + "'");
  }
  const int i = parse(text.substr(0, slash)), n = parse(text.substr(slash + 1));
  if (i > n) throw BadInput("--shard: expected I/N with 1 <= I <= N, got '" + text + "'");
  *index0 = i - 1;
  *count = n;
}

namespace {

// Runs a shard's units: training streams (sequential inside, parallel across folds) and native
// grasps first, then the vision tests that need the trained models. Every unit's result is
// committed (checkpoint or journal) before the next starts.
class UnitRunner {
 public:
  UnitRunner(const RunModel& model, const RunOptions& options, Progress* progress)
      : model_(model),
        options_(options),
        progress_(progress),
        journal_(state_dir(options.out_dir) / "journal", options.sync_interval_s, true) {}

  void run(const std::vector<Unit>& units) {
    std::vector<const Unit*> stage1, stage2;
    for (const Unit& u : units) (u.kind == UnitKind::kVisionTest ? stage2 : stage1).push_back(&u);
    parallel_for(options_.jobs, stage1.size(), [&](size_t i) { run_unit(*stage1[i]); });
    parallel_for(options_.jobs, stage2.size(), [&](size_t i) { run_unit(*stage2[i]); });
    journal_.sync();
  }

  int grasps_run() const { return ran_.load(); }
  const TrialJournal& journal() const { return journal_; }

 private:
  void run_unit(const Unit& u) {
    if (u.kind == UnitKind::kTrain) {
      run_training(u);
      return;
    }
    if (!journal_.find(u.id)) {
      const TrialRecord r = run_test_unit(model_, u, folds_);
      journal_.append(u.id, r);
      ++ran_;
    }
    model_.done_with(u.scene);
    progress_->add_done(1);
  }

  void run_training(const Unit& u) {
    const fs::path file = state_dir(options_.out_dir) / (u.id + ".json");
    TrainState st;
    load_train_state(file, model_.config(), &st);
    const int before = st.done;
    run_training_unit(model_, u.fold, &st, file, std::max(1, options_.checkpoint_every), progress_);
    ran_ += (st.done - before) * static_cast<int>(finger_counts(model_.config()).size());
    std::lock_guard<std::mutex> l(folds_mutex_);
    folds_.fallback_fingers[u.fold] = fallback_fingers(st.records);
    folds_.models[u.fold] = std::move(st.model);
  }

  const RunModel& model_;
  const RunOptions& options_;
  Progress* progress_;
  TrialJournal journal_;
  FoldModels folds_;
  std::mutex folds_mutex_;
  std::atomic<int> ran_{0};
};

}  // namespace

RunSummary run_experiment(const ExperimentConfig& config, const std::string& config_toml,
                          const RunOptions& options) {
  const auto t0 = Clock::now();
  // The experiment's camera looks straight down (the paper's set-up, CONTRACT.md): a dataset's
  // camera variety would silently not apply, so it is refused.
  for (const auto& [key, value] :
       {std::pair<const char*, double>{"camera_tilt_min_deg", config.dataset.camera_tilt_min_deg},
        {"camera_tilt_max_deg", config.dataset.camera_tilt_max_deg},
        {"camera_yaw_min_deg", config.dataset.camera_yaw_min_deg},
        {"camera_yaw_max_deg", config.dataset.camera_yaw_max_deg}}) {
    if (value != 0.0) {
      throw BadInput(std::string("dataset.") + key +
                     ": is for `graspcue dataset` only; an experiment's camera looks straight "
                     "down (set it to 0)");
    }
  }
  // A test outlier turns its object after the image; beside other objects it would turn into them.
  if (config.scene.objects_per_scene > 1 && config.crossval.test_outliers > 0) {
    throw BadInput(
        "crossval.test_outliers: needs scene.objects_per_scene = 1 (an outlier's object "
        "is turned after the image and would turn into its neighbours)");
  }
  // Resolves objects first: a bad mesh fails before any file is written.
  RunModel model(config, options.observation_cache_bytes, options.render_cache);
  const std::vector<Unit> mine =
      units_of_shard(plan_units(config, model.scenes()), options.shard_index, options.shard_count);
  prepare_run_folder(options.out_dir, config_toml, options.resume);
  const FolderLock lock = lock_run_folder(options.out_dir);
  claim_part(options.out_dir, config_toml, options.shard_index, options.shard_count,
             options.resume);

  int total = 0;
  for (const Unit& u : mine) total += unit_grasp_count(config, model.scenes(), u);
  plan_observation_uses(model, mine);
  Progress progress(options.out_dir / "progress.json", total, options.progress_line);
  UnitRunner runner(model, options, &progress);
  runner.run(mine);
  progress.finish();

  RunSummary summary;
  summary.grasps_run = runner.grasps_run();
  Collected collected;
  summary.complete = collect_state(options.out_dir, config, mine, runner.journal(), &collected);
  summary.grasps = static_cast<int>(collected.records.size());
  if (!summary.complete) throw RunFailure("run incomplete: a unit's state is missing");
  if (options.shard_count == 1) {
    sort_records(collected.records);
    write_final_outputs(options.out_dir, config, config_toml, collected.records, collected.models);
    summary.results = make_results(config, collected.records);
  }
  if (options.render_cache) summary.render_cache = options.render_cache->stats();
  summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return summary;
}

RunSummary merge_parts(const std::vector<fs::path>& parts, const fs::path& out_dir) {
  const auto t0 = Clock::now();
  const PartSet set = read_parts(parts);
  const std::string& config_toml = set.config_toml;
  ConfigSource src;
  src.text = config_toml;
  src.origin = set.config_origin.string();
  const ExperimentConfig config = resolve_config(src);
  const RunModel model(config, 0);  // for the plan only: nothing is observed
  const std::vector<Unit> units = plan_units(config, model.scenes());
  Collected collected;
  bool complete = true;
  for (const fs::path& p : parts) {
    Collected part;
    const TrialJournal journal(state_dir(p) / "journal", 0, false);
    collect_state(p, config, units, journal, &part);  // each part holds only its own units
    collected.records.insert(collected.records.end(), part.records.begin(), part.records.end());
    for (auto& [fold, m] : part.models) collected.models[fold] = m;
  }
  // Every unit exactly once.
  std::set<std::string> keys;
  for (const auto& r : collected.records) {
    const std::string key = std::to_string(r.fold) + r.phase + r.controller +
                            std::to_string(r.trial) + "/" + std::to_string(r.fingers) + " pass " +
                            std::to_string(r.train_pass) + " grasp " +
                            std::to_string(r.scene_grasp);
    if (!keys.insert(key).second) throw BadInput("merge: parts overlap (" + key + " twice)");
  }
  int expected = 0;
  for (const Unit& u : units) expected += unit_grasp_count(config, model.scenes(), u);
  if (static_cast<int>(collected.records.size()) != expected) complete = false;
  if (!complete) {
    throw BadInput("merge: the parts hold " + std::to_string(collected.records.size()) + " of " +
                   std::to_string(expected) + " grasps; finish every shard first");
  }
  check_merge_target(out_dir, config_toml);
  make_dirs(out_dir);
  make_dirs(state_dir(out_dir));
  const FolderLock lock = lock_run_folder(out_dir);
  write_file_atomic(out_dir / "config.toml", config_toml);
  sort_records(collected.records);
  write_final_outputs(out_dir, config, config_toml, collected.records, collected.models);
  RunSummary summary;
  summary.complete = true;
  summary.grasps = static_cast<int>(collected.records.size());
  summary.results = make_results(config, collected.records);
  summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return summary;
}

}  // namespace graspcue::app
