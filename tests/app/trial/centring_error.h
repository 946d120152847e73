#pragma once
// How far visual servoing's hand centre lands from the object, measured against references the
// segmentation never sees (docs/physics.md, "Centring accuracy"): the centroid of the renderer's
// true object mask mapped to the table (what segmentation should find: the object as the camera
// sees it, perspective included), and the object's true pose centre.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "app/trial/observe.h"
#include "core/rng.h"
#include "render/renderer.h"

namespace graspcue::trial::testing {

struct CentringError {
  bool found = false;     // segmentation found a region
  double vs_mask_mm = 0;  // hand centre to the true mask's centroid on the table
  double vs_pose_mm = 0;  // hand centre to the object's pose centre
};

// Observes `scene` (keeping the labels) and measures the hand centre against both references.
inline CentringError centring_error(const render::Renderer& renderer, const TrialScene& scene,
                                    const ServoOptions& servo = ServoOptions{}) {
  const Observation obs = observe(renderer, scene, servo, /*keep_labels=*/true);
  CentringError e;
  e.found = obs.segmentation.found;
  double sc = 0, sr = 0;
  int n = 0;
  for (int y = 0; y < obs.mask.height; ++y) {
    for (int x = 0; x < obs.mask.width; ++x) {
      if (obs.mask.at(x, y) == 0) continue;
      sc += x;
      sr += y;
      ++n;
    }
  }
  double mx = 0, my = 0;
  if (n > 0) renderer.camera().pixel_to_table(sc / n, sr / n, &mx, &my);
  const Eigen::Vector2d hand = obs.hand_center_xy;
  e.vs_mask_mm = 1000.0 * std::hypot(hand.x() - mx, hand.y() - my);
  e.vs_pose_mm = 1000.0 * std::hypot(hand.x() - scene.pose.x, hand.y() - scene.pose.y);
  return e;
}

// A pose as the experiment draws them (app/lib/scene_plan.h): centre uniform in a disc of
// `radius_m` about the origin, yaw uniform in [0, 360); pose i of a seed from its own test stream.
inline Pose2D random_pose(uint64_t seed, uint64_t i, double radius_m = 0.02) {
  Rng rng(seed, i, Purpose::kTest, 0);
  const double r = radius_m * std::sqrt(rng.uniform());
  const double phi = 2.0 * 3.14159265358979323846 * rng.uniform();
  return {r * std::cos(phi), r * std::sin(phi), 360.0 * rng.uniform()};
}

// The q-quantile (0..1, nearest rank) of `v`.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(k, 1, v.size()) - 1];
}

}  // namespace graspcue::trial::testing
