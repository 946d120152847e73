#include "vision/planes.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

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

// The hot loops are compiled twice, for AVX2 and for the baseline x86-64, and picked at load time.
// Only element-wise adds and multiplies in a fixed order (no FMA contraction under -std=c++17), so
// both versions give the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define GRASPCUE_VISION_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define GRASPCUE_VISION_CLONES
#endif

constexpr int kLanes = 16;  // spare columns so that 8-wide blocks may run past the last column
typedef float V8 __attribute__((vector_size(32)));
#define GRASPCUE_LOAD8(v, p) __builtin_memcpy(&(v), (p), 32)
#define GRASPCUE_STORE8(p, v) __builtin_memcpy((p), &(v), 32)

// Row pass shared by all 9 maps of a scale: the four x-derivative orders 0..3 of one padded row.
// `in` points at image column 0 of the padded row (in[-R] .. in[W-1+R+kLanes] exist). The even
// kernels use in[x+k] + in[x-k] and the odd ones in[x+k] - in[x-k]: the sums are shared, and each
// block of 8 outputs is accumulated in registers over all taps.
GRASPCUE_VISION_CLONES
void row_pass(const float* __restrict in, int width, int radius, const float* __restrict h0,
              const float* __restrict h1, const float* __restrict h2, const float* __restrict h3,
              float* __restrict t0, float* __restrict t1, float* __restrict t2,
              float* __restrict t3) {
  for (int x = 0; x < width; x += 8) {
    V8 centre;
    GRASPCUE_LOAD8(centre, in + x);
    V8 a0 = h0[0] * centre, a2 = h2[0] * centre;
    V8 a1 = centre * 0.f, a3 = centre * 0.f;
    for (int k = 1; k <= radius; ++k) {
      V8 p, q;
      GRASPCUE_LOAD8(p, in + x + k);
      GRASPCUE_LOAD8(q, in + x - k);
      const V8 sum = p + q, dif = p - q;
      a0 += h0[k] * sum;
      a1 += h1[k] * dif;
      a2 += h2[k] * sum;
      a3 += h3[k] * dif;
    }
    GRASPCUE_STORE8(t0 + x, a0);
    GRASPCUE_STORE8(t1 + x, a1);
    GRASPCUE_STORE8(t2 + x, a2);
    GRASPCUE_STORE8(t3 + x, a3);
  }
}

// Column pass of one intermediate (x-order n) for one output row: the y-orders j in [kLo, kHi]
// (the bank needs n = 0: j = 1..3; n = 1: 0..2; n = 2: 0..1; n = 3: 0). `rows` points at the
// intermediate row of the output pixel; rows +- k*stride exist. Even j use the sums, odd j the
// differences of the mirrored rows.
template <int kLo, int kHi>
GRASPCUE_VISION_CLONES void column_pass(const float* __restrict rows, size_t stride, int width,
                                        int radius, const float* const* hy, float* const* out) {
  static_assert(kLo >= 0 && kHi <= 3 && kLo <= kHi, "orders 0..3");
  const float* __restrict h0 = hy[0];
  const float* __restrict h1 = hy[1];
  const float* __restrict h2 = hy[2];
  const float* __restrict h3 = hy[3];
  for (int x = 0; x < width; x += 8) {
    V8 centre;
    GRASPCUE_LOAD8(centre, rows + x);
    V8 o0 = h0[0] * centre, o1 = centre * 0.f, o2 = h2[0] * centre, o3 = centre * 0.f;
    for (int k = 1; k <= radius; ++k) {
      V8 a, b;
      GRASPCUE_LOAD8(a, rows + k * stride + x);
      GRASPCUE_LOAD8(b, rows - k * stride + x);
      const V8 sum = a + b, dif = a - b;
      if constexpr (kLo <= 0) o0 += h0[k] * sum;
      if constexpr (kLo <= 1 && kHi >= 1) o1 += h1[k] * dif;
      if constexpr (kHi >= 2) o2 += h2[k] * sum;
      if constexpr (kHi >= 3) o3 += h3[k] * dif;
    }
    if constexpr (kLo <= 0) GRASPCUE_STORE8(out[0] + x, o0);
    if constexpr (kLo <= 1 && kHi >= 1) GRASPCUE_STORE8(out[1] + x, o1);
    if constexpr (kHi >= 2) GRASPCUE_STORE8(out[2] + x, o2);
    if constexpr (kHi >= 3) GRASPCUE_STORE8(out[3] + x, o3);
  }
}

