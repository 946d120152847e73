#include "app/lib/run_units.h"

#include <cmath>
#include <utility>

#include "app/lib/run_store.h"
#include "app/trial/score.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "learning/learner.h"
#include "physics/oracle.h"
#include "vision/planes.h"

namespace graspcue::app {
namespace fs = std::filesystem;
namespace {

// The row of one grasp of a trial. The object and its pose are the ones the grasp met (in a scene
// with several objects, obs.scene_object).
TrialRecord record_of(const RunModel& model, const Scene& s, const trial::TrialScene& scene,
                      const trial::Observation& obs, const trial::TrialResult& t) {
  const physics::GraspResult& g = t.grasp;
  TrialRecord r;
  r.fold = s.fold;
  r.trial = s.index;
  r.object = model.object_name(s, obs.scene_object);
  r.scene_object = obs.scene_object;
  r.scene_grasp = scene.stage;
  r.object_x_m = scene.pose.x;
  r.object_y_m = scene.pose.y;
  r.object_yaw_deg = scene.pose.yaw_deg;
  r.fingers = t.decision.fingers;
  r.initial_orientation_deg = wrap_deg(t.decision.start_deg);
  r.final_orientation_deg = g.final_orientation_deg;
  r.mu0 = g.mu0;
  r.probes = g.probes;
  r.blocked_descents = g.blocked_descents;
  r.stable = g.stable;
  r.stable_measured = g.hold_tested;
  r.sim_steps = g.sim_steps;
  r.sim_warning = g.health_warning;
  r.hand_center_error_m =
      std::hypot(obs.hand_center_xy.x() - scene.pose.x, obs.hand_center_xy.y() - scene.pose.y);
  const learning::Recommendation& rec = t.decision.recommendation;
  if (rec.has_value) r.recommended_orientation_deg = wrap_deg(rec.theta_hand_deg);
  r.feature_id = rec.feature_id;
  r.model_features = t.model_features;
  if (rec.has_value && rec.has_configuration) {
    r.recommended_offset_x_m = rec.configuration.hand_x_m - obs.hand_center_xy.x();
    r.recommended_offset_y_m = rec.configuration.hand_y_m - obs.hand_center_xy.y();
    for (size_t k = 0; k < rec.configuration.finger_azimuths_deg.size() && k < 3; ++k) {
      r.recommended_azimuth_deg[k] = rec.configuration.finger_azimuths_deg[k];
    }
  }
  r.final_offset_x_m = g.final_hand_xy.x() - obs.hand_center_xy.x();
  r.final_offset_y_m = g.final_hand_xy.y() - obs.hand_center_xy.y();
  if (scene.surface) {
    const Eigen::Vector2d best = physics::best_hand_xy(*scene.surface, scene.pose);
    r.best_offset_x_m = best.x() - obs.hand_center_xy.x();
    r.best_offset_y_m = best.y() - obs.hand_center_xy.y();
  }
  if (const auto final = trial::final_configuration(g, t.decision.fingers)) {
    for (size_t k = 0; k < final->finger_azimuths_deg.size() && k < 3; ++k) {
      r.final_azimuth_deg[k] = final->finger_azimuths_deg[k];
    }
  }
  if (t.learned) {
    r.recorded_orientation_deg = t.learned->signal.recorded_deg;
    r.outlier = t.learned->signal.outlier;
    r.new_features = !t.learned->outcome.new_features.empty();
  }
  return r;
}

// The score of a vision trial's prediction (app/trial/score.h). A grasp whose simulation failed a
// health check is not scored (docs/physics.md, "Health checks").
void set_score(TrialRecord* r, const RunModel& model, const trial::TrialScene& scene,
               const trial::Observation& obs, const trial::TrialResult& t) {
  if (!r->sim_warning.empty()) return;
  const ExperimentConfig& c = model.config();
  const trial::Score score = trial::score_prediction(scene, obs, t.decision, t.grasp, c.grasp,
                                                     c.learning.error_threshold_deg);
  r->error_deg = score.error_deg;
  r->correct = score.correct;
  r->correction_deg = score.correction_deg;
  r->oracle_all_optimal = score.all_optimal;
  if (!score.all_optimal) r->oracle_optima = score.optima;
  r->oracle_mu0 = score.oracle_mu0;
  for (size_t k = 0; k < score.best_azimuths_deg.size() && k < 3; ++k) {
    r->best_azimuth_deg[k] = score.best_azimuths_deg[k];
  }
}

// The event loop of one training stream (the train fold(s) of fold k, or the online stream).
class TrainLoop {
 public:
  TrainLoop(const RunModel& model, int fold, Progress* progress)
      : model_(model), c_(model.config()), fold_(fold), progress_(progress) {}

  void run(TrainState* st, const fs::path& checkpoint, int checkpoint_every) {
    if (!st->model) st->model = std::make_unique<trial::LearnedModel>(c_.learning);
    const std::vector<StreamPosition> stream = training_stream(c_, model_.scenes(), fold_);
    const int per_scene = static_cast<int>(finger_counts(c_).size()) * model_.grasps_per_scene();
    progress_->add_done(st->done * per_scene);
    for (size_t i = 0; i < static_cast<size_t>(st->done) && i < stream.size(); ++i) {
      model_.done_with(stream[i].scene);  // resumed from the checkpoint
    }
    for (size_t i = static_cast<size_t>(st->done); i < stream.size(); ++i) {
      learn_from(model_.scenes()[stream[i].scene], stream[i].pass, st);
      model_.done_with(stream[i].scene);
      st->done = static_cast<int>(i) + 1;
      progress_->add_done(per_scene);
      if (st->done % checkpoint_every == 0 || st->done == static_cast<int>(stream.size())) {
        write_checkpoint(checkpoint, train_state_json(*st, checkpoint.stem().string()));
      }
    }
  }

