#pragma once
// Gaussian-derivative kernels and exact steering (docs/features.md). Plain math, no images:
// shared by the filter bank, the feature code, the tests and the figures.
//
// Basis order inside one scale (9 numbers): L_x, L_y, L_xx, L_xy, L_yy, L_xxx, L_xxy, L_xyy, L_yyy,
// i.e. for each order n = 1..3 the partials L_{x^(n-i) y^i}, i = 0..n, with x along columns and
// y UP (towards row 0). Steered order inside one scale: L_u, L_v, L_uu, L_uv, L_vv, L_uuu, L_uuv,
// L_uvv, L_vvv (for each n, L_{u^(n-k) v^k}, k = 0..n), u = (cos t, sin t), v = (-sin t, cos t).
#include <array>
#include <vector>

namespace graspcue::vision {

constexpr int kBasisPerScale = 9;
constexpr int kBasisSize = 18;  // two scales
constexpr int kEdgelSize = 2;
constexpr int kTexelSize = 18;

// Offset of order n (1..3) inside one scale's 9 numbers: 0, 2, 5.
constexpr int order_offset(int n) { return n == 1 ? 0 : (n == 2 ? 2 : 5); }

// Radius of the kernels of scale sigma: ceil(4 sigma).
int kernel_radius(double sigma);

// g_n(x) of docs/features.md (n = 0..3): g = exp(-x^2/2s^2)/(sqrt(2 pi) s), g1 = -(x/s^2) g, ...
double gaussian_derivative(int n, double x, double sigma);

// 1D taps k = -R..R (index k + R) for CORRELATION along columns (x) and along rows (image y up):
// applying kx(i) along a row and ky(j) down a column and multiplying gives the scale-normalised
// sigma^(i+j) L_{x^i y^j}. Along x the taps are (-1)^n g_n(k) sigma^n (correlation flips the odd
// kernels); along rows they are g_n(k) sigma^n (rows run downwards, y = -row, which flips again).
std::vector<float> kernel_x(int n, double sigma);
std::vector<float> kernel_y(int n, double sigma);

// Steering coefficients for angle t (given as cos t, sin t): for each order n, an (n+1) x (n+1)
// matrix M_n with L_{u^(n-k) v^k} = sum_i M_n[k][i] L_{x^(n-i) y^i}, from the binomial expansion of
// (c dx + s dy)^(n-k) (-s dx + c dy)^k. Stored densely: 4 + 9 + 16 = 29 numbers.
struct SteerMatrix {
  std::array<float, 29> m{};
  // Coefficient for order n (1..3), output k, input i.
  float at(int n, int k, int i) const { return m[offset(n) + k * (n + 1) + i]; }
  static constexpr int offset(int n) { return n == 1 ? 0 : (n == 2 ? 4 : 13); }
};
SteerMatrix steer_matrix(double cos_t, double sin_t);

// Steers `scales` consecutive 9-blocks of basis responses (in) to the matrix's angle (out).
void steer(const SteerMatrix& m, const float* in, float* out, int scales);

}  // namespace graspcue::vision

namespace graspcue::vision {
// The same coefficients written out in closed form (float), for the per-pixel hot paths; a unit
// test checks them against steer_matrix().
inline SteerMatrix steer_matrix_fast(float c, float s) {
  SteerMatrix r;
  float* m = r.m.data();
  const float cc = c * c, ss = s * s, cs = c * s;
  // order 1: L_u, L_v
  m[0] = c, m[1] = s, m[2] = -s, m[3] = c;
  // order 2: L_uu, L_uv, L_vv from L_xx, L_xy, L_yy
  m[4] = cc, m[5] = 2 * cs, m[6] = ss;
  m[7] = -cs, m[8] = cc - ss, m[9] = cs;
  m[10] = ss, m[11] = -2 * cs, m[12] = cc;
  // order 3: L_uuu, L_uuv, L_uvv, L_vvv from L_xxx, L_xxy, L_xyy, L_yyy
  m[13] = cc * c, m[14] = 3 * cc * s, m[15] = 3 * c * ss, m[16] = ss * s;
  m[17] = -cc * s, m[18] = cc * c - 2 * c * ss, m[19] = 2 * cc * s - ss * s, m[20] = ss * c;
  m[21] = c * ss, m[22] = ss * s - 2 * cc * s, m[23] = cc * c - 2 * c * ss, m[24] = cc * s;
  m[25] = -ss * s, m[26] = 3 * ss * c, m[27] = -3 * s * cc, m[28] = cc * c;
  return r;
}

// steer() unrolled for one or two scales.
inline void steer_fast(const SteerMatrix& sm, const float* in, float* out, int scales) {
  const float* m = sm.m.data();
  for (int sc = 0; sc < scales; ++sc) {
    const float* b = in + sc * 9;
    float* o = out + sc * 9;
    o[0] = m[0] * b[0] + m[1] * b[1];
    o[1] = m[2] * b[0] + m[3] * b[1];
    o[2] = m[4] * b[2] + m[5] * b[3] + m[6] * b[4];
    o[3] = m[7] * b[2] + m[8] * b[3] + m[9] * b[4];
    o[4] = m[10] * b[2] + m[11] * b[3] + m[12] * b[4];
    o[5] = m[13] * b[5] + m[14] * b[6] + m[15] * b[7] + m[16] * b[8];
    o[6] = m[17] * b[5] + m[18] * b[6] + m[19] * b[7] + m[20] * b[8];
    o[7] = m[21] * b[5] + m[22] * b[6] + m[23] * b[7] + m[24] * b[8];
    o[8] = m[25] * b[5] + m[26] * b[6] + m[27] * b[7] + m[28] * b[8];
  }
}
}  // namespace graspcue::vision
