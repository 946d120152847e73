#include "vision/filters.h"

#include <cmath>

namespace graspcue::vision {

int kernel_radius(double sigma) { return static_cast<int>(std::ceil(4.0 * sigma)); }

double gaussian_derivative(int n, double x, double sigma) {
  const double s2 = sigma * sigma;
  const double g =
      std::exp(-x * x / (2.0 * s2)) / (std::sqrt(2.0 * 3.14159265358979323846) * sigma);
  switch (n) {
    case 0:
      return g;
    case 1:
      return -(x / s2) * g;
    case 2:
      return ((x * x - s2) / (s2 * s2)) * g;
    default:
      return ((3.0 * s2 * x - x * x * x) / (s2 * s2 * s2)) * g;
  }
}

namespace {
std::vector<float> taps(int n, double sigma, bool flip) {
  const int r = kernel_radius(sigma);
  std::vector<float> k(2 * r + 1);
  const double norm = std::pow(sigma, n) * ((flip && (n % 2 == 1)) ? -1.0 : 1.0);
  for (int i = -r; i <= r; ++i)
    k[i + r] = static_cast<float>(norm * gaussian_derivative(n, i, sigma));
  return k;
}
}  // namespace

std::vector<float> kernel_x(int n, double sigma) { return taps(n, sigma, true); }
std::vector<float> kernel_y(int n, double sigma) { return taps(n, sigma, false); }

SteerMatrix steer_matrix(double c, double s) {
  SteerMatrix out;
  for (int n = 1; n <= 3; ++n) {
    for (int k = 0; k <= n; ++k) {
      // Polynomial in (dx, dy) indexed by the power of dy.
      double poly[4] = {1, 0, 0, 0};
      int deg = 0;
      auto multiply = [&](double a, double b) {  // by (a dx + b dy)
        for (int i = deg + 1; i >= 0; --i) poly[i] = a * poly[i] + (i > 0 ? b * poly[i - 1] : 0.0);
        ++deg;
      };
      for (int j = 0; j < n - k; ++j) multiply(c, s);
      for (int j = 0; j < k; ++j) multiply(-s, c);
      for (int i = 0; i <= n; ++i) {
        out.m[SteerMatrix::offset(n) + k * (n + 1) + i] = static_cast<float>(poly[i]);
      }
    }
  }
  return out;
}

void steer(const SteerMatrix& m, const float* in, float* out, int scales) {
  for (int sc = 0; sc < scales; ++sc) {
    const float* b = in + sc * kBasisPerScale;
    float* o = out + sc * kBasisPerScale;
    for (int n = 1; n <= 3; ++n) {
      const float* bn = b + order_offset(n);
      const float* mn = &m.m[SteerMatrix::offset(n)];
      for (int k = 0; k <= n; ++k) {
        float acc = 0.f;
        for (int i = 0; i <= n; ++i) acc += mn[k * (n + 1) + i] * bn[i];
        o[order_offset(n) + k] = acc;
      }
    }
  }
}

}  // namespace graspcue::vision
