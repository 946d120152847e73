#pragma once
// The experiment configuration: one plain options struct per module, composed here (Drake style).
// Defaults live in the member initialisers; then the TOML file; then --set overrides (config.h).
#include <cstdint>
#include <string>
#include <vector>

#include "app/lib/config_fields.h"
#include "app/lib/dataset_options.h"
#include "app/trial/trial.h"
#include "core/options.h"
#include "core/polygon.h"
#include "learning/options.h"
#include "physics/grasp_options.h"
#include "render/renderer.h"
#include "vision/options.h"

namespace graspcue::app {

inline const EnumNames<trial::GraspOrder>& grasp_order_names() {
  static const EnumNames<trial::GraspOrder> names = {
      {trial::GraspOrder::kLargestFirst, "largest_first"},
      {trial::GraspOrder::kSmallestFirst, "smallest_first"}};
  return names;
}

struct SceneOptions {
  std::vector<std::string> objects = {"box", "triangle", "cylinder"};
  // The extruded polygons among the objects (inline tables in scene.objects, docs/objects.md),
  // each listed in `objects` by its name.
  std::vector<PolygonSpec> polygons;
  int trials_per_object = 40;
  double pose_jitter_m = 0.02;
  // Objects in one scene: 1 is the scene's object at its planned pose; more are placed without
  // overlap by app/lib/scene_placement.h (docs/datasets.md, "Several objects per scene") and an
  // experiment grasps them one after another (docs/physics.md, "Grasping in clutter").
  int objects_per_scene = 1;
  trial::GraspOrder grasp_order = trial::GraspOrder::kLargestFirst;
  // Objects of a scene may touch: each is placed against a neighbour and the scene is settled by a
  // short Bullet drop, whose poses are the labels (docs/datasets.md, "Several objects per scene").
  bool allow_contact = false;
  double mesh_scale = 1.0;
  std::string mesh_up = "z";

  template <class V>
  void visit(V& v) {
    v.field("objects", objects, polygons,
            "built-in object names (box, cube, triangle, cylinder, l_block, t_block, hammer, arc), "
            "mesh paths, or extruded polygons { polygon = [[x, y], ...], height = 0.04, density "
            "= 600 } (docs/objects.md)",
            1);
    v.field("trials_per_object", trials_per_object, "grasps per object and fold", 1, 100000);
    v.field("pose_jitter_m", pose_jitter_m,
            "object centre drawn uniformly within this radius of the origin; yaw uniform", 0.0,
            0.08);
    v.field("objects_per_scene", objects_per_scene,
            "objects in one scene, placed apart on the visible table; an experiment grasps each", 1,
            8);
    v.field("grasp_order", grasp_order,
            "which segmented region of a scene with several objects is grasped next",
            grasp_order_names());
    v.field("allow_contact", allow_contact,
            "objects of a scene may touch: placed against a neighbour, then settled by a short "
            "drop");
    v.field("mesh_scale", mesh_scale, "scale applied to mesh objects (like --scale)", 1e-4, 1e4);
    v.field("mesh_up", mesh_up, "up axis of mesh objects (like --up)", {"z", "y"});
  }
};

struct CrossvalOptions {
  int folds = 2;
  // A learning curve (docs/evaluation.md, "The paper's claims"): each fold's learner trains on the
  // first train_scenes scenes of its training stream (0 = all of them), train_passes times over.
  int train_scenes = 0;
  int train_passes = 1;
  // Outliers in the test set: this share of the test scenes has its object turned about its
  // centre after the image is taken (by 20-40 degrees either way; scene_plan.h), so the image
  // no longer shows the pose that is grasped.
  double test_outliers = 0.0;
  template <class V>
  void visit(V& v) {
    v.field("folds", folds, "number of cross-validation folds", 2, 10);
    v.field("train_scenes", train_scenes,
            "each fold learns from the first this many scenes of its training stream (0 = all)", 0,
            1000000);
    v.field("train_passes", train_passes, "passes of each fold's learner over its training stream",
            1, 10);
    v.field("test_outliers", test_outliers,
            "share of test scenes whose object is turned 20-40 degrees after the image is taken",
            0.0, 1.0);
  }
};

// The controllers compared on the same scenes; their names are those of the TOML text and of the
// result files (trials.csv's controller column, results.json's "controllers").
enum class Controller { kNative2, kNative3, kVision };

inline const EnumNames<Controller>& controller_names() {
  static const EnumNames<Controller> names = {{Controller::kNative2, "native2"},
                                              {Controller::kNative3, "native3"},
                                              {Controller::kVision, "vision"}};
  return names;
}
inline std::string to_string(Controller c) { return enum_name(controller_names(), c); }

// online: predict-then-learn on one stream; crossval: train on k-1 folds, test on the held-out
// one; native: only the native controllers, nothing is learned.
enum class ExperimentKind { kOnline, kCrossval, kNative };

inline const EnumNames<ExperimentKind>& experiment_kind_names() {
  static const EnumNames<ExperimentKind> names = {{ExperimentKind::kOnline, "online"},
                                                  {ExperimentKind::kCrossval, "crossval"},
                                                  {ExperimentKind::kNative, "native"}};
  return names;
}
inline std::string to_string(ExperimentKind k) { return enum_name(experiment_kind_names(), k); }

struct CompareOptions {
  std::vector<Controller> controllers = {Controller::kNative2, Controller::kNative3,
                                         Controller::kVision};
  template <class V>
  void visit(V& v) {
    v.field("controllers", controllers, "controllers run on the same scenes (Fig. 9)",
            controller_names(), 1);
  }
};

struct ExperimentConfig {
  std::string name = "default";
  int64_t seed = 1;
  ExperimentKind kind = ExperimentKind::kCrossval;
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
  DatasetOptions dataset;  // `graspcue dataset` only

  template <class V>
  void visit(V& v) {
    v.section("");
    v.field("name", name, "experiment name (used in the default output folder)");
    // 2^53 - 1: every seed is exactly representable in JSON readers that use doubles.
    v.field("seed", seed, "master seed of every random stream", 0, 9007199254740991);
    v.field("kind", kind, "experiment kind", experiment_kind_names());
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
    v.section("dataset");
    dataset.visit(v);
  }

  // Every key in its declared range, every module's own rules (their IsValid), and the rules
  // between sections (docs/configuration.md, "Validation"). False with *error naming the key.
  bool IsValid(std::string* error) const;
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
