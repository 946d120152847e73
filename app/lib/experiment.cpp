#include "app/lib/experiment.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "app/lib/config.h"
#include "app/lib/observation_cache.h"
#include "app/lib/outputs.h"
#include "app/lib/parallel.h"
#include "app/lib/progress.h"
#include "app/lib/run_store.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "app/version.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/rng.h"
#include "core/sha256.h"
#include "learning/learner.h"
#include "mesh/mesh_loader.h"
#include "physics/grasp.h"
#include "render/renderer.h"
#include "vision/planes.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// ---------------------------------------------------------------------------------------------
// Units of work. A unit is the smallest piece that is committed durably: a fold's whole training
// stream (checkpointed every few trials), or one test / native grasp.

enum class UnitKind { kTrain, kVisionTest, kNative };

struct Unit {
  UnitKind kind = UnitKind::kNative;
  int fold = 0;
  int scene = -1;   // test / native units
  int fingers = 0;  // native: 2 or 3; vision test: 0 (choose) or fixed
  std::string controller;
  std::string id;  // file name in .state/
  int group = -1;  // train unit and the vision tests of its fold share a group (same shard)
};

std::vector<int> finger_counts(const ExperimentConfig& c) {
  if (c.fingers.choose()) return {2, 3};
  return {c.fingers.value};
}

bool has_controller(const ExperimentConfig& c, Controller name) {
  for (const auto& k : c.compare.controllers) {
    if (k == name) return true;
  }
  return false;
}

bool runs_vision(const ExperimentConfig& c) {
  return c.kind != ExperimentKind::kNative && has_controller(c, Controller::kVision);
}

std::vector<Unit> plan_units(const ExperimentConfig& c, const std::vector<Scene>& scenes) {
  std::vector<Unit> units;
  const int folds = fold_count(c);
  if (runs_vision(c)) {
    for (int k = 0; k < folds; ++k) {
      Unit u;
      u.kind = UnitKind::kTrain;
      u.fold = k;
      u.controller = "vision";
      u.id = "train-fold" + std::to_string(k);
      u.group = k;
      units.push_back(u);
    }
    // Online runs predict-then-learn within the training stream; crossval tests every scene of
    // fold k with the model trained without it.
    if (c.kind == ExperimentKind::kCrossval) {
      for (const Scene& s : scenes) {
        Unit u;
        u.kind = UnitKind::kVisionTest;
        u.fold = s.fold;
        u.scene = s.index;
        u.fingers = c.fingers.value;
        u.controller = "vision";
        u.id = "test-fold" + std::to_string(s.fold) + "-vision-" + std::to_string(s.index);
        u.group = s.fold;
        units.push_back(u);
      }
    }
  }
  for (const Controller controller : c.compare.controllers) {
    if (controller == Controller::kVision) continue;
    const int fingers = controller == Controller::kNative2 ? 2 : 3;
    const std::string ctrl = to_string(controller);
    for (const Scene& s : scenes) {
      Unit u;
      u.kind = UnitKind::kNative;
      u.fold = s.fold;
      u.scene = s.index;
      u.fingers = fingers;
      u.controller = ctrl;
      u.id = "test-fold" + std::to_string(s.fold) + "-" + ctrl + "-" + std::to_string(s.index);
      units.push_back(u);
    }
  }
  return units;
}

// Shard of a unit: groups (a fold's training and its tests) round-robin first, then the
// independent native grasps round-robin after them.
int shard_of(const Unit& u, int group_count, int native_ordinal, int shards) {
  if (u.group >= 0) return u.group % shards;
  return (group_count + native_ordinal) % shards;
}

// Whether fold `fold`'s training stream learns from scene `s`: every scene, except in
// cross-validation the fold's own (test) scenes.
bool trains_on(const ExperimentConfig& c, const Scene& s, int fold) {
  return c.kind != ExperimentKind::kCrossval || s.fold != fold;
}

// Grasps a unit records: a training unit grasps each of its scenes once per finger count, every
// other unit grasps once.
int unit_grasp_count(const ExperimentConfig& c, const std::vector<Scene>& scenes, const Unit& u) {
  if (u.kind != UnitKind::kTrain) return 1;
  int n = 0;
  for (const Scene& s : scenes) n += trains_on(c, s, u.fold) ? 1 : 0;
  return n * static_cast<int>(finger_counts(c).size());
}

// ---------------------------------------------------------------------------------------------
// The immutable part of a run (MuJoCo-style model): configuration, objects, renderer, scenes, the
// trial stages' options; and the observations in flight (observation_cache.h).

