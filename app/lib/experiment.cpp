#include "app/lib/experiment.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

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
#include "app/lib/observation.h"
#include "app/lib/outputs.h"
#include "app/lib/progress.h"
#include "app/lib/scene_plan.h"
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
#include "vision/features.h"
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
// The immutable part of a run (MuJoCo-style model): configuration, objects, renderer, scenes, and
// a cache of each scene's observation (rendered once, used by training and test units alike).

class RunModel {
 public:
  explicit RunModel(const ExperimentConfig& config)
      : config_(config), renderer_(config.render), scenes_(plan_scenes(config)) {
    for (const std::string& name : config.scene.objects) {
      objects_.push_back(mesh::resolve_object(name, config.scene.mesh_scale,
                                              config.scene.mesh_up[0], "scene.objects"));
    }
    slots_ = std::vector<Slot>(scenes_.size());
  }

  const ExperimentConfig& config() const { return config_; }
  const std::vector<Scene>& scenes() const { return scenes_; }
  const ObjectPtr& object(const Scene& s) const { return objects_[s.object_index]; }

  // Thread-safe, computed once per scene. Large runs would keep only what is in flight; at the
  // default size all observations together are ~130 MB.
  std::shared_ptr<const Observation> observation(int scene) const {
    Slot& slot = slots_[scene];
    std::call_once(slot.once, [&] {
      const Scene& s = scenes_[scene];
      slot.obs = std::make_shared<Observation>(observe_scene(
          renderer_, objects_[s.object_index], s.pose, static_cast<uint64_t>(config_.seed),
          static_cast<uint64_t>(scene), config_.servo));
    });
    return slot.obs;
  }

 private:
  struct Slot {
    std::once_flag once;
    std::shared_ptr<Observation> obs;
  };
  ExperimentConfig config_;
  render::Renderer renderer_;
  std::vector<Scene> scenes_;
  std::vector<ObjectPtr> objects_;
  mutable std::vector<Slot> slots_;
};

// ---------------------------------------------------------------------------------------------
// Features of a finger model as vision objects, aligned with FingerModel::feature_ids().

class FeatureBank {
 public:
  std::vector<vision::Feature> features_of(const learning::FingerModel& model) {
    std::vector<vision::Feature> out;
    std::map<int, vision::Feature> keep;
    for (int id : model.feature_ids()) {
      auto it = cache_.find(id);
      if (it == cache_.end()) {
        it = cache_.emplace(id, vision::Feature::from_json(model.feature_definition(id))).first;
      }
      out.push_back(it->second);
      keep.emplace(id, it->second);
    }
    cache_.swap(keep);
    return out;
  }

 private:
  std::map<int, vision::Feature> cache_;
};

std::vector<learning::FeatureResponse> to_responses(const std::vector<vision::Match>& matches) {
  std::vector<learning::FeatureResponse> out;
  out.reserve(matches.size());
  for (const auto& m : matches) out.push_back({m.found ? m.strength : 0.0, m.orientation_deg});
  return out;
}

double random_start_deg(const ExperimentConfig& c, int scene, int fingers) {
  Rng r(static_cast<uint64_t>(c.seed), static_cast<uint64_t>(scene), Purpose::kNativeStart,
        static_cast<uint64_t>(fingers));
  return 360.0 * r.uniform();
}

// One grasp of a scene, started at `start_deg`, hand centred by visual servoing.
TrialRecord grasp_scene(const RunModel& model, const Scene& s, const Observation& obs, int fingers,
                        double start_deg) {
  const ExperimentConfig& c = model.config();
  physics::GraspRequest req;
  req.object = model.object(s);
  req.object_pose = s.pose;
  req.fingers = fingers;
  req.initial_orientation_deg = start_deg;
  req.hand_center_xy = obs.hand_center_xy;
  req.seed = static_cast<uint64_t>(c.seed);
  req.trial = static_cast<uint64_t>(s.index);
  const physics::GraspResult g = physics::run_grasp(req, c.grasp);
  TrialRecord r;
  r.fold = s.fold;
  r.trial = s.index;
  r.object = s.object;
  r.object_x_m = s.pose.x;
  r.object_y_m = s.pose.y;
  r.object_yaw_deg = s.pose.yaw_deg;
  r.fingers = fingers;
  r.initial_orientation_deg = wrap_deg(start_deg);
  r.final_orientation_deg = g.final_orientation_deg;
  r.mu0 = g.mu0;
  r.probes = g.probes;
  r.stable = g.stable;
  r.sim_steps = g.sim_steps;
  r.hand_center_error_m =
      std::hypot(obs.hand_center_xy.x() - s.pose.x, obs.hand_center_xy.y() - s.pose.y);
  return r;
}

