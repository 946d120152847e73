#pragma once
// What runs an experiment's units (run_plan.h): the immutable run model (MuJoCo style:
// configuration, objects and their simulated surfaces, renderer, scenes, the trial stages'
// options) with the observations in flight, a training stream's event loop with its checkpoint
// state, and the test and native grasps. Each trial goes through the pipeline of app/trial.
#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/observation_cache.h"
#include "app/lib/progress.h"
#include "app/lib/records.h"
#include "app/lib/run_plan.h"
#include "app/lib/scene_placement.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "physics/object_surface.h"
#include "render/linear_cache.h"
#include "render/renderer.h"

namespace graspcue::app {

// The immutable part of a run, plus the observations in flight (observation_cache.h).
class RunModel {
 public:
  // Resolves every object (a bad mesh fails here) and builds its simulated surface once.
  // `render_cache` (may be null): path-traced images shared with other runs.
  RunModel(const ExperimentConfig& config, size_t observation_budget_bytes,
           std::shared_ptr<const render::LinearCache> render_cache = nullptr);

  const ExperimentConfig& config() const { return config_; }
  const trial::TrialSetup& setup() const { return setup_; }
  const std::vector<Scene>& scenes() const { return scenes_; }
  const ObjectPtr& object(const Scene& s) const { return objects_[s.object_index]; }
  // The grasps of every scene (scene.objects_per_scene: one per object, docs/physics.md,
  // "Grasping in clutter").
  int grasps_per_scene() const { return config_.scene.objects_per_scene; }
  // The scene as imaged and as a training stream grasps it: all of its objects (the first as
  // TrialScene::object); trial::stage_scene() picks the one a grasp meets.
  trial::TrialScene trial_scene(const Scene& s) const { return trial_scene_at(s, s.pose); }
  // The scene as its test grasps meet it (turned when it is a test outlier: scene_plan.h).
  trial::TrialScene test_trial_scene(const Scene& s) const {
    return trial_scene_at(s, test_pose(s));
  }
  // The configured name (scene.objects) of object `k` of scene `s` (Observation::scene_object).
  const std::string& object_name(const Scene& s, int k) const {
    return config_.scene.objects[static_cast<size_t>(
        placements_[static_cast<size_t>(s.index)][static_cast<size_t>(k)].object_index)];
  }

  // The image of grasp `stage` of a scene (trial::observe_scene). Thread-safe. Every use planned
  // with expect_use() ends with done_with().
  std::shared_ptr<const trial::Observation> observation(int scene, int stage = 0) const {
    const std::shared_ptr<const trial::SceneObservation> all = cache_.get(scene, [&] {
      return trial::observe_scene(renderer_, trial_scene(scenes_[scene]), config_.servo,
                                  config_.scene.grasp_order);
    });
    return {all, &all->stages.at(static_cast<size_t>(stage))};
  }
  void expect_use(int scene) const { cache_.expect(scene); }
  void done_with(int scene) const { cache_.release(scene); }

 private:
  ExperimentConfig config_;
  render::Renderer renderer_;
  std::vector<Scene> scenes_;
  std::vector<std::vector<PlacedSlot>> placements_;  // by scene: its objects (scene_placement.h)
  std::vector<ObjectPtr> objects_;
  std::vector<std::shared_ptr<const physics::ObjectSurface>> surfaces_;  // by object index
  trial::TrialSetup setup_;
  mutable ObservationCache cache_;

  trial::TrialScene trial_scene_at(const Scene& s, const Pose2D& pose) const;
};

// Plans the observation uses of `units`: a training unit uses each scene its stream learns from,
// every other unit its one scene.
void plan_observation_uses(const RunModel& model, const std::vector<Unit>& units);

// A training stream's durable state (DIR/.state/train-foldK.json).
struct TrainState {
  int done = 0;  // positions of the training stream finished (training_stream())
  std::vector<TrialRecord> records;
  std::unique_ptr<trial::LearnedModel> model;
};

nlohmann::json train_state_json(const TrainState& st, const std::string& id);
// False when there is no checkpoint; BadInput naming the file when it is damaged.
bool load_train_state(const std::filesystem::path& file, const ExperimentConfig& c, TrainState* st);

// Runs (or continues) fold `fold`'s training stream, checkpointing every `checkpoint_every` scenes
// and at the end.
void run_training_unit(const RunModel& model, int fold, TrainState* st,
                       const std::filesystem::path& checkpoint, int checkpoint_every,
                       Progress* progress);

// The trained models the vision tests use.
struct FoldModels {
  std::map<int, std::unique_ptr<trial::LearnedModel>> models;  // by fold
  std::map<int, int> fallback_fingers;  // by fold: finger count with the lower mean training mu0
};
// The finger count whose training grasps had the lower mean mu0 (2 on a tie or without data).
int fallback_fingers(const std::vector<TrialRecord>& train);

// One vision test or native grasp.
TrialRecord run_test_unit(const RunModel& model, const Unit& u, const FoldModels& folds);

}  // namespace graspcue::app