 private:
  // One scene of pass `pass`, one image per object on it: each image observed and perceived once,
  // then a training trial of each finger count's model (with fingers = "choose" both models learn
  // from their own grasp).
  void learn_from(const Scene& s, int pass, TrainState* st) {
    for (int stage = 0; stage < model_.grasps_per_scene(); ++stage) {
      const std::shared_ptr<const trial::Observation> obs = model_.observation(s.index, stage);
      trial::TrialScene scene = trial::stage_scene(model_.trial_scene(s), *obs, stage);
      scene.pass = pass;
      const vision::ImagePlanes planes = trial::perceive(*obs, c_.vision);
      for (int fingers : finger_counts(c_)) {
        const uint64_t stream = static_cast<uint64_t>(fold_) * 16 + static_cast<uint64_t>(fingers);
        const trial::TrialResult t = trial::run_training_trial(model_.setup(), scene, *obs, planes,
                                                               *st->model, fingers, stream);
        TrialRecord r = record_of(model_, s, scene, *obs, t);
        r.fold = fold_;
        r.phase = "train";
        r.train_pass = pass + 1;
        r.controller = "vision";
        set_score(&r, model_, scene, *obs, t);
        st->records.push_back(r);
      }
    }
  }

  const RunModel& model_;
  const ExperimentConfig& c_;
  int fold_;
  Progress* progress_;
};

}  // namespace

trial::TrialScene RunModel::trial_scene_at(const Scene& s, const Pose2D& pose) const {
  // Slot 0 stands at `pose` (the scene's own, or a test outlier's turned pose) when it is the
  // only object; several objects stand where they were placed (never test outliers:
  // run_experiment refuses the two together).
  const std::vector<PlacedSlot>& slots = placements_[static_cast<size_t>(s.index)];
  const auto first = static_cast<size_t>(slots[0].object_index);
  trial::TrialScene scene{static_cast<uint64_t>(config_.seed), s.index, objects_[first],
                          slots.size() > 1 ? slots[0].pose : pose, surfaces_[first]};
  for (size_t k = 1; k < slots.size(); ++k) {
    const auto index = static_cast<size_t>(slots[k].object_index);
    scene.further_objects.push_back({objects_[index], slots[k].pose, surfaces_[index]});
  }
  return scene;
}

RunModel::RunModel(const ExperimentConfig& config, size_t observation_budget_bytes,
                   std::shared_ptr<const render::LinearCache> render_cache)
    : config_(config),
      renderer_(config.render, std::move(render_cache)),
      scenes_(plan_scenes(config)),
      cache_(scenes_.size(), observation_budget_bytes) {
  for (const std::string& name : config.scene.objects) {
    objects_.push_back(resolve_scene_object(config, name));
    trial::check_tip_height(*objects_.back(), config.grasp);
    surfaces_.push_back(physics::build_object_surface(*objects_.back()));
  }
  placements_ = place_scenes(config, scenes_, objects_, surfaces_);
  setup_ = trial_setup(config);
}

void plan_observation_uses(const RunModel& model, const std::vector<Unit>& units) {
  for (const Unit& u : units) {
    if (u.kind != UnitKind::kTrain) {
      model.expect_use(u.scene);
      continue;
    }
    for (const StreamPosition& p : training_stream(model.config(), model.scenes(), u.fold)) {
      model.expect_use(p.scene);
    }
  }
}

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

void run_training_unit(const RunModel& model, int fold, TrainState* st, const fs::path& checkpoint,
                       int checkpoint_every, Progress* progress) {
  TrainLoop(model, fold, progress).run(st, checkpoint, checkpoint_every);
}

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
  const std::shared_ptr<const trial::Observation> obs = model.observation(s.index, u.stage);
  // A test outlier's object was turned after the image (scene_plan.h): the grasp and the score
  // meet the turned pose, the image shows the old one.
  const trial::TrialScene scene = trial::stage_scene(model.test_trial_scene(s), *obs, u.stage);
  if (u.kind == UnitKind::kNative) {
    TrialRecord r = record_of(model, s, scene, *obs,
                              trial::run_native_trial(model.setup(), scene, *obs, u.fingers));
    r.phase = "test";
    r.outlier = s.test_turn_deg != 0;
    r.controller = u.controller;
    return r;
  }
  const trial::TrialResult t =
      trial::run_test_trial(model.setup(), scene, *obs, *folds.models.at(u.fold), c.fingers.value,
                            folds.fallback_fingers.at(u.fold));
  TrialRecord r = record_of(model, s, scene, *obs, t);
  r.phase = "test";
  r.outlier = s.test_turn_deg != 0;
  r.controller = "vision";
  set_score(&r, model, scene, *obs, t);
  return r;
}

}  // namespace graspcue::app
