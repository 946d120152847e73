#pragma once
// Everything the features of a model share about one image, computed once per image by
// compute_planes(): the 18 basis responses, gradient magnitude and orientation, the salient pixels
// and the steered, unit-length texel vectors of the pixels that evaluation scans.
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/image.h"
#include "vision/filters.h"
#include "vision/options.h"

namespace graspcue::vision {

enum class PrimitiveKind { kEdgel, kTexel };

// Allocator that leaves floats uninitialised on resize: the planes are written in full right
// after allocation, and zeroing megabytes per image costs a measurable share of compute_planes.
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) {}
  template <class U>
  void construct(U* p) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using FloatBuffer = std::vector<float, UninitialisedAllocator<float>>;

// The 18 basis responses of one pixel: fine scale then coarse, each in the order of filters.h.
struct BasisVector {
  float v[18];
  float operator[](int k) const { return v[k]; }
};

class ImagePlanes {
 public:
  int width() const { return width_; }
  int height() const { return height_; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  // The 18 scale-normalised basis responses at pixel `index` = y * width + x (column x, row y),
  // gathered from the 18 planes. Pixel must be inside.
  BasisVector basis(int index) const;
  BasisVector basis(int x, int y) const { return basis(y * width_ + x); }
  // Basis response k (0..17) at pixel `index`.
  float component(int index, int k) const { return basis_[k * plane_size_ + index]; }
  // Rotation-invariant squared size of the jet at pixel `index`, summed over both scales:
  // |L1|^2 + (L_xx^2 + 2 L_xy^2 + L_yy^2) + (L_xxx^2 + 3 L_xxy^2 + 3 L_xyy^2 + L_yyy^2). The plain
  // squared length of a steered texel follows from it with a few terms (features.cpp).
  float jet_norm2(int index) const { return jet_norm2_[index]; }
  // Fine-scale gradient magnitude sigma * |grad I| (grey levels).
  float magnitude(int x, int y) const { return magnitude_[static_cast<size_t>(y) * width_ + x]; }
  // Unit gradient direction (cos, sin of theta_l, y up); (1, 0) where the gradient vanishes.
  void direction(int index, float* c, float* s) const;
  // theta_l = atan2(L_y, L_x) at the fine scale, in [0, 360) degrees.
  double orientation_deg(int x, int y) const;

  // Salient pixels (index y * width + x), ascending.
  const std::vector<int>& salient() const { return salient_; }
  bool is_salient(int index) const;
  // Pixels that evaluation scans (salient pixels or all pixels), ascending, and for each the
  // steered texel vector divided by its length (zeros where it vanishes), stored component-major:
  // unit_texel(c)[i] for c = 0..17 and i < eval_count(); padded to a multiple of 16 with zeros.
  const std::vector<int>& eval_pixels() const { return eval_; }
  int eval_count() const { return static_cast<int>(eval_.size()); }
  const float* unit_texel(int c) const {
    return &unit_texel_[static_cast<size_t>(c) * eval_stride_];
  }
  // 1 where the fine gradient of eval pixel i is non-zero (an edgel is defined there).
  const std::vector<uint8_t>& eval_has_gradient() const { return eval_has_gradient_; }

 private:
  friend ImagePlanes compute_planes(const ImageF& grey, const VisionOptions& options);
  friend void restrict_evaluation(ImagePlanes* planes, double center_x, double center_y,
                                  double radius_px);
  int width_ = 0, height_ = 0;
  // The basis is stored as 18 planes (component-major): the filter bank writes whole rows with
  // vector stores, and an edgel reads 2 of the 18 components (docs/performance.md, vision).
  size_t plane_size_ = 0;  // width * height + spare floats for the filter bank's register blocks
  FloatBuffer basis_;      // 18 * plane_size_
  FloatBuffer magnitude_;  // width * height
  FloatBuffer jet_norm2_;  // width * height
  std::vector<int> salient_;
  std::vector<int> eval_;
  size_t eval_stride_ = 0;
  FloatBuffer unit_texel_;  // 18 * eval_stride_
  std::vector<uint8_t> eval_has_gradient_;
};

// Keeps only the evaluation pixels within radius_px of (center_x, center_y) (column, row), in
// place: a feature is then matched inside that window alone (its compound parts may still reach
// outside it). In a scene with several objects each grasp evaluates the features in its own
// region's window (docs/physics.md, "Grasping in clutter"). The salient pixels stay as they were.
void restrict_evaluation(ImagePlanes* planes, double center_x, double center_y, double radius_px);

// The salient pixel nearest to (x, y) in Euclidean distance, as (column, row); ties go to the first
// in row-major order. (x, y) itself when it is salient; nullopt when nothing is salient. Matching
// scans salient pixels only (VisionOptions::salient_only, the default), so a primitive taken at a
// pixel that is not salient does not in general reach strength 1 on its own image.
std::optional<std::pair<int, int>> nearest_salient(const ImagePlanes& planes, int x, int y);

// Filters one grey image (values in grey levels, any range). Throws BadInput on an empty image or a
// multi-channel one. Single-threaded (so the experiment loop can run trials in parallel).
ImagePlanes compute_planes(const ImageF& grey, const VisionOptions& options);

// The primitive vector at pixel (x, y) steered to its own orientation theta_l: 2 numbers (edgel,
// fine L_u, L_v) or 18 (texel, fine then coarse). This is what `graspcue features --at` prints.
// Throws BadInput if (x, y) is outside the image.
std::vector<float> response_at(const ImagePlanes& planes, int x, int y, PrimitiveKind kind,
                               double* orientation_deg);

}  // namespace graspcue::vision