// jn[x] (+)= the invariant jet size of the nine maps at x (weights 1 1 | 1 2 1 | 1 3 3 1); the
// rows have spare columns up to a multiple of 8, jn only `width`.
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
  for (; x + 8 <= width; x += 8) {
    V8 v0, v1, v2, v3, v4, v5, v6, v7, v8, acc;
    GRASPCUE_LOAD8(v0, r0 + x);
    GRASPCUE_LOAD8(v1, r1 + x);
    GRASPCUE_LOAD8(v2, r2 + x);
    GRASPCUE_LOAD8(v3, r3 + x);
    GRASPCUE_LOAD8(v4, r4 + x);
    GRASPCUE_LOAD8(v5, r5 + x);
    GRASPCUE_LOAD8(v6, r6 + x);
    GRASPCUE_LOAD8(v7, r7 + x);
    GRASPCUE_LOAD8(v8, r8 + x);
    const V8 v = v0 * v0 + v1 * v1 + v2 * v2 + 2.f * v3 * v3 + v4 * v4 + v5 * v5 + 3.f * v6 * v6 +
                 3.f * v7 * v7 + v8 * v8;
    if (first) {
      acc = v;
    } else {
      GRASPCUE_LOAD8(acc, jn + x);
      acc += v;
    }
    GRASPCUE_STORE8(jn + x, acc);
  }
  for (; x < width; ++x) {
    const float v = r0[x] * r0[x] + r1[x] * r1[x] + r2[x] * r2[x] + 2.f * r3[x] * r3[x] +
                    r4[x] * r4[x] + r5[x] * r5[x] + 3.f * r6[x] * r6[x] + 3.f * r7[x] * r7[x] +
                    r8[x] * r8[x];
    jn[x] = first ? v : jn[x] + v;
  }
}

// dst[18 x] = src[x] for x < width.
void interleave_row(const float* __restrict src, int width, float* __restrict dst) {
  for (int x = 0; x < width; ++x) dst[static_cast<size_t>(x) * 18] = src[x];
}

// The 9 maps of one scale, one output row at a time. The row pass runs over the whole padded
// image first (intermediates t_n, x-order n, for padded rows -r .. height-1+r); then row(y) runs
// the column passes of output row y into nine row buffers. `padded` has `pad` mirrored pixels on
// every side plus kLanes spare columns on the right, so the register blocks may run past the last
// column (those outputs are dropped).
class ScaleFilter {
 public:
  ScaleFilter(const FloatBuffer& padded, size_t padded_width, int pad, int width, int height,
              double sigma)
      : h_(half_kernels(sigma)), width_(width), wide_((width + kLanes - 1) / kLanes * kLanes) {
    const int r = h_.radius;
    const int rows_t = height + 2 * r;
    for (auto& tn : t_) tn.reset(new float[static_cast<size_t>(rows_t) * wide_]);
    for (int i = 0; i < rows_t; ++i) {
      const float* in = &padded[(static_cast<size_t>(i - r + pad)) * padded_width + pad];
      const size_t o = static_cast<size_t>(i) * wide_;
      row_pass(in, width, r, h_.x[0].data(), h_.x[1].data(), h_.x[2].data(), h_.x[3].data(),
               &t_[0][o], &t_[1][o], &t_[2][o], &t_[3][o]);
    }
    buf_.reset(new float[static_cast<size_t>(16) * wide_]);
    for (int n = 0; n < 4; ++n)
      for (int j = 0; j < 4; ++j) out_[n][j] = &buf_[static_cast<size_t>(n * 4 + j) * wide_];
    // filters.h order: L_x L_y | L_xx L_xy L_yy | L_xxx L_xxy L_xyy L_yyy.
    const int order[9][2] = {{1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2},
                             {3, 0}, {2, 1}, {1, 2}, {0, 3}};
    for (int k = 0; k < 9; ++k) maps_[k] = out_[order[k][0]][order[k][1]];
  }

