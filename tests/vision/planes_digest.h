#pragma once
// A 64-bit digest of everything compute_planes() produces (basis, magnitude, jet size, salient and
// evaluation pixels, unit texels), bit for bit: two ImagePlanes have the same digest only if
// they are identical (up to hash collisions).
#include <cstdint>
#include <cstring>

#include "vision/planes.h"

namespace graspcue::vision::testing {

class Fnv1a {
 public:
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 1099511628211ull;
  }
  void add(float v) { add(&v, sizeof v); }
  void add(int v) { add(&v, sizeof v); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 1469598103934665603ull;
};

inline uint64_t planes_digest(const ImagePlanes& p) {
  Fnv1a h;
  const int n = p.width() * p.height();
  for (int i = 0; i < n; ++i) {
    const BasisVector b = p.basis(i);
    h.add(b.v, sizeof b.v);
    h.add(p.magnitude(i % p.width(), i / p.width()));
    h.add(p.jet_norm2(i));
  }
  for (int i : p.salient()) h.add(i);
  for (int i : p.eval_pixels()) h.add(i);
  for (int c = 0; c < 18; ++c) h.add(p.unit_texel(c), sizeof(float) * p.eval_count());
  return h.value();
}

}  // namespace graspcue::vision::testing
