#include "vision/planes.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"

namespace graspcue::vision {

namespace {

// OpenCV's BORDER_REFLECT_101 (the default of cv::sepFilter2D): ... 2 1 | 0 1 2 ... | n-2 n-3.
int reflect101(int p, int n) {
  if (n == 1) return 0;
  while (p < 0 || p >= n) p = p < 0 ? -p : 2 * (n - 1) - p;
  return p;
}

// Half kernels h[k] = tap at +k, k = 0..R; the tap at -k is (-1)^n h[k].
struct HalfKernels {
  int radius = 0;
  std::vector<float> x[4], y[4];
};

HalfKernels half_kernels(double sigma) {
  HalfKernels h;
  h.radius = kernel_radius(sigma);
  for (int n = 0; n < 4; ++n) {
    const std::vector<float> kx = kernel_x(n, sigma), ky = kernel_y(n, sigma);
    h.x[n].assign(kx.begin() + h.radius, kx.end());
    h.y[n].assign(ky.begin() + h.radius, ky.end());
  }
  return h;
}

// The hot loops are compiled for AVX-512, AVX2 and baseline x86-64 and picked at load time. They
// use only element-wise adds, multiplies and square roots in a fixed order, and planes.cpp is
// built with -ffp-contract=off (GCC would otherwise fuse multiply-adds wherever the target has
// FMA), so every version gives the same bits: tests/vision/test_isa_identity.cpp checks this
// against builds of this file for a single instruction set (GRASPCUE_VISION_NO_CLONES).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(GRASPCUE_VISION_NO_CLONES)
#define GRASPCUE_VISION_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GRASPCUE_VISION_CLONES
#endif

// Register blocks of 16 floats: one AVX-512 register, two AVX2 or four SSE registers (the
// compiler splits the generic vector), the same arithmetic in every version.
constexpr int kBlock = 16;
constexpr int kLanes = kBlock;  // spare columns so that blocks may run past the last column
typedef float VBlock __attribute__((vector_size(kBlock * sizeof(float))));
#define GRASPCUE_LOAD(v, p) __builtin_memcpy(&(v), (p), sizeof(VBlock))
#define GRASPCUE_STORE(p, v) __builtin_memcpy((p), &(v), sizeof(VBlock))

// One 1-D pass of the derivative orders j in [kLo, kHi] of the kernels h[j] (half kernels, tap
// at -k = (-1)^j tap at +k) over `count` outputs: out[j][i] = sum_k h[j][|k|] in[i + k * step]
// (signed). `in` points at the input of output 0; in[i +- radius * step] must exist for i up to
// count rounded up to the block. Even orders use in[+k] + in[-k] and odd ones in[+k] - in[-k]:
// the sums are shared, and each block of outputs is accumulated in registers over all taps.
// step = padded row width filters down the columns, step = 1 along a row.
template <int kLo, int kHi>
GRASPCUE_VISION_CLONES void fold_pass(const float* __restrict in, ptrdiff_t step, int count,
                                      int radius, const float* const* h, float* const* out) {
  static_assert(kLo >= 0 && kHi <= 3 && kLo <= kHi, "orders 0..3");
  const float* __restrict h0 = h[0];
  const float* __restrict h1 = h[1];
  const float* __restrict h2 = h[2];
  const float* __restrict h3 = h[3];
  for (int i = 0; i < count; i += kBlock) {
    VBlock centre;
    GRASPCUE_LOAD(centre, in + i);
    VBlock o0 = h0[0] * centre, o1 = centre * 0.f, o2 = h2[0] * centre, o3 = centre * 0.f;
    for (int k = 1; k <= radius; ++k) {
      VBlock a, b;
      GRASPCUE_LOAD(a, in + i + k * step);
      GRASPCUE_LOAD(b, in + i - k * step);
      const VBlock sum = a + b, dif = a - b;
      if constexpr (kLo <= 0) o0 += h0[k] * sum;
      if constexpr (kLo <= 1 && kHi >= 1) o1 += h1[k] * dif;
      if constexpr (kLo <= 2 && kHi >= 2) o2 += h2[k] * sum;
      if constexpr (kHi >= 3) o3 += h3[k] * dif;
    }
    if constexpr (kLo <= 0) GRASPCUE_STORE(out[0] + i, o0);
    if constexpr (kLo <= 1 && kHi >= 1) GRASPCUE_STORE(out[1] + i, o1);
    if constexpr (kLo <= 2 && kHi >= 2) GRASPCUE_STORE(out[2] + i, o2);
    if constexpr (kHi >= 3) GRASPCUE_STORE(out[3] + i, o3);
  }
}

// m[x] = sqrt(lx^2 + ly^2). Vectorised by the compiler (planes.cpp is built with -fno-math-errno;
// sqrt is exactly rounded, so every version gives the same bits).
GRASPCUE_VISION_CLONES void magnitude_row(const float* __restrict lx, const float* __restrict ly,
                                          int width, float* __restrict m) {
  for (int x = 0; x < width; ++x) m[x] = std::sqrt(lx[x] * lx[x] + ly[x] * ly[x]);
}

// jn[x] (+)= the invariant jet size of the nine maps at x (weights 1 1 | 1 2 1 | 1 3 3 1); the
// rows have spare columns up to a multiple of the block, jn only `width`.
GRASPCUE_VISION_CLONES void jet_norm_row(const float* const* rows, int width, bool first,
                                         float* __restrict jn) {
  const float* __restrict r0 = rows[0];
  const float* __restrict r1 = rows[1];
  const float* __restrict r2 = rows[2];
  const float* __restrict r3 = rows[3];
  const float* __restrict r4 = rows[4];
  const float* __restrict r5 = rows[5];
  const float* __restrict r6 = rows[6];
  const float* __restrict r7 = rows[7];
  const float* __restrict r8 = rows[8];
  int x = 0;
  for (; x + kBlock <= width; x += kBlock) {
    VBlock v0, v1, v2, v3, v4, v5, v6, v7, v8, acc;
    GRASPCUE_LOAD(v0, r0 + x);
    GRASPCUE_LOAD(v1, r1 + x);
    GRASPCUE_LOAD(v2, r2 + x);
    GRASPCUE_LOAD(v3, r3 + x);
    GRASPCUE_LOAD(v4, r4 + x);
    GRASPCUE_LOAD(v5, r5 + x);
    GRASPCUE_LOAD(v6, r6 + x);
    GRASPCUE_LOAD(v7, r7 + x);
    GRASPCUE_LOAD(v8, r8 + x);
    const VBlock v = v0 * v0 + v1 * v1 + v2 * v2 + 2.f * v3 * v3 + v4 * v4 + v5 * v5 +
                     3.f * v6 * v6 + 3.f * v7 * v7 + v8 * v8;
    if (first) {
      acc = v;
    } else {
      GRASPCUE_LOAD(acc, jn + x);
      acc += v;
    }
    GRASPCUE_STORE(jn + x, acc);
  }
  for (; x < width; ++x) {
    const float v = r0[x] * r0[x] + r1[x] * r1[x] + r2[x] * r2[x] + 2.f * r3[x] * r3[x] +
                    r4[x] * r4[x] + r5[x] * r5[x] + 3.f * r6[x] * r6[x] + 3.f * r7[x] * r7[x] +
                    r8[x] * r8[x];
    jn[x] = first ? v : jn[x] + v;
  }
}

// The 9 maps of one scale, one output row at a time, columns first: row(y, dst) filters the
// padded image down the columns at row y with the four y-orders (u_j, over the whole padded
// width, reading 2r + 1 image rows that stay in cache from one output row to the next), then
// along each u_j row with the x-orders that pair with j, storing straight into the nine
// destination rows. Filtering the columns first means the second pass reads one cached row per
// map instead of 2r + 1 rows of four whole-image intermediates. `padded` has `pad` >= r mirrored
// pixels on every side plus kLanes spare columns on the right, so the register blocks may run past
// the last column: each destination row must have kLanes writable floats after its end (they
// receive garbage).
class ScaleFilter {
 public:
  ScaleFilter(const FloatBuffer& padded, size_t padded_width, int pad, int width, double sigma)
      : h_(half_kernels(sigma)),
        padded_(padded.data()),
        padded_width_(padded_width),
        pad_(pad),
        width_(width),
        u_width_((padded_width + kLanes - 1) / kLanes * kLanes) {
    u_.reset(new float[4 * u_width_]);
  }

