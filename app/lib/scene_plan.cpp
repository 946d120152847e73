#include "app/lib/scene_plan.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/rng.h"
#include "mesh/mesh_loader.h"

namespace graspcue::app {

int fold_count(const ExperimentConfig& config) {
  return config.kind == ExperimentKind::kCrossval ? config.crossval.folds : 1;
}

ObjectPtr resolve_scene_object(const ExperimentConfig& config, const std::string& name) {
  const auto& objects = config.scene.objects;
  for (const PolygonSpec& p : config.scene.polygons) {
    if (p.name != name) continue;
    const auto at = std::find(objects.begin(), objects.end(), name) - objects.begin();
    return make_polygon_object(p, "scene.objects[" + std::to_string(at) + "]");
  }
  const char up = config.scene.mesh_up.empty() ? 'z' : config.scene.mesh_up[0];
  return mesh::resolve_object(name, config.scene.mesh_scale, up, "scene.objects");
}

Pose2D test_pose(const Scene& s) {
  if (s.test_turn_deg == 0) return s.pose;
  Pose2D p = s.pose;
  p.yaw_deg = wrap_deg(p.yaw_deg + s.test_turn_deg);
  return p;
}

std::vector<Scene> plan_scenes(const ExperimentConfig& config) {
  const int folds = fold_count(config);
  const int n_obj = static_cast<int>(config.scene.objects.size());
  const int per_fold = n_obj * config.scene.trials_per_object;
  const uint64_t seed = static_cast<uint64_t>(config.seed);
  std::vector<Scene> scenes;
  scenes.reserve(static_cast<size_t>(folds) * per_fold);
  for (int fold = 0; fold < folds; ++fold) {
    // Balanced object sequence, shuffled (Fisher-Yates) from the fold's own stream.
    std::vector<int> objects;
    for (int t = 0; t < config.scene.trials_per_object; ++t) {
      for (int o = 0; o < n_obj; ++o) objects.push_back(o);
    }
    Rng order(seed, static_cast<uint64_t>(fold), Purpose::kFoldSplit);
    for (int i = per_fold - 1; i > 0; --i) {
      const int j = static_cast<int>(order.below(static_cast<uint64_t>(i) + 1));
      std::swap(objects[i], objects[j]);
    }
    for (int i = 0; i < per_fold; ++i) {
      Scene s;
      s.index = fold * per_fold + i;
      s.fold = fold;
      s.object_index = objects[i];
      s.object = config.scene.objects[objects[i]];
      Rng r(seed, static_cast<uint64_t>(s.index), Purpose::kScene);
      // Uniform in the disc: radius ~ sqrt(u).
      const double radius = config.scene.pose_jitter_m * std::sqrt(r.uniform());
      const double angle = 2.0 * kPi * r.uniform();
      s.pose.x = radius * std::cos(angle);
      s.pose.y = radius * std::sin(angle);
      s.pose.yaw_deg = 360.0 * r.uniform();
      if (config.crossval.test_outliers > 0) {
        Rng turn(seed, static_cast<uint64_t>(s.index), Purpose::kTestOutlier);
        if (turn.uniform() < config.crossval.test_outliers) {
          const double magnitude = 20.0 + 20.0 * turn.uniform();
          s.test_turn_deg = turn.uniform() < 0.5 ? -magnitude : magnitude;
        }
      }
      scenes.push_back(s);
    }
  }
  return scenes;
}

}  // namespace graspcue::app