void set_error(TrialRecord* r, const ObjectModel& object, double t_e) {
  r->error_deg = symmetric_error_deg(r->initial_orientation_deg, r->final_orientation_deg,
                                     object.symmetry_period_deg);
  r->correct = *r->error_deg < t_e;
}

// ---------------------------------------------------------------------------------------------
// Durable state in DIR/.state/: train-foldK.json checkpoints and one CSV row per test unit.

struct TrainState {
  int done = 0;  // training scenes finished
  std::vector<TrialRecord> records;
  std::unique_ptr<learning::Learner> learner;
};

fs::path state_dir(const fs::path& out) { return out / ".state"; }

nlohmann::json train_state_json(const TrainState& st, const std::string& id) {
  nlohmann::json j;
  j["unit"] = id;
  j["done"] = st.done;
  j["records"] = nlohmann::json::array();
  for (const auto& r : st.records) j["records"].push_back(trials_csv_row(r));
  j["learner"] = st.learner->to_json();
  return j;
}

bool load_train_state(const fs::path& file, const ExperimentConfig& c, TrainState* st) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return false;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(file, "--resume"));
  } catch (const nlohmann::json::exception& e) {
    throw BadInput("--resume: " + file.string() + ": damaged checkpoint (" + e.what() + ")");
  }
  st->done = j.at("done").get<int>();
  st->records.clear();
  for (const auto& row : j.at("records")) {
    st->records.push_back(parse_trials_csv_row(row.get<std::string>(), file.string()));
  }
  st->learner = std::make_unique<learning::Learner>(
      learning::Learner::from_json(j.at("learner"), c.learning, file.string()));
  return true;
}

// The journal of single-grasp units: DIR/.state/journal, append-only, one line per unit:
//   UNIT_ID <tab> CHECK <tab> CSV_ROW
// with CHECK the first 16 hex digits of SHA-256(UNIT_ID <tab> CSV_ROW). A record is written with
// one write(2) before the next unit starts, so a killed process (SIGKILL) loses nothing it
// finished; fdatasync runs at most once per `sync_interval_s` (group commit), so a power loss can
// lose at most that window, which --resume redoes. Loading stops at the first torn or corrupt line
// and truncates the file there: a damaged record is redone, never trusted.
class Journal {
 public:
  Journal(fs::path path, double sync_interval_s, bool writable)
      : path_(std::move(path)), sync_interval_s_(sync_interval_s) {
    std::error_code ec;
    if (fs::exists(path_, ec)) load();
    if (writable) {
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd_ < 0) throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
      last_sync_ = Clock::now();
    }
  }
  ~Journal() {
    if (fd_ >= 0) {
      ::fdatasync(fd_);
      ::close(fd_);
    }
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  std::optional<TrialRecord> find(const std::string& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = records_.find(id);
    if (it == records_.end()) return std::nullopt;
    return it->second;
  }

  void append(const std::string& id, const TrialRecord& r) {
    std::string row = trials_csv_row(r);
    row.pop_back();  // newline
    const std::string line = id + "\t" + check(id, row) + "\t" + row + "\n";
    std::lock_guard<std::mutex> lock(mutex_);
    const char* p = line.data();
    size_t left = line.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
      }
      p += n;
      left -= static_cast<size_t>(n);
    }
    // Keep what a resumed run would read back, so results never depend on whether a unit was
    // run by this process or loaded from the journal.
    records_[id] = parse_trials_csv_row(row, path_.string());
    if (std::chrono::duration<double>(Clock::now() - last_sync_).count() >= sync_interval_s_) {
      sync_locked();
    }
  }

  void sync() {
    std::lock_guard<std::mutex> lock(mutex_);
    sync_locked();
  }

 private:
  static std::string check(const std::string& id, const std::string& row) {
    return sha256_hex(id + "\t" + row).substr(0, 16);
  }

  void sync_locked() {
    if (fd_ < 0) return;
    if (::fdatasync(fd_) != 0) {
      throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
    }
    last_sync_ = Clock::now();
  }

  void load() {
    const std::string text = read_file(path_, "--resume");
    size_t pos = 0;
    while (pos < text.size()) {
      const size_t nl = text.find('\n', pos);
      bool ok = nl != std::string::npos;
      if (ok) {
        const std::string line = text.substr(pos, nl - pos);
        const size_t t1 = line.find('\t');
        const size_t t2 = t1 == std::string::npos ? t1 : line.find('\t', t1 + 1);
        ok = t2 != std::string::npos;
        if (ok) {
          const std::string id = line.substr(0, t1);
          const std::string sum = line.substr(t1 + 1, t2 - t1 - 1);
          const std::string row = line.substr(t2 + 1);
          ok = sum == check(id, row);
          if (ok) {
            try {
              records_[id] = parse_trials_csv_row(row, path_.string());
            } catch (const BadInput&) {
              ok = false;
            }
          }
        }
      }
      if (!ok) {
        log_warn(path_.string(), ": dropping a torn or damaged record at byte ", pos,
                 " (the unit is redone)");
        if (::truncate(path_.c_str(), static_cast<off_t>(pos)) != 0) {
          throw RunFailure("cannot repair " + path_.string() + ": " + std::strerror(errno));
        }
        return;
      }
      pos = nl + 1;
    }
  }

  fs::path path_;
  double sync_interval_s_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::map<std::string, TrialRecord> records_;
  Clock::time_point last_sync_;
};

