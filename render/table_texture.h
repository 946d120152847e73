#pragma once
// Private to render/: the procedural table albedo (wood, cloth or flat), cached on a grid over the
// camera's view for speed.
#include <array>
#include <vector>

#include "render/renderer.h"

namespace graspcue::render::detail {

class TableTexture {
 public:
  TableTexture(const RenderOptions& options, const Camera& camera);
  // Linear RGB albedo at table point (x, y): bilinear lookup in the cache inside the view,
  // procedural outside it (bounce rays from the object may land anywhere).
  std::array<float, 3> albedo(float x, float y) const;
  // The procedural function itself.
  std::array<float, 3> procedural(float x, float y) const;

 private:
  enum class Kind { kWood, kCloth, kFlat } kind_;
  float mean_ = 0.14f, contrast_ = 0.35f;
  float x0_ = 0, y0_ = 0, texel_ = 1, inv_texel_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<float> cache_;  // nx * ny * 3, row y-major
};

}  // namespace graspcue::render::detail