class RunModel {
 public:
  RunModel(const ExperimentConfig& config, size_t observation_budget_bytes)
      : config_(config),
        renderer_(config.render),
        scenes_(plan_scenes(config)),
        cache_(scenes_.size(), observation_budget_bytes) {
    for (const std::string& name : config.scene.objects) {
      objects_.push_back(mesh::resolve_object(name, config.scene.mesh_scale,
                                              config.scene.mesh_up[0], "scene.objects"));
      surfaces_.push_back(physics::build_object_surface(*objects_.back()));
    }
    setup_ = trial_setup(config);
  }

  const ExperimentConfig& config() const { return config_; }
  const trial::TrialSetup& setup() const { return setup_; }
  const std::vector<Scene>& scenes() const { return scenes_; }
  const ObjectPtr& object(const Scene& s) const { return objects_[s.object_index]; }
  trial::TrialScene trial_scene(const Scene& s) const {
    return {static_cast<uint64_t>(config_.seed), s.index, object(s), s.pose,
            surfaces_[s.object_index]};
  }

  // Thread-safe. Every use planned with expect_use() ends with done_with().
  std::shared_ptr<const trial::Observation> observation(int scene) const {
    return cache_.get(scene, [&] {
      return trial::observe(renderer_, trial_scene(scenes_[scene]), config_.servo);
    });
  }
  void expect_use(int scene) const { cache_.expect(scene); }
  void done_with(int scene) const { cache_.release(scene); }

 private:
  ExperimentConfig config_;
  render::Renderer renderer_;
  std::vector<Scene> scenes_;
  std::vector<ObjectPtr> objects_;
  std::vector<std::shared_ptr<const physics::ObjectSurface>> surfaces_;  // by object index
  trial::TrialSetup setup_;
  mutable ObservationCache cache_;
};

// The row of one grasp of a trial.
TrialRecord record_of(const Scene& s, const trial::Observation& obs, const trial::TrialResult& t) {
  const physics::GraspResult& g = t.grasp;
  TrialRecord r;
  r.fold = s.fold;
  r.trial = s.index;
  r.object = s.object;
  r.object_x_m = s.pose.x;
  r.object_y_m = s.pose.y;
  r.object_yaw_deg = s.pose.yaw_deg;
  r.fingers = t.decision.fingers;
  r.initial_orientation_deg = wrap_deg(t.decision.start_deg);
  r.final_orientation_deg = g.final_orientation_deg;
  r.mu0 = g.mu0;
  r.probes = g.probes;
  r.stable = g.stable;
  r.sim_steps = g.sim_steps;
  r.sim_warning = g.health_warning;
  r.hand_center_error_m =
      std::hypot(obs.hand_center_xy.x() - s.pose.x, obs.hand_center_xy.y() - s.pose.y);
  const learning::Recommendation& rec = t.decision.recommendation;
  if (rec.has_value) r.recommended_orientation_deg = wrap_deg(rec.theta_hand_deg);
  r.feature_id = rec.feature_id;
  r.model_features = t.model_features;
  if (t.learned) {
    r.recorded_orientation_deg = t.learned->signal.recorded_deg;
    r.outlier = t.learned->signal.outlier;
    r.new_features = !t.learned->outcome.new_features.empty();
  }
  return r;
}

// A grasp whose simulation failed a health check has no meaningful end state: no error.
void set_error(TrialRecord* r, const ObjectModel& object, double t_e) {
  if (!r->sim_warning.empty()) return;
  r->error_deg = symmetric_error_deg(r->initial_orientation_deg, r->final_orientation_deg,
                                     object.symmetry_period_deg);
  r->correct = *r->error_deg < t_e;
}

// ---------------------------------------------------------------------------------------------
// Durable state in DIR/.state/: train-foldK.json checkpoints and one CSV row per test unit.

struct TrainState {
  int done = 0;  // training scenes finished
  std::vector<TrialRecord> records;
  std::unique_ptr<trial::LearnedModel> model;
};

nlohmann::json train_state_json(const TrainState& st, const std::string& id) {
  nlohmann::json j;
  j["unit"] = id;
  j["done"] = st.done;
  j["records"] = nlohmann::json::array();
  for (const auto& r : st.records) j["records"].push_back(trials_csv_row(r));
  j["learner"] = st.model->learner().to_json();
  return j;
}

