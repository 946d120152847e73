#pragma once
// Private to render/: the one wrapper around Embree 3 (device, scene, BVH). No Embree types here.
#include <algorithm>
#include <array>
#include <memory>

#include "core/object.h"

namespace graspcue::render::detail {

struct RayHit {
  float t = 0.0f;
  std::array<float, 3> normal{};  // geometric normal (object frame), unit, not yet faced forward
};

// Up to eight vertical planes nx x + ny y <= c in the object frame that every vertex of a mesh lies
// within, besides the sides of its bounding box: the edges of its footprint's convex hull when the
// hull has at most eight (exact for a convex prism), else the box's four diagonal cuts (an
// octagon); axis-parallel planes are left to the box. Each c carries kFootprintMarginM, far above
// the rounding of the float test and of Embree's hit points (micrometres against a tenth of one),
// so a ray the planes reject cannot hit the mesh; and far below the 10 um a ray leaving a surface
// starts above it, so rays that leave a convex object outwards are rejected.
struct FootprintPlanes {
  int count = 0;
  std::array<float, 8> nx{}, ny{}, c{};

  // Clips the ray o + t d, t in [*t0, *t1] (object frame), to the planes; false when nothing is
  // left.
  bool clip(const float* o, const float* d, float* t0, float* t1) const {
    for (int k = 0; k < count; ++k) {
      const float a = c[k] - (nx[k] * o[0] + ny[k] * o[1]);  // o + t d inside: t b <= a
      const float b = nx[k] * d[0] + ny[k] * d[1];
      if (b > 0.0f) {
        *t1 = std::min(*t1, a / b);
      } else if (b < 0.0f) {
        *t0 = std::max(*t0, a / b);
      } else if (a < 0.0f) {
        return false;
      }
      if (*t0 > *t1) return false;
    }
    return true;
  }
};
inline constexpr double kFootprintMarginM = 2e-6;
FootprintPlanes footprint_planes(const TriangleMesh& mesh);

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
  const FootprintPlanes& footprint() const { return footprint_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::array<float, 3> lo_{}, hi_{};
  FootprintPlanes footprint_;
};

}  // namespace graspcue::render::detail