// ---------------------------------------------------------------------------------------------
// The event loop of one training stream (the train fold(s) of fold k, or the online stream).

class TrainLoop {
 public:
  TrainLoop(const RunModel& model, int fold, Progress* progress)
      : model_(model), c_(model.config()), fold_(fold), progress_(progress) {}

  void run(TrainState* st, const fs::path& checkpoint, int checkpoint_every) {
    if (!st->learner) st->learner = std::make_unique<learning::Learner>(c_.learning);
    std::vector<const Scene*> stream;
    for (const Scene& s : model_.scenes()) {
      if (trains_on(c_, s, fold_)) stream.push_back(&s);
    }
    const int per_scene = static_cast<int>(finger_counts(c_).size());
    progress_->add_done(st->done * per_scene);
    for (size_t i = static_cast<size_t>(st->done); i < stream.size(); ++i) {
      trial(*stream[i], st);
      st->done = static_cast<int>(i) + 1;
      progress_->add_done(per_scene);
      if (st->done % checkpoint_every == 0 || st->done == static_cast<int>(stream.size())) {
        write_file_atomic(checkpoint, train_state_json(*st, checkpoint.stem().string()).dump());
      }
    }
  }

 private:
  // One trial: image -> features -> recommendation -> grasp -> instance -> learning step, for
  // each finger count's model (with fingers = "choose" both models learn from their own grasp).
  void trial(const Scene& s, TrainState* st) {
    const std::shared_ptr<const Observation> obs = model_.observation(s.index);
    const vision::ImagePlanes planes = vision::compute_planes(obs->grey, c_.vision);
    for (int fingers : finger_counts(c_)) {
      learning::FingerModel& fm = st->learner->model(fingers);
      FeatureBank& bank = banks_[fingers];
      const std::vector<int> ids = fm.feature_ids();
      const std::vector<vision::Feature> features = bank.features_of(fm);
      const std::vector<vision::Match> matches = vision::evaluate_all(features, planes, c_.vision);
      const std::vector<learning::FeatureResponse> responses = to_responses(matches);
      const learning::Recommendation rec = fm.recommend(responses);
      const double start =
          rec.has_value ? rec.theta_hand_deg : random_start_deg(c_, s.index, fingers);
      TrialRecord r = grasp_scene(model_, s, *obs, fingers, start);
      r.fold = fold_;
      r.phase = "train";
      r.controller = "vision";
      if (rec.has_value) r.recommended_orientation_deg = wrap_deg(rec.theta_hand_deg);
      r.feature_id = rec.feature_id;
      r.model_features = static_cast<int>(features.size());
      set_error(&r, *model_.object(s), c_.learning.error_threshold_deg);

      // The training signal, degraded as configured (Fig. 8): noise, or an outlier.
      Rng noise(static_cast<uint64_t>(c_.seed), static_cast<uint64_t>(s.index),
                Purpose::kTrainingNoise, static_cast<uint64_t>(fingers));
      double recorded = r.final_orientation_deg;
      if (noise.uniform() < c_.training.outlier_fraction) {
        recorded = 360.0 * noise.uniform();
        r.outlier = true;
      } else if (c_.training.training_signal_noise_deg > 0) {
        recorded = wrap_deg(recorded + c_.training.training_signal_noise_deg * noise.normal());
      }
      r.recorded_orientation_deg = recorded;

      Rng learn_rng(static_cast<uint64_t>(c_.seed), static_cast<uint64_t>(s.index),
                    Purpose::kFeatureSample,
                    static_cast<uint64_t>(fold_) * 16 + static_cast<uint64_t>(fingers));
      const double mu0 = r.mu0 ? *r.mu0 : std::nan("");
      const learning::LearnOutcome out = fm.learn(responses, recorded, mu0, rec, learn_rng);
      if (out.want_new_features) {
        r.new_features = true;
        add_features(fm, ids, features, matches, planes, *obs, out.expand_feature_id, learn_rng);
      }
      st->records.push_back(r);
    }
  }