  // Output row y of the nine maps into dst[0..8] (filters.h order: L_x L_y | L_xx L_xy L_yy |
  // L_xxx L_xxy L_xyy L_yyy). Not thread-safe (one scratch row set per filter).
  void row(int y, float* const* dst) {
    const int r = h_.radius;
    const float* hx[4] = {h_.x[0].data(), h_.x[1].data(), h_.x[2].data(), h_.x[3].data()};
    const float* hy[4] = {h_.y[0].data(), h_.y[1].data(), h_.y[2].data(), h_.y[3].data()};
    float* const u[4] = {&u_[0], &u_[u_width_], &u_[2 * u_width_], &u_[3 * u_width_]};
    // Columns: u_j = y-order j at image row y, padded columns 0 .. padded_width - kLanes - 1.
    const float* centre = padded_ + static_cast<size_t>(y + pad_) * padded_width_;
    fold_pass<0, 3>(centre, static_cast<ptrdiff_t>(padded_width_),
                    static_cast<int>(padded_width_) - kLanes, r, hy, u);
    // Rows: out[j][n] is the map of x-order n and y-order j (unused slots stay null).
    float* const out[4][4] = {{nullptr, dst[0], dst[2], dst[5]},
                              {dst[1], dst[3], dst[6], nullptr},
                              {dst[4], dst[7], nullptr, nullptr},
                              {dst[8], nullptr, nullptr, nullptr}};
    fold_pass<1, 3>(u[0] + pad_, 1, width_, r, hx, out[0]);
    fold_pass<0, 2>(u[1] + pad_, 1, width_, r, hx, out[1]);
    fold_pass<0, 1>(u[2] + pad_, 1, width_, r, hx, out[2]);
    fold_pass<0, 0>(u[3] + pad_, 1, width_, r, hx, out[3]);
  }

