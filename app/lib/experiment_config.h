#pragma once
// The experiment configuration: one plain options struct per module, composed here (Drake style).
// Defaults live in the member initialisers; then the TOML file; then --set overrides (config.h).
#include <cstdint>
#include <string>
#include <vector>

#include "app/lib/config_fields.h"
#include "app/trial/trial.h"
#include "learning/options.h"
#include "physics/grasp_options.h"
#include "render/renderer.h"
#include "vision/options.h"

namespace graspcue::app {

struct SceneOptions {
  std::vector<std::string> objects = {"box", "triangle", "cylinder"};
  int trials_per_object = 40;
  double pose_jitter_m = 0.02;
  double mesh_scale = 1.0;
  std::string mesh_up = "z";

  template <class V>
  void visit(V& v) {
    v.field("objects", objects,
            "built-in object names (box, cube, triangle, cylinder) or mesh paths", {}, 1);
    v.field("trials_per_object", trials_per_object, "grasps per object and fold", 1, 100000);
    v.field("pose_jitter_m", pose_jitter_m,
            "object centre drawn uniformly within this radius of the origin; yaw uniform", 0.0,
            0.08);
    v.field("mesh_scale", mesh_scale, "scale applied to mesh objects (like --scale)", 1e-4, 1e4);
    v.field("mesh_up", mesh_up, "up axis of mesh objects (like --up)", {"z", "y"});
  }
};

struct CrossvalOptions {
  int folds = 2;
  template <class V>
  void visit(V& v) {
    v.field("folds", folds, "number of cross-validation folds", 2, 10);
  }
};

struct CompareOptions {
  std::vector<std::string> controllers = {"native2", "native3", "vision"};
  template <class V>
  void visit(V& v) {
    v.field("controllers", controllers, "controllers run on the same scenes (Fig. 9)",
            {"native2", "native3", "vision"}, 1);
  }
};

struct ExperimentConfig {
  std::string name = "default";
  int64_t seed = 1;
  std::string kind = "crossval";
  SceneOptions scene;
  render::RenderOptions render;
  physics::GraspOptions grasp;
  FingerSetting fingers;  // [grasp] fingers
  trial::ServoOptions servo;
  vision::VisionOptions vision;
  learning::LearnerOptions learning;
  trial::TrainingSignalOptions training;
  CrossvalOptions crossval;
  CompareOptions compare;

  template <class V>
  void visit(V& v) {
    v.section("");
    v.field("name", name, "experiment name (used in the default output folder)");
    // 2^53 - 1: every seed is exactly representable in JSON readers that use doubles.
    v.field("seed", seed, "master seed of every random stream", 0, 9007199254740991);
    v.field("kind", kind, "experiment kind", {"online", "crossval", "native"});
    v.section("scene");
    scene.visit(v);
    v.section("render");
    render.visit(v);
    v.section("grasp");
    v.field("fingers", fingers,
            "2, 3, or \"choose\" (the learner picks per trial: the lower E^[M0], see "
            "learning.finger_neighbours)");
    grasp.visit(v);
    v.section("servo");
    servo.visit(v);
    v.section("vision");
    vision.visit(v);
    v.section("learning");
    learning.visit(v);
    training.visit(v);
    v.section("crossval");
    crossval.visit(v);
    v.section("compare");
    compare.visit(v);
  }
};

// The options of the trial stages, from the experiment's sections.
inline trial::TrialSetup trial_setup(const ExperimentConfig& c) {
  trial::TrialSetup setup;
  setup.servo = c.servo;
  setup.vision = c.vision;
  setup.grasp = c.grasp;
  setup.training = c.training;
  return setup;
}

}  // namespace graspcue::app