  // A texel at a random salient pixel within sample_window_px of the servoing centroid: the camera
  // attends to where the hand is going (the object and the table around it), as a person looks at
  // what they reach for. Falls back to the whole image when no salient pixel lies in the window.
  vision::Feature sample_near(const vision::ImagePlanes& planes, const Observation& obs, Rng& rng) {
    const double radius = c_.training.sample_window_px;
    std::vector<int> candidates;
    if (radius > 0 && obs.segmentation.found) {
      for (int index : planes.salient()) {
        const double dx = index % planes.width() - obs.segmentation.centroid_col;
        const int row = index / planes.width();
        const double dy = row - obs.segmentation.centroid_row;
        if (dx * dx + dy * dy <= radius * radius) candidates.push_back(index);
      }
    }
    if (candidates.empty()) {
      return vision::sample_primitive(planes, vision::PrimitiveKind::kTexel, rng, c_.vision);
    }
    const int index = candidates[rng.below(candidates.size())];
    double orientation = 0;
    std::vector<float> pattern =
        vision::response_at(planes, index % planes.width(), index / planes.width(),
                            vision::PrimitiveKind::kTexel, &orientation);
    return vision::Feature::primitive(vision::PrimitiveKind::kTexel, std::move(pattern));
  }

  // Paper 4.2: one primitive sampled from the image, one compound by expanding an existing
  // feature near its best match on this image. Lone primitives are texels: a lone edgel steered
  // to itself matches every edge with similarity 1 (DESIGN.md section 6) and carries no
  // information; edgels enter through expansion. `ids`, `features` and `matches` are aligned.
  void add_features(learning::FingerModel& fm, const std::vector<int>& ids,
                    const std::vector<vision::Feature>& features,
                    const std::vector<vision::Match>& matches, const vision::ImagePlanes& planes,
                    const Observation& obs, int expand_id, Rng& rng) {
    vision::Feature prim = sample_near(planes, obs, rng);
    const vision::Match pm = vision::evaluate(prim, planes, c_.vision);
    fm.add_feature(prim.to_json(), learning::FeatureResponse{pm.strength, pm.orientation_deg});
    for (size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] != expand_id) continue;
      std::optional<vision::Feature> comp =
          vision::expand(features[i], matches[i], planes, rng, c_.vision);
      if (!comp) return;
      const vision::Match cm = vision::evaluate(*comp, planes, c_.vision);
      fm.add_feature(comp->to_json(), learning::FeatureResponse{cm.strength, cm.orientation_deg});
      return;
    }
  }

  const RunModel& model_;
  const ExperimentConfig& c_;
  int fold_;
  Progress* progress_;
  std::map<int, FeatureBank> banks_;
};

// ---------------------------------------------------------------------------------------------
// Test and native grasps: no learning; the vision controller uses its fold's trained model.

struct FoldModels {
  std::map<int, std::unique_ptr<learning::Learner>> learners;  // by fold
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
  const std::shared_ptr<const Observation> obs = model.observation(s.index);
  if (u.kind == UnitKind::kNative) {
    TrialRecord r = grasp_scene(model, s, *obs, u.fingers, random_start_deg(c, s.index, u.fingers));
    r.phase = "test";
    r.controller = u.controller;
    return r;
  }
  const learning::Learner& learner = *folds.learners.at(u.fold);
  const vision::ImagePlanes planes = vision::compute_planes(obs->grey, c.vision);
  std::map<int, std::vector<learning::FeatureResponse>> responses;
  for (int fingers : finger_counts(c)) {
    FeatureBank bank;
    const std::vector<vision::Feature> features = bank.features_of(learner.model(fingers));
    responses[fingers] = to_responses(vision::evaluate_all(features, planes, c.vision));
  }
  learning::Recommendation rec;
  int fingers = c.fingers.value;
  if (c.fingers.choose()) {
    const learning::FingerChoice choice = learner.choose(responses[2], responses[3]);
    fingers = choice.fingers != 0 ? choice.fingers : folds.fallback_fingers.at(u.fold);
    rec = choice.fingers != 0 ? choice.recommendation : learning::Recommendation{};
  } else {
    rec = learner.model(fingers).recommend(responses[fingers]);
  }
  const double start = rec.has_value ? rec.theta_hand_deg : random_start_deg(c, s.index, fingers);
  TrialRecord r = grasp_scene(model, s, *obs, fingers, start);
  r.phase = "test";
  r.controller = "vision";
  if (rec.has_value) r.recommended_orientation_deg = wrap_deg(rec.theta_hand_deg);
  r.feature_id = rec.feature_id;
  r.model_features = learner.model(fingers).num_features();
  set_error(&r, *model.object(s), c.learning.error_threshold_deg);
  return r;
}