 private:
  HalfKernels h_;
  const float* padded_;
  size_t padded_width_;
  int pad_, width_;
  size_t u_width_;
  std::unique_ptr<float[]> u_;
};

// Both scales into the 18 basis planes (plane k of pixel i at basis[k * plane_size + i]; every
// plane has kLanes spare floats after its last row for the register blocks), the fine gradient
// magnitude and the jet size. The column passes store straight into the planes with full vector
// stores; each output row is then still in L1 for the magnitude and the jet size.
void filter_bank(const FloatBuffer& padded, size_t padded_width, int pad, int width, int height,
                 double sigma_fine, double sigma_coarse, float* basis, size_t plane_size,
                 float* magnitude, float* jet_norm2) {
  ScaleFilter fine(padded, padded_width, pad, width, sigma_fine);
  ScaleFilter coarse(padded, padded_width, pad, width, sigma_coarse);
  for (int y = 0; y < height; ++y) {
    float* rows[18];
    for (int k = 0; k < 18; ++k) rows[k] = basis + k * plane_size + static_cast<size_t>(y) * width;
    // Row y's spare outputs land at the start of row y + 1, which is written next.
    fine.row(y, rows);
    coarse.row(y, rows + 9);
    magnitude_row(rows[0], rows[1], width, magnitude + static_cast<size_t>(y) * width);
    float* jn = jet_norm2 + static_cast<size_t>(y) * width;
    jet_norm_row(rows, width, true, jn);
    jet_norm_row(rows + 9, width, false, jn);
  }
}

}  // namespace

BasisVector ImagePlanes::basis(int index) const {
  BasisVector b;
  const float* src = &basis_[static_cast<size_t>(index)];
  for (int k = 0; k < 18; ++k) b.v[k] = src[k * plane_size_];
  return b;
}

void ImagePlanes::direction(int index, float* c, float* s) const {
  const float m = magnitude_[index];
  if (m > 0.f) {
    *c = component(index, 0) / m;
    *s = component(index, 1) / m;
  } else {
    *c = 1.f;
    *s = 0.f;
  }
}

bool ImagePlanes::is_salient(int index) const {
  return std::binary_search(salient_.begin(), salient_.end(), index);
}

std::optional<std::pair<int, int>> nearest_salient(const ImagePlanes& planes, int x, int y) {
  std::optional<std::pair<int, int>> best;
  long long best_d2 = 0;
  for (int index : planes.salient()) {  // ascending: the first of equally near pixels wins
    const int sx = index % planes.width(), sy = index / planes.width();
    const long long dx = sx - x, dy = sy - y;
    const long long d2 = dx * dx + dy * dy;
    if (!best || d2 < best_d2) {
      best = std::make_pair(sx, sy);
      best_d2 = d2;
    }
  }
  return best;
}

double ImagePlanes::orientation_deg(int x, int y) const {
  const int i = y * width_ + x;
  return wrap_deg(rad_to_deg(
      std::atan2(static_cast<double>(component(i, 1)), static_cast<double>(component(i, 0)))));
}

ImagePlanes compute_planes(const ImageF& grey, const VisionOptions& options) {
  if (grey.width <= 0 || grey.height <= 0 || grey.empty()) throw BadInput("vision: empty image");
  if (grey.channels != 1) throw BadInput("vision: expected a single-channel grey image");
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  ImagePlanes p;
  const int w = grey.width, h = grey.height;
  p.width_ = w;
  p.height_ = h;
  const int pad =
      std::max(kernel_radius(options.sigma_fine_px), kernel_radius(options.sigma_coarse_px));
  const size_t pw = static_cast<size_t>(w) + 2 * pad + kLanes;
  FloatBuffer padded(pw * (static_cast<size_t>(h) + 2 * pad));
  for (int y = -pad; y < h + pad; ++y) {
    const float* src = &grey.data[static_cast<size_t>(reflect101(y, h)) * w];
    float* dst = &padded[static_cast<size_t>(y + pad) * pw];
    for (int x = -pad; x < 0; ++x) dst[x + pad] = src[reflect101(x, w)];
    std::copy(src, src + w, dst + pad);
    for (int x = w; x < w + pad; ++x) dst[x + pad] = src[reflect101(x, w)];
    std::fill(dst + w + 2 * pad, dst + pw, 0.f);  // spare columns of the register blocks
  }
  const size_t n = static_cast<size_t>(w) * h;
  p.plane_size_ = n + kLanes;
  p.basis_.resize(18 * p.plane_size_);
  p.magnitude_.resize(n);
  p.jet_norm2_.resize(n);
  filter_bank(padded, pw, pad, w, h, options.sigma_fine_px, options.sigma_coarse_px,
              p.basis_.data(), p.plane_size_, p.magnitude_.data(), p.jet_norm2_.data());

  // Salient pixels: gradient magnitude above the floor and a maximum across the edge (the two
  // neighbours along the gradient, quantised to 45 degrees). Ties: >= on the + side, > on the -
  // side, so a plateau of two equal pixels keeps exactly one.
  const float floor = static_cast<float>(options.salient_floor);
  const float tan22 = 0.41421356f;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const float m = p.magnitude_[i];
      if (!(m > floor)) continue;
      const float dc = p.component(i, 0),
                  dr = -p.component(i, 1);  // gradient in (column, row) steps
      int ox, oy;
      if (std::fabs(dr) <= tan22 * std::fabs(dc)) {
        ox = 1, oy = 0;
      } else if (std::fabs(dc) <= tan22 * std::fabs(dr)) {
        ox = 0, oy = 1;
      } else {
        ox = 1, oy = (dc * dr > 0) ? 1 : -1;
      }
      const float m_plus = p.magnitude_[i + static_cast<long>(oy) * w + ox];
      const float m_minus = p.magnitude_[i - static_cast<long>(oy) * w - ox];
      if (m >= m_plus && m > m_minus) p.salient_.push_back(static_cast<int>(i));
    }
  }

  if (options.salient_only) {
    p.eval_ = p.salient_;
  } else {
    p.eval_.resize(n);
    for (size_t i = 0; i < n; ++i) p.eval_[i] = static_cast<int>(i);
  }
  const size_t count = p.eval_.size();
  p.eval_stride_ = (count + 15) / 16 * 16;
  p.unit_texel_.assign(18 * p.eval_stride_, 0.f);
  p.eval_has_gradient_.assign(count, 0);
  float v[18];
  for (size_t e = 0; e < count; ++e) {
    const int i = p.eval_[e];
    float c, s;
    p.direction(i, &c, &s);
    steer_fast(steer_matrix_fast(c, s), p.basis(i).v, v, 2);
    float norm2 = 0.f;
    for (float a : v) norm2 += a * a;
    const float inv = norm2 > 0.f ? 1.f / std::sqrt(norm2) : 0.f;
    for (int k = 0; k < 18; ++k) p.unit_texel_[k * p.eval_stride_ + e] = v[k] * inv;
    p.eval_has_gradient_[e] = p.magnitude_[i] > 0.f ? 1 : 0;
  }
  return p;
}

