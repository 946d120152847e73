#include "app/lib/run_plan.h"

#include <algorithm>

namespace graspcue::app {
namespace {

bool has_controller(const ExperimentConfig& c, Controller name) {
  for (const auto& k : c.compare.controllers) {
    if (k == name) return true;
  }
  return false;
}

// A unit's scene in its id: the index, and the grasp's stage when a scene has several objects.
std::string scene_id(const ExperimentConfig& c, const Scene& s, int stage) {
  std::string id = std::to_string(s.index);
  if (c.scene.objects_per_scene > 1) id += "-" + std::to_string(stage);
  return id;
}

// The single-grasp units of scene `s`, one per object of the scene (its stages).
void add_grasp_units(const ExperimentConfig& c, const Scene& s, UnitKind kind, int fingers,
                     const std::string& controller, int group, std::vector<Unit>* units) {
  for (int stage = 0; stage < c.scene.objects_per_scene; ++stage) {
    Unit u;
    u.kind = kind;
    u.fold = s.fold;
    u.scene = s.index;
    u.stage = stage;
    u.fingers = fingers;
    u.controller = controller;
    u.id = "test-fold" + std::to_string(s.fold) + "-" + controller + "-" + scene_id(c, s, stage);
    u.group = group;
    units->push_back(u);
  }
}

int shard_of(const Unit& u, int group_count, int native_ordinal, int shards) {
  if (u.group >= 0) return u.group % shards;
  return (group_count + native_ordinal) % shards;
}

}  // namespace

std::vector<int> finger_counts(const ExperimentConfig& c) {
  if (c.fingers.choose()) return {2, 3};
  return {c.fingers.value};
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
        add_grasp_units(c, s, UnitKind::kVisionTest, c.fingers.value, "vision", s.fold, &units);
      }
    }
  }
  for (const Controller controller : c.compare.controllers) {
    if (controller == Controller::kVision) continue;
    const int fingers = controller == Controller::kNative2 ? 2 : 3;
    const std::string ctrl = to_string(controller);
    for (const Scene& s : scenes)
      add_grasp_units(c, s, UnitKind::kNative, fingers, ctrl, -1, &units);
  }
  return units;
}

bool trains_on(const ExperimentConfig& c, const Scene& s, int fold) {
  return c.kind != ExperimentKind::kCrossval || s.fold != fold;
}

std::vector<StreamPosition> training_stream(const ExperimentConfig& c,
                                            const std::vector<Scene>& scenes, int fold) {
  std::vector<int> order;
  for (const Scene& s : scenes) {
    if (!trains_on(c, s, fold)) continue;
    if (c.crossval.train_scenes > 0 && static_cast<int>(order.size()) >= c.crossval.train_scenes) {
      break;
    }
    order.push_back(s.index);
  }
  std::vector<StreamPosition> stream;
  for (int pass = 0; pass < c.crossval.train_passes; ++pass) {
    for (int scene : order) stream.push_back({scene, pass});
  }
  return stream;
}

int unit_grasp_count(const ExperimentConfig& c, const std::vector<Scene>& scenes, const Unit& u) {
  if (u.kind != UnitKind::kTrain) return 1;
  return static_cast<int>(training_stream(c, scenes, u.fold).size()) *
         static_cast<int>(finger_counts(c).size()) * c.scene.objects_per_scene;
}

std::vector<Unit> units_of_shard(const std::vector<Unit>& units, int index, int count) {
  int groups = 0;
  for (const Unit& u : units) groups = std::max(groups, u.group + 1);
  std::vector<Unit> mine;
  int native_ordinal = 0;
  for (const Unit& u : units) {
    if (shard_of(u, groups, u.group < 0 ? native_ordinal++ : 0, count) == index) mine.push_back(u);
  }
  return mine;
}

}  // namespace graspcue::app