  // Fills maps() for output row y.
  void row(int y) {
    const float* hy[4] = {h_.y[0].data(), h_.y[1].data(), h_.y[2].data(), h_.y[3].data()};
    const int r = h_.radius;
    const size_t row = static_cast<size_t>(y + r) * wide_;
    column_pass<1, 3>(&t_[0][row], wide_, width_, r, hy, out_[0]);
    column_pass<0, 2>(&t_[1][row], wide_, width_, r, hy, out_[1]);
    column_pass<0, 1>(&t_[2][row], wide_, width_, r, hy, out_[2]);
    column_pass<0, 0>(&t_[3][row], wide_, width_, r, hy, out_[3]);
  }
  // The nine row buffers in filters.h order.
  const float* const* maps() const { return maps_; }

 private:
  HalfKernels h_;
  int width_, wide_;
  std::unique_ptr<float[]> t_[4];
  std::unique_ptr<float[]> buf_;
  float* out_[4][4];
  const float* maps_[9];
};

// Both scales into the interleaved basis (each pixel's 18 values written in one pass, so every
// cache line of the 5.5 MB basis is written once), the fine gradient magnitude and the jet size.
void filter_bank(const FloatBuffer& padded, size_t padded_width, int pad, int width, int height,
                 double sigma_fine, double sigma_coarse, FloatBuffer& basis, float* magnitude,
                 float* jet_norm2) {
  ScaleFilter fine(padded, padded_width, pad, width, height, sigma_fine);
  ScaleFilter coarse(padded, padded_width, pad, width, height, sigma_coarse);
  for (int y = 0; y < height; ++y) {
    fine.row(y);
    coarse.row(y);
    {  // fine-scale gradient magnitude, straight from the row buffers
      float* m = magnitude + static_cast<size_t>(y) * width;
      const float* lx = fine.maps()[0];
      const float* ly = fine.maps()[1];
      for (int x = 0; x < width; ++x) m[x] = std::sqrt(lx[x] * lx[x] + ly[x] * ly[x]);
    }
    float* jn = jet_norm2 + static_cast<size_t>(y) * width;
    jet_norm_row(fine.maps(), width, true, jn);
    jet_norm_row(coarse.maps(), width, false, jn);
    // Interleave into the per-pixel layout, one component at a time: a load stream and a store
    // stream per pass keep everything in registers (one pass for all of them spilled). Writing
    // the basis is memory-bound: about a third of the whole bank's time (docs/performance.md).
    float* const dst = &basis[static_cast<size_t>(y) * width * 18];
    for (int k = 0; k < 9; ++k) interleave_row(fine.maps()[k], width, dst + k);
    for (int k = 0; k < 9; ++k) interleave_row(coarse.maps()[k], width, dst + 9 + k);
  }
}

}  // namespace

void ImagePlanes::direction(int index, float* c, float* s) const {
  const float* b = basis(index);
  const float m = magnitude_[index];
  if (m > 0.f) {
    *c = b[0] / m;
    *s = b[1] / m;
  } else {
    *c = 1.f;
    *s = 0.f;
  }
}

bool ImagePlanes::is_salient(int index) const {
  return std::binary_search(salient_.begin(), salient_.end(), index);
}

double ImagePlanes::orientation_deg(int x, int y) const {
  const float* b = basis(x, y);
  return wrap_deg(rad_to_deg(std::atan2(static_cast<double>(b[1]), static_cast<double>(b[0]))));
}

ImagePlanes compute_planes(const ImageF& grey, const VisionOptions& options) {
  if (grey.width <= 0 || grey.height <= 0 || grey.empty()) throw BadInput("vision: empty image");
  if (grey.channels != 1) throw BadInput("vision: expected a single-channel grey image");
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
  p.basis_.resize(n * 18);
  p.magnitude_.resize(n);
  p.jet_norm2_.resize(n);
  filter_bank(padded, pw, pad, w, h, options.sigma_fine_px, options.sigma_coarse_px, p.basis_,
              p.magnitude_.data(), p.jet_norm2_.data());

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
      const float* b = &p.basis_[i * 18];
      const float dc = b[0], dr = -b[1];  // gradient in (column, row) steps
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
    steer_fast(steer_matrix_fast(c, s), p.basis(i), v, 2);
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
  steer_fast(steer_matrix_fast(c, s), planes.basis(index), v, 2);
  if (orientation_deg) *orientation_deg = planes.orientation_deg(x, y);
  const int size = kind == PrimitiveKind::kEdgel ? kEdgelSize : kTexelSize;
  return std::vector<float>(v, v + size);
}

}  // namespace graspcue::vision