std::vector<float> response_at(const ImagePlanes& planes, int x, int y, PrimitiveKind kind,
                               double* orientation_deg) {
  if (!planes.contains(x, y)) {
    throw BadInput("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
                   std::to_string(planes.width()) + " x " + std::to_string(planes.height()) +
                   " image");
  }
  const int index = y * planes.width() + x;
  float c, s;
  planes.direction(index, &c, &s);
  float v[18];
  steer_fast(steer_matrix_fast(c, s), planes.basis(index).v, v, 2);
  if (orientation_deg) *orientation_deg = planes.orientation_deg(x, y);
  const int size = kind == PrimitiveKind::kEdgel ? kEdgelSize : kTexelSize;
  return std::vector<float>(v, v + size);
}

void restrict_evaluation(ImagePlanes* planes, double center_x, double center_y, double radius_px) {
  ImagePlanes& p = *planes;
  const size_t old_stride = p.eval_stride_;
  std::vector<size_t> kept;
  for (size_t e = 0; e < p.eval_.size(); ++e) {
    const int i = p.eval_[e];
    const int col = i % p.width_, row = i / p.width_;
    const double dx = col - center_x, dy = row - center_y;
    if (dx * dx + dy * dy <= radius_px * radius_px) kept.push_back(e);
  }
  const size_t count = kept.size();
  const size_t stride = (count + 15) / 16 * 16;
  FloatBuffer texel(18 * stride, 0.f);
  std::vector<int> eval(count);
  std::vector<uint8_t> has_gradient(count);
  for (size_t k = 0; k < count; ++k) {
    eval[k] = p.eval_[kept[k]];
    has_gradient[k] = p.eval_has_gradient_[kept[k]];
    for (size_t c = 0; c < 18; ++c) texel[c * stride + k] = p.unit_texel_[c * old_stride + kept[k]];
  }
  p.eval_ = std::move(eval);
  p.eval_has_gradient_ = std::move(has_gradient);
  p.unit_texel_ = std::move(texel);
  p.eval_stride_ = stride;
}

}  // namespace graspcue::vision