bool load_train_state(const fs::path& file, const ExperimentConfig& c, TrainState* st) {
  const std::optional<nlohmann::json> j = read_checkpoint(file);
  if (!j) return false;
  try {
    st->done = j->at("done").get<int>();
    st->records.clear();
    for (const auto& row : j->at("records")) {
      st->records.push_back(parse_trials_csv_row(row.get<std::string>(), file.string()));
    }
    st->model = std::make_unique<trial::LearnedModel>(
        learning::Learner::from_json(j->at("learner"), c.learning, file.string()));
  } catch (const nlohmann::json::exception& e) {
    throw BadInput("--resume: " + file.string() + ": damaged checkpoint (" + e.what() + ")");
  }
  return true;
}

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

// Every unit observes the scenes it grasps: a training unit each scene its stream learns from,
// every other unit its one scene.
void plan_observation_uses(const RunModel& model, const std::vector<Unit>& units) {
  for (const Unit& u : units) {
    if (u.kind != UnitKind::kTrain) {
      model.expect_use(u.scene);
      continue;
    }
    for (const Scene& s : model.scenes()) {
      if (trains_on(model.config(), s, u.fold)) model.expect_use(s.index);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The event loop of one training stream (the train fold(s) of fold k, or the online stream).

class TrainLoop {
 public:
  TrainLoop(const RunModel& model, int fold, Progress* progress)
      : model_(model), c_(model.config()), fold_(fold), progress_(progress) {}

  void run(TrainState* st, const fs::path& checkpoint, int checkpoint_every) {
    if (!st->model) st->model = std::make_unique<trial::LearnedModel>(c_.learning);
    std::vector<const Scene*> stream;
    for (const Scene& s : model_.scenes()) {
      if (trains_on(c_, s, fold_)) stream.push_back(&s);
    }
    const int per_scene = static_cast<int>(finger_counts(c_).size());
    progress_->add_done(st->done * per_scene);
    for (size_t i = 0; i < static_cast<size_t>(st->done) && i < stream.size(); ++i) {
      model_.done_with(stream[i]->index);  // resumed from the checkpoint
    }
    for (size_t i = static_cast<size_t>(st->done); i < stream.size(); ++i) {
      learn_from(*stream[i], st);
      model_.done_with(stream[i]->index);
      st->done = static_cast<int>(i) + 1;
      progress_->add_done(per_scene);
      if (st->done % checkpoint_every == 0 || st->done == static_cast<int>(stream.size())) {
        write_checkpoint(checkpoint, train_state_json(*st, checkpoint.stem().string()));
      }
    }
  }

 private:
  // One scene: observed and perceived once, then a training trial of each finger count's model
  // (with fingers = "choose" both models learn from their own grasp).
  void learn_from(const Scene& s, TrainState* st) {
    const std::shared_ptr<const trial::Observation> obs = model_.observation(s.index);
    const trial::TrialScene scene = model_.trial_scene(s);
    const vision::ImagePlanes planes = trial::perceive(*obs, c_.vision);
    for (int fingers : finger_counts(c_)) {
      const uint64_t stream = static_cast<uint64_t>(fold_) * 16 + static_cast<uint64_t>(fingers);
      const trial::TrialResult t = trial::run_training_trial(model_.setup(), scene, *obs, planes,
                                                             *st->model, fingers, stream);
      TrialRecord r = record_of(s, *obs, t);
      r.fold = fold_;
      r.phase = "train";
      r.controller = "vision";
      set_error(&r, *model_.object(s), c_.learning.error_threshold_deg);
      st->records.push_back(r);
    }
  }

  const RunModel& model_;
  const ExperimentConfig& c_;
  int fold_;
  Progress* progress_;
};

// ---------------------------------------------------------------------------------------------
// Test and native grasps: no learning; the vision controller uses its fold's trained model.

struct FoldModels {
  std::map<int, std::unique_ptr<trial::LearnedModel>> models;  // by fold
  std::map<int, int> fallback_fingers;  // by fold: finger count with the lower mean training mu0
};

int fallback_fingers(const std::vector<TrialRecord>& train) {
  double sum[4] = {0, 0, 0, 0};
  int n[4] = {0, 0, 0, 0};
  for (const auto& r : train) {
    if (r.mu0 && (r.fingers == 2 || r.fingers == 3)) {
      sum[r.fingers] += *r.mu0;
      n[r.fingers]++;
    }
  }
  if (n[3] > 0 && (n[2] == 0 || sum[3] / n[3] < sum[2] / n[2])) return 3;
  return 2;
}

TrialRecord run_test_unit(const RunModel& model, const Unit& u, const FoldModels& folds) {
  const ExperimentConfig& c = model.config();
  const Scene& s = model.scenes()[u.scene];
  const std::shared_ptr<const trial::Observation> obs = model.observation(s.index);
  const trial::TrialScene scene = model.trial_scene(s);
  if (u.kind == UnitKind::kNative) {
    TrialRecord r =
        record_of(s, *obs, trial::run_native_trial(model.setup(), scene, *obs, u.fingers));
    r.phase = "test";
    r.controller = u.controller;
    return r;
  }
  const trial::TrialResult t =
      trial::run_test_trial(model.setup(), scene, *obs, *folds.models.at(u.fold), c.fingers.value,
                            folds.fallback_fingers.at(u.fold));
  TrialRecord r = record_of(s, *obs, t);
  r.phase = "test";
  r.controller = "vision";
  set_error(&r, *model.object(s), c.learning.error_threshold_deg);
  return r;
}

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

RunSummary run_experiment(const ExperimentConfig& config, const std::string& config_toml,
                          const RunOptions& options) {
  const auto t0 = Clock::now();
  // Resolves objects first: a bad mesh fails before any file is written.
  RunModel model(config, options.observation_cache_bytes);
  const std::vector<Unit> all_units = plan_units(config, model.scenes());
  int groups = 0;
  for (const Unit& u : all_units) groups = std::max(groups, u.group + 1);
  std::vector<Unit> mine;
  int native_ordinal = 0;
  for (const Unit& u : all_units) {
    const int shard = shard_of(u, groups, u.group < 0 ? native_ordinal++ : 0, options.shard_count);
    if (shard == options.shard_index) mine.push_back(u);
  }

  prepare_run_folder(options.out_dir, config_toml, options.resume);
  const FolderLock lock = lock_run_folder(options.out_dir);
  claim_part(options.out_dir, config_toml, options.shard_index, options.shard_count,
             options.resume);

  int total = 0;
  for (const Unit& u : mine) total += unit_grasp_count(config, model.scenes(), u);
  plan_observation_uses(model, mine);
  Progress progress(options.out_dir / "progress.json", total, options.progress_line);
  std::atomic<int> ran{0};

  // Stage 1: training streams (sequential inside, parallel across folds) and native grasps.
  std::vector<const Unit*> stage1, stage2;
  for (const Unit& u : mine) (u.kind == UnitKind::kVisionTest ? stage2 : stage1).push_back(&u);
  FoldModels folds;
  std::mutex folds_mutex;
  TrialJournal journal(state_dir(options.out_dir) / "journal", options.sync_interval_s, true);
  auto run_unit = [&](const Unit& u) {
    const fs::path file = state_dir(options.out_dir) / (u.id + ".json");
    if (u.kind == UnitKind::kTrain) {
      TrainState st;
      load_train_state(file, config, &st);
      const int before = st.done;
      TrainLoop(model, u.fold, &progress).run(&st, file, std::max(1, options.checkpoint_every));
      ran += (st.done - before) * static_cast<int>(finger_counts(config).size());
      std::lock_guard<std::mutex> l(folds_mutex);
      folds.fallback_fingers[u.fold] = fallback_fingers(st.records);
      folds.models[u.fold] = std::move(st.model);
      return;
    }
    if (journal.find(u.id)) {
      model.done_with(u.scene);
      progress.add_done(1);
      return;
    }
    const TrialRecord r = run_test_unit(model, u, folds);
    model.done_with(u.scene);
    journal.append(u.id, r);
    ++ran;
    progress.add_done(1);
  };
  parallel_for(options.jobs, stage1.size(), [&](size_t i) { run_unit(*stage1[i]); });
  parallel_for(options.jobs, stage2.size(), [&](size_t i) { run_unit(*stage2[i]); });
  journal.sync();
  progress.finish();

  RunSummary summary;
  summary.grasps_run = ran.load();
  Collected collected;
  summary.complete = collect_state(options.out_dir, config, mine, journal, &collected);
  summary.grasps = static_cast<int>(collected.records.size());
  if (!summary.complete) throw RunFailure("run incomplete: a unit's state is missing");
  if (options.shard_count == 1) {
    sort_records(collected.records);
    write_final_outputs(options.out_dir, config, config_toml, collected.records, collected.models);
    summary.results = make_results(config, collected.records);
  }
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
                            std::to_string(r.trial) + "/" + std::to_string(r.fingers);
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
