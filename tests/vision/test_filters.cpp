// Filter bank and steering: sign conventions, agreement with OpenCV's separable filter, exact
// steering against directly rotated kernels.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rng.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace graspcue::vision {
namespace {

// Image from a function of (x, y) with x = column, y = -row (image y up), both measured from the
// centre pixel so that polynomials stay small in float.
template <class F>
ImageF make_image(int w, int h, F f) {
  ImageF img(w, h, 1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      img.at(c, r) = static_cast<float>(f(c - w / 2, -static_cast<double>(r - h / 2)));
  return img;
}

// Unnormalised partial L_{x^i y^j} at the centre: the bank stores sigma^(i+j) L.
double partial(const ImagePlanes& p, int scale, int index, int order, double sigma) {
  const int c = p.width() / 2, r = p.height() / 2;
  return p.basis(c, r)[scale * 9 + index] / std::pow(sigma, order);
}

TEST(VisionFilters, SignConventionsOfThePartials) {
  VisionOptions o;
  const double sig[2] = {o.sigma_fine_px, o.sigma_coarse_px};
  // The truncated kernels (radius 4 sigma) miss the Gaussian's tails: a first moment is off by
  // ~1e-3, a second-order one by ~1%, a third-order one by ~5% (tail integrals of x^2k g).
  {
    ImagePlanes p = compute_planes(make_image(80, 80, [](double x, double) { return x; }), o);
    for (int s = 0; s < 2; ++s) {
      EXPECT_NEAR(partial(p, s, 0, 1, sig[s]), 1.0, 3e-3) << "I = x gives L_x = +1";
      EXPECT_NEAR(partial(p, s, 1, 1, sig[s]), 0.0, 1e-4);
    }
  }
  {
    // I = row index, i.e. I = -y: L_y = -1.
    ImagePlanes p = compute_planes(make_image(80, 80, [](double, double y) { return -y; }), o);
    for (int s = 0; s < 2; ++s) {
      EXPECT_NEAR(partial(p, s, 1, 1, sig[s]), -1.0, 3e-3) << "I = row gives L_y = -1";
      EXPECT_NEAR(partial(p, s, 0, 1, sig[s]), 0.0, 1e-4);
    }
  }
  {
    ImagePlanes p =
        compute_planes(make_image(80, 80, [](double x, double y) { return x * x / 2 + x * y; }), o);
    for (int s = 0; s < 2; ++s) {
      EXPECT_NEAR(partial(p, s, 2, 2, sig[s]), 1.0, 2e-2) << "L_xx";
      EXPECT_NEAR(partial(p, s, 3, 2, sig[s]), 1.0, 5e-3) << "L_xy";
      EXPECT_NEAR(partial(p, s, 4, 2, sig[s]), 0.0, 1e-3) << "L_yy";
    }
  }
  {
    ImagePlanes p = compute_planes(
        make_image(
            80, 80,
            [](double x, double y) { return (x * x * x + 2 * y * y * y) / 6 + x * x * y / 2; }),
        o);
    for (int s = 0; s < 2; ++s) {
      EXPECT_NEAR(partial(p, s, 5, 3, sig[s]), 1.0, 8e-2) << "L_xxx";
      EXPECT_NEAR(partial(p, s, 6, 3, sig[s]), 1.0, 3e-2) << "L_xxy";
      EXPECT_NEAR(partial(p, s, 8, 3, sig[s]), 2.0, 16e-2) << "L_yyy";
      EXPECT_NEAR(partial(p, s, 7, 3, sig[s]), 0.0, 1e-2) << "L_xyy";
    }
  }
}

TEST(VisionFilters, FusedBankEqualsOpenCvSeparableFilters) {
  VisionOptions o;
  const ImageF img = testing::photo_like(97, 71, 5);
  const ImagePlanes p = compute_planes(img, o);
  cv::Mat src(img.height, img.width, CV_32F, const_cast<float*>(img.data.data()));
  const double sig[2] = {o.sigma_fine_px, o.sigma_coarse_px};
  const int ij[9][2] = {{1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
  for (int s = 0; s < 2; ++s) {
    for (int b = 0; b < 9; ++b) {
      const std::vector<float> kx = kernel_x(ij[b][0], sig[s]), ky = kernel_y(ij[b][1], sig[s]);
      cv::Mat dst;
      cv::sepFilter2D(src, dst, CV_32F, cv::Mat(kx).clone(), cv::Mat(ky).clone(), cv::Point(-1, -1),
                      0, cv::BORDER_REFLECT_101);
      double maxabs = 0;
      cv::minMaxLoc(cv::abs(dst), nullptr, &maxabs);
      for (int r = 0; r < img.height; ++r)
        for (int c = 0; c < img.width; ++c)
          ASSERT_NEAR(p.basis(c, r)[s * 9 + b], dst.at<float>(r, c), 1e-4 * maxabs)
              << "scale " << s << " basis " << b << " at " << c << "," << r;
    }
  }
}

TEST(VisionFilters, ClosedFormSteeringEqualsBinomialExpansion) {
  Rng rng(1, 0, Purpose::kTest, 10);
  for (int t = 0; t < 50; ++t) {
    const double a = rng.uniform(0, 2 * M_PI);
    const SteerMatrix ref = steer_matrix(std::cos(a), std::sin(a));
    const SteerMatrix fast =
        steer_matrix_fast(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)));
    for (int i = 0; i < 29; ++i) EXPECT_NEAR(fast.m[i], ref.m[i], 1e-6) << i;
  }
  // Angle 0 is the identity; angle 90 degrees maps (L_x, L_y) to (L_y, -L_x).
  const SteerMatrix id = steer_matrix(1, 0);
  for (int n = 1; n <= 3; ++n)
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i <= n; ++i) EXPECT_EQ(id.at(n, k, i), k == i ? 1.f : 0.f);
  const SteerMatrix q = steer_matrix(0, 1);
  EXPECT_EQ(q.at(1, 0, 1), 1.f);
  EXPECT_EQ(q.at(1, 1, 0), -1.f);
}

// Response of sigma^n d^(n-k)/du^(n-k) d^k/dv^k G, sampled directly on the rotated axes, at (c, r).
double rotated_kernel_response(const ImageF& img, int c, int r, double sigma, int n, int k,
                               double t) {
  const int rad = kernel_radius(sigma);
  const double ct = std::cos(t), st = std::sin(t);
  double acc = 0;
  for (int dr = -rad; dr <= rad; ++dr)
    for (int dc = -rad; dc <= rad; ++dc) {
      // Convolution: kernel at p - q, in image axes (x right, y up): (-dc, +dr).
      const double x = -dc, y = dr;
      const double u = x * ct + y * st, v = -x * st + y * ct;
      acc += img.at(c + dc, r + dr) * gaussian_derivative(n - k, u, sigma) *
             gaussian_derivative(k, v, sigma);
    }
  return acc * std::pow(sigma, n);
}

TEST(VisionFilters, SteeredResponseEqualsDirectlyRotatedKernel) {
  VisionOptions o;
  const ImageF img = testing::photo_like(96, 96, 7);
  const ImagePlanes p = compute_planes(img, o);
  const double sig[2] = {o.sigma_fine_px, o.sigma_coarse_px};
  const double angles_deg[] = {17, 90, 133, 200, 301};
  const int pixels[][2] = {{30, 40}, {48, 48}, {61, 33}, {40, 70}};
  for (double a : angles_deg) {
    const double t = a * M_PI / 180;
    const SteerMatrix m = steer_matrix(std::cos(t), std::sin(t));
    for (const auto& px : pixels) {
      float steered[18];
      steer(m, p.basis(px[0], px[1]).v, steered, 2);
      for (int s = 0; s < 2; ++s) {
        for (int n = 1; n <= 3; ++n) {
          double direct[4], norm2 = 0;
          for (int k = 0; k <= n; ++k) {
            direct[k] = rotated_kernel_response(img, px[0], px[1], sig[s], n, k, t);
            norm2 += direct[k] * direct[k];
          }
          for (int k = 0; k <= n; ++k) {
            EXPECT_NEAR(steered[s * 9 + order_offset(n) + k], direct[k], 1e-3 * std::sqrt(norm2))
                << "angle " << a << " scale " << s << " order " << n << " k " << k;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace graspcue::vision
