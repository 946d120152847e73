#pragma once
// The units of an experiment's work. A unit is the smallest piece that is committed durably: a
// fold's whole training stream (checkpointed every few trials), or one test / native grasp. The
// plan is a pure function of the configuration, so every process (a resumed run, each shard, a
// merge) derives the same units with the same ids.
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/scene_plan.h"

namespace graspcue::app {

enum class UnitKind { kTrain, kVisionTest, kNative };

struct Unit {
  UnitKind kind = UnitKind::kNative;
  int fold = 0;
  int scene = -1;   // test / native units
  int stage = 0;    // test / native units: the grasp's place in its scene (objects_per_scene > 1)
  int fingers = 0;  // native: 2 or 3; vision test: 0 (choose) or fixed
  std::string controller;
  std::string id;  // file name in .state/
  int group = -1;  // train unit and the vision tests of its fold share a group (same shard)
};

// The finger counts a training scene is grasped with: both when the learner chooses.
std::vector<int> finger_counts(const ExperimentConfig& c);
// Whether the vision controller runs (and so training streams exist).
bool runs_vision(const ExperimentConfig& c);
// Every unit of the run: training streams, then vision tests (crossval), then native grasps.
std::vector<Unit> plan_units(const ExperimentConfig& c, const std::vector<Scene>& scenes);
// The units of shard `index` (0-based) of `count`: groups (a fold's training and its tests)
// round-robin first, then the independent native grasps round-robin after them.
std::vector<Unit> units_of_shard(const std::vector<Unit>& units, int index, int count);
// Whether fold `fold`'s training stream learns from scene `s`: every scene, except in
// cross-validation the fold's own (test) scenes.
bool trains_on(const ExperimentConfig& c, const Scene& s, int fold);
// One position of a fold's training stream: a scene and the pass (0-based) that grasps it.
struct StreamPosition {
  int scene = 0;
  int pass = 0;
};
// Fold `fold`'s training stream in order: the scenes it trains on (trains_on), cut to the first
// crossval.train_scenes of them (0: all), repeated crossval.train_passes times.
std::vector<StreamPosition> training_stream(const ExperimentConfig& c,
                                            const std::vector<Scene>& scenes, int fold);
// Grasps a unit records: a training unit grasps each object of each of its scenes once per finger
// count, every other unit grasps once.
int unit_grasp_count(const ExperimentConfig& c, const std::vector<Scene>& scenes, const Unit& u);

}  // namespace graspcue::app