// ---------------------------------------------------------------------------------------------
// A fixed pool of workers over a list of jobs; the first exception is rethrown after all stop.

void parallel_for(int jobs, size_t n, const std::function<void(size_t)>& body) {
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error) return;
      }
      const size_t i = next++;
      if (i >= n) return;
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(n)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// ---------------------------------------------------------------------------------------------
// The run folder: lock, configuration check, part description.

class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) {
    const fs::path lock = dir / ".lock";
    fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw RunFailure("cannot create " + lock.string());
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw BadInput("--out: " + dir.string() + " is in use by another graspcue process");
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

nlohmann::json part_json(const std::string& config_toml, int shard, int shards) {
  return {{"schema", 1},
          {"program_version", kVersion},
          {"config_sha256", sha256_hex(config_toml)},
          {"shard", shard + 1},
          {"of", shards}};
}

void prepare_folder(const fs::path& dir, const std::string& config_toml, bool resume) {
  make_dirs(dir);
  make_dirs(state_dir(dir));
  const fs::path cfg = dir / "config.toml";
  std::error_code ec;
  if (fs::exists(cfg, ec)) {
    const std::string existing = read_file(cfg, "--out");
    if (existing != config_toml) {
      throw BadInput("--out: " + dir.string() +
                     " holds a run of a different configuration (its config.toml differs); "
                     "choose another --out");
    }
    if (!resume) {
      throw BadInput("--out: " + dir.string() +
                     " already holds this run; use --resume to continue it or another --out");
    }
  } else {
    write_file_atomic(cfg, config_toml);
  }
}

struct Collected {
  std::vector<TrialRecord> records;
  std::map<int, nlohmann::json> models;
};

// Reads the committed state of `units` from a run folder; returns false if any is missing.
bool collect_state(const fs::path& dir, const ExperimentConfig& c, const std::vector<Unit>& units,
                   const Journal& journal, Collected* out) {
  bool complete = true;
  for (const Unit& u : units) {
    if (u.kind == UnitKind::kTrain) {
      TrainState st;
      if (!load_train_state(state_dir(dir) / (u.id + ".json"), c, &st)) {
        complete = false;
        continue;
      }
      out->records.insert(out->records.end(), st.records.begin(), st.records.end());
      out->models[u.fold] = st.learner->to_json();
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
  RunModel model(config);  // resolves objects first: a bad mesh fails before any file is written
  const std::vector<Unit> all_units = plan_units(config, model.scenes());
  int groups = 0;
  for (const Unit& u : all_units) groups = std::max(groups, u.group + 1);
  std::vector<Unit> mine;
  int native_ordinal = 0;
  for (const Unit& u : all_units) {
    const int shard = shard_of(u, groups, u.group < 0 ? native_ordinal++ : 0, options.shard_count);
    if (shard == options.shard_index) mine.push_back(u);
  }

  prepare_folder(options.out_dir, config_toml, options.resume);
  FolderLock lock(options.out_dir);
  // A folder holds one part of one split (or the whole run): resuming it as another part would
  // mix units of different shards.
  {
    const fs::path part_file = options.out_dir / "part.json";
    std::error_code ec;
    const bool has_part = fs::exists(part_file, ec);
    nlohmann::json want = part_json(config_toml, options.shard_index, options.shard_count);
    if (has_part) {
      nlohmann::json have;
      try {
        have = nlohmann::json::parse(read_file(part_file, "--out"));
      } catch (const nlohmann::json::exception&) {
        throw BadInput("--out: " + part_file.string() + " is damaged");
      }
      if (have.value("shard", 0) != want["shard"] || have.value("of", 0) != want["of"]) {
        throw BadInput("--shard: " + options.out_dir.string() + " holds shard " +
                       std::to_string(have.value("shard", 0)) + "/" +
                       std::to_string(have.value("of", 0)) + ", not " +
                       std::to_string(options.shard_index + 1) + "/" +
                       std::to_string(options.shard_count));
      }
    } else if (options.shard_count > 1 && options.resume) {
      throw BadInput("--shard: " + options.out_dir.string() + " holds an unsharded run");
    }
  }
  if (options.shard_count > 1) {
    write_file_atomic(
        options.out_dir / "part.json",
        part_json(config_toml, options.shard_index, options.shard_count).dump(2) + "\n");
  }

  int total = 0;
  for (const Unit& u : mine) total += unit_grasp_count(config, model.scenes(), u);
  Progress progress(options.out_dir / "progress.json", total, options.progress_line);
  std::atomic<int> ran{0};

  // Stage 1: training streams (sequential inside, parallel across folds) and native grasps.
  std::vector<const Unit*> stage1, stage2;
  for (const Unit& u : mine) (u.kind == UnitKind::kVisionTest ? stage2 : stage1).push_back(&u);
  FoldModels folds;
  std::mutex folds_mutex;
  Journal journal(state_dir(options.out_dir) / "journal", options.sync_interval_s, true);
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
      folds.learners[u.fold] = std::move(st.learner);
      return;
    }
    if (journal.find(u.id)) {
      progress.add_done(1);
      return;
    }
    const TrialRecord r = run_test_unit(model, u, folds);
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
  if (parts.empty()) throw BadInput("merge: no PART folders given");
  std::string config_toml;
  nlohmann::json first_part;
  std::set<int> shards_seen;
  int shard_count = 0;
  for (const fs::path& p : parts) {
    const std::string toml = read_file(p / "config.toml", "PART");
    nlohmann::json part;
    try {
      part = nlohmann::json::parse(read_file(p / "part.json", "PART"));
    } catch (const nlohmann::json::exception&) {
      throw BadInput("PART: " + (p / "part.json").string() + " is not valid JSON");
    }
    if (config_toml.empty()) {
      config_toml = toml;
      first_part = part;
      shard_count = part.value("of", 0);
    } else if (toml != config_toml) {
      throw BadInput("PART: " + p.string() + " was run with a different configuration");
    }
    if (part.value("program_version", std::string()) != kVersion) {
      throw BadInput("PART: " + p.string() + " was written by graspcue " +
                     part.value("program_version", std::string("?")) + ", this is " + kVersion);
    }
    if (part.value("of", 0) != shard_count) {
      throw BadInput("PART: " + p.string() + " belongs to a split into " +
                     std::to_string(part.value("of", 0)) + " shards, not " +
                     std::to_string(shard_count));
    }
    if (!shards_seen.insert(part.value("shard", 0)).second) {
      throw BadInput("PART: shard " + std::to_string(part.value("shard", 0)) + " given twice");
    }
  }
  if (static_cast<int>(shards_seen.size()) != shard_count) {
    throw BadInput("merge: " + std::to_string(shards_seen.size()) + " of " +
                   std::to_string(shard_count) + " shards given; all are needed");
  }
  ConfigSource src;
  src.text = config_toml;
  src.origin = (parts[0] / "config.toml").string();
  const ExperimentConfig config = resolve_config(src);
  RunModel model(config);
  const std::vector<Unit> units = plan_units(config, model.scenes());
  Collected collected;
  bool complete = true;
  for (const fs::path& p : parts) {
    Collected part;
    const Journal journal(state_dir(p) / "journal", 0, false);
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
  // The target is a new folder, or a previous merge of the same parts (merging again is
  // idempotent); never a folder holding another run.
  {
    std::error_code ec;
    const fs::path cfg = out_dir / "config.toml";
    if (fs::exists(cfg, ec) && read_file(cfg, "--out") != config_toml) {
      throw BadInput("--out: " + out_dir.string() + " holds a run of a different configuration");
    }
    if (fs::exists(out_dir / "part.json", ec)) {
      throw BadInput("--out: " + out_dir.string() + " is a shard's folder, not a merge target");
    }
    if (!fs::exists(cfg, ec) && fs::is_directory(out_dir, ec) && !fs::is_empty(out_dir, ec)) {
      throw BadInput("--out: " + out_dir.string() + " is not empty");
    }
  }
  make_dirs(out_dir);
  make_dirs(state_dir(out_dir));
  FolderLock lock(out_dir);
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
