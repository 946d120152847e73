#pragma once
// Private to render/: the one wrapper around Embree 3 (device, scene, BVH). No Embree types here.
#include <array>
#include <memory>

#include "core/object.h"

namespace graspcue::render::detail {

struct RayHit {
  float t = 0.0f;
  std::array<float, 3> normal{};  // geometric normal (object frame), unit, not yet faced forward
};

// A committed BVH over one triangle mesh in the object frame. Immutable after construction, so any
// number of threads may trace against it at once.
class ObjectBvh {
 public:
  explicit ObjectBvh(const TriangleMesh& mesh);  // throws RunFailure if Embree fails
  ~ObjectBvh();
  ObjectBvh(const ObjectBvh&) = delete;
  ObjectBvh& operator=(const ObjectBvh&) = delete;

  // Closest hit of o + t d with t in [t_near, t_far]; false if none.
  bool intersect(const float o[3], const float d[3], float t_near, float t_far, RayHit* hit) const;
  // Any hit with t in [t_near, t_far].
  bool occluded(const float o[3], const float d[3], float t_near, float t_far) const;

  const std::array<float, 3>& lo() const { return lo_; }
  const std::array<float, 3>& hi() const { return hi_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::array<float, 3> lo_{}, hi_{};
};

}  // namespace graspcue::render::detail
