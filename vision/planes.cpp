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

// All 9 maps of one scale into the interleaved basis (offset scale * 9 of each pixel's 18).
// `padded` has `pad` mirrored pixels on every side plus kLanes spare columns on the right, so the
// register blocks may run past the last column (those outputs are dropped).
void filter_scale(const FloatBuffer& padded, size_t padded_width, int pad, int width, int height,
                  double sigma, int scale, FloatBuffer& basis, float* magnitude, float* jet_norm2) {
  const HalfKernels h = half_kernels(sigma);
  const int r = h.radius;
  const int wide = (width + kLanes - 1) / kLanes * kLanes;
  const int rows_t = height + 2 * r;
  // Intermediates t_n (x-order n) for padded rows -r .. height-1+r.
  std::unique_ptr<float[]> t[4];
  for (auto& tn : t) tn.reset(new float[static_cast<size_t>(rows_t) * wide]);
  for (int i = 0; i < rows_t; ++i) {
    const float* in = &padded[(static_cast<size_t>(i - r + pad)) * padded_width + pad];
    const size_t o = static_cast<size_t>(i) * wide;
    row_pass(in, width, r, h.x[0].data(), h.x[1].data(), h.x[2].data(), h.x[3].data(), &t[0][o],
             &t[1][o], &t[2][o], &t[3][o]);
  }
  // Output row buffers per (n, j).
  std::unique_ptr<float[]> buf(new float[static_cast<size_t>(16) * wide]);
  float* out[4][4];
  for (int n = 0; n < 4; ++n)
    for (int j = 0; j < 4; ++j) out[n][j] = &buf[static_cast<size_t>(n * 4 + j) * wide];
  const float* hy[4] = {h.y[0].data(), h.y[1].data(), h.y[2].data(), h.y[3].data()};
  for (int y = 0; y < height; ++y) {
    const size_t row = static_cast<size_t>(y + r) * wide;
    column_pass<1, 3>(&t[0][row], wide, width, r, hy, out[0]);
    column_pass<0, 2>(&t[1][row], wide, width, r, hy, out[1]);
    column_pass<0, 1>(&t[2][row], wide, width, r, hy, out[2]);
    column_pass<0, 0>(&t[3][row], wide, width, r, hy, out[3]);
    if (magnitude) {  // fine-scale gradient magnitude, straight from the row buffers
      float* m = magnitude + static_cast<size_t>(y) * width;
      const float* lx = out[1][0];
      const float* ly = out[0][1];
      for (int x = 0; x < width; ++x) m[x] = std::sqrt(lx[x] * lx[x] + ly[x] * ly[x]);
    }
    {  // the invariant jet size (filters.h order: weights 1 1 | 1 2 1 | 1 3 3 1), summed over
       // scales
      float* __restrict jn = jet_norm2 + static_cast<size_t>(y) * width;
      const float* const* o0 = out[0];
      const float* const* o1 = out[1];
      const float* const* o2 = out[2];
      const float* const* o3 = out[3];
      for (int x = 0; x < width; ++x) {
        const float v = o1[0][x] * o1[0][x] + o0[1][x] * o0[1][x] + o2[0][x] * o2[0][x] +
                        2.f * o1[1][x] * o1[1][x] + o0[2][x] * o0[2][x] + o3[0][x] * o3[0][x] +
                        3.f * o2[1][x] * o2[1][x] + 3.f * o1[2][x] * o1[2][x] + o0[3][x] * o0[3][x];
        jn[x] = scale == 0 ? v : jn[x] + v;
      }
    }
    // Interleave into the per-pixel layout (local restrict pointers: the compiler may otherwise
    // reload the pointer table after every store).
    const float* __restrict b0 = out[1][0];  // L_x
    const float* __restrict b1 = out[0][1];  // L_y
    const float* __restrict b2 = out[2][0];  // L_xx
    const float* __restrict b3 = out[1][1];  // L_xy
    const float* __restrict b4 = out[0][2];  // L_yy
    const float* __restrict b5 = out[3][0];  // L_xxx
    const float* __restrict b6 = out[2][1];  // L_xxy
    const float* __restrict b7 = out[1][2];  // L_xyy
    const float* __restrict b8 = out[0][3];  // L_yyy
    float* __restrict dst = &basis[static_cast<size_t>(y) * width * 18 + scale * 9];
    for (int x = 0; x < width; ++x, dst += 18) {
      dst[0] = b0[x];
      dst[1] = b1[x];
      dst[2] = b2[x];
      dst[3] = b3[x];
      dst[4] = b4[x];
      dst[5] = b5[x];
      dst[6] = b6[x];
      dst[7] = b7[x];
      dst[8] = b8[x];
    }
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
  filter_scale(padded, pw, pad, w, h, options.sigma_fine_px, 0, p.basis_, p.magnitude_.data(),
               p.jet_norm2_.data());
  filter_scale(padded, pw, pad, w, h, options.sigma_coarse_px, 1, p.basis_, nullptr,
               p.jet_norm2_.data());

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
