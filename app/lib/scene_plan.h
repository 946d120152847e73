#pragma once
// The deterministic list of scenes an experiment grasps, and the stable per-scene random keys.
// A scene's object, pose and every random stream it uses are pure functions of (seed, scene index),
// so any subset of scenes can run in any order, on any thread or machine, with the same results.
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "core/object.h"

namespace graspcue::app {

struct Scene {
  int index = 0;         // global, 0-based; the "trial" key of every random stream of this scene
  int fold = 0;          // cross-validation fold (0 for online and native runs)
  int object_index = 0;  // into scene.objects
  std::string object;    // as configured (built-in name or mesh path)
  Pose2D pose;  // where the object stands when imaged (and when a training stream grasps it)
  // A test-set outlier (crossval.test_outliers): the object is turned about its centre by this
  // much after the image is taken, before its test grasps; 0 for every other scene.
  double test_turn_deg = 0;
};

// The pose a test grasp of `s` meets: the imaged pose, turned when the scene is an outlier.
Pose2D test_pose(const Scene& s);

// Scenes of every fold: folds x objects x trials_per_object (folds = 1 unless kind = crossval).
// Within a fold the objects are interleaved in a seeded random order, so an online learner sees a
// mixed stream; poses are uniform in a disc of radius pose_jitter_m, yaw uniform in [0, 360).
std::vector<Scene> plan_scenes(const ExperimentConfig& config);

int fold_count(const ExperimentConfig& config);

// The object an entry of scene.objects names: a configured polygon (scene.polygons, by name), a
// built-in, or a mesh file (with scene.mesh_scale and scene.mesh_up). Throws BadInput naming
// scene.objects.
ObjectPtr resolve_scene_object(const ExperimentConfig& config, const std::string& name);

}  // namespace graspcue::app
