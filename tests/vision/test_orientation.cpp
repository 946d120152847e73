// Orientation conventions and rotation equivariance of theta_l, of the steered vectors and of
// compound features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/angles.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace graspcue::vision {
namespace {

// A smooth straight step: brighter towards the unit normal (cos t, sin t) in image axes (y up).
ImageF step_edge(int w, int h, double theta_deg, double cx, double cy) {
  ImageF img(w, h, 1);
  const double t = deg_to_rad(theta_deg);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double s = (c - cx) * std::cos(t) + (-(r - cy)) * std::sin(t);
      img.at(c, r) = static_cast<float>(100 + 60 * std::tanh(s / 1.5));
    }
  return img;
}

TEST(VisionOrientation, StepEdgeGivesItsNormalInAllQuadrants) {
  VisionOptions o;
  const double angles[] = {0,   5,   30,  44,  60,  89,  90,  100, 135,
                           170, 181, 200, 250, 269, 270, 290, 315, 355};
  for (double a : angles) {
    // An off-grid edge through (40.3, 39.7) so that sampling does not line up with it.
    const ImagePlanes p = compute_planes(step_edge(81, 81, a, 40.3, 39.7), o);
    const double theta = p.orientation_deg(40, 40);
    EXPECT_LT(dist_deg(theta, a), 1.0) << "edge normal " << a << " measured " << theta;
    double theta_resp = -1;
    const std::vector<float> edgel = response_at(p, 40, 40, PrimitiveKind::kEdgel, &theta_resp);
    ASSERT_EQ(edgel.size(), 2u);
    EXPECT_EQ(theta_resp, theta);
    EXPECT_GT(edgel[0], 10.f) << "L_u is the gradient magnitude";
    EXPECT_NEAR(edgel[1], 0.f, 1e-4f * edgel[0]) << "L_v vanishes by construction";
  }
}

TEST(VisionOrientation, BrighterToTheRightIsZeroAndBrighterUpIsNinety) {
  VisionOptions o;
  ImageF right(41, 41, 1), up(41, 41, 1);
  for (int r = 0; r < 41; ++r)
    for (int c = 0; c < 41; ++c) {
      right.at(c, r) = c < 20 ? 50.f : 200.f;
      up.at(c, r) = r < 20 ? 200.f : 50.f;  // row 0 is the top
    }
  EXPECT_NEAR(compute_planes(right, o).orientation_deg(20, 20), 0.0, 1e-6);
  EXPECT_NEAR(compute_planes(up, o).orientation_deg(20, 20), 90.0, 1e-6);
}

// Rotates `img` by alpha degrees counterclockwise on screen (image angles, y up) about its centre.
ImageF rotate(const ImageF& img, double alpha_deg, cv::Mat* forward) {
  cv::Mat src(img.height, img.width, CV_32F, const_cast<float*>(img.data.data()));
  const cv::Point2f centre((img.width - 1) / 2.f, (img.height - 1) / 2.f);
  *forward = cv::getRotationMatrix2D(centre, alpha_deg, 1.0);  // source -> destination pixels
  cv::Mat dst;
  cv::warpAffine(src, dst, *forward, src.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  ImageF out(img.width, img.height, 1);
  for (int r = 0; r < img.height; ++r)
    for (int c = 0; c < img.width; ++c) out.at(c, r) = dst.at<float>(r, c);
  return out;
}

// The basis at a non-integer position, interpolated bilinearly (the responses are smooth at
// sigma >= 2 px), steered to its own orientation.
void steered_at(const ImagePlanes& p, double x, double y, float out[18], double* theta_deg) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  float b[18];
  for (int k = 0; k < 18; ++k) {
    b[k] = static_cast<float>(
        (1 - fy) * ((1 - fx) * p.basis(x0, y0)[k] + fx * p.basis(x0 + 1, y0)[k]) +
        fy * ((1 - fx) * p.basis(x0, y0 + 1)[k] + fx * p.basis(x0 + 1, y0 + 1)[k]));
  }
  const double m = std::hypot(b[0], b[1]);
  steer(steer_matrix(b[0] / m, b[1] / m), b, out, 2);
  *theta_deg = wrap_deg(rad_to_deg(std::atan2(b[1], b[0])));
}

double cosine(const float* a, const float* b, int n) {
  double d = 0, na = 0, nb = 0;
  for (int i = 0; i < n; ++i) d += a[i] * b[i], na += a[i] * a[i], nb += b[i] * b[i];
  return d / std::sqrt(na * nb);
}

struct Equivariance {
  int tested = 0;
  int good = 0;  // orientation within 3 degrees and texel cosine > 0.9
  double median_err_deg = 0;
  double worst_err_deg = 0;
};

// At every strong salient pixel of the rotated image inside a central disk, compares the rotated
// image's theta and texel vector with the original's at the corresponding position.
Equivariance check_rotation(const ImageF& img, double alpha_deg) {
  VisionOptions o;
  // The synthetic image has low contrast; the pixels tested are those 4x above a floor of 2 grey
  // levels (the default floor of 8 is tuned to rendered scenes).
  o.salient_floor = 2.0;
  cv::Mat fwd;
  const ImageF rot = rotate(img, alpha_deg, &fwd);
  const ImagePlanes p0 = compute_planes(img, o), p1 = compute_planes(rot, o);
  cv::Mat inv;
  cv::invertAffineTransform(fwd, inv);
  const double cx = (img.width - 1) / 2.0, cy = (img.height - 1) / 2.0;
  const double radius = std::min(img.width, img.height) / 2.0 - 20;
  Equivariance e;
  std::vector<double> errs;
  for (int idx : p1.salient()) {
    const int x = idx % p1.width(), y = idx / p1.width();
    if (std::hypot(x - cx, y - cy) > radius || p1.magnitude(x, y) < 4 * o.salient_floor) continue;
    const double sx = inv.at<double>(0, 0) * x + inv.at<double>(0, 1) * y + inv.at<double>(0, 2);
    const double sy = inv.at<double>(1, 0) * x + inv.at<double>(1, 1) * y + inv.at<double>(1, 2);
    float v0[18], v1[18];
    double t0, t1;
    steered_at(p0, sx, sy, v0, &t0);
    steered_at(p1, x, y, v1, &t1);
    const double err = dist_deg(t1, t0 + alpha_deg);
    errs.push_back(err);
    ++e.tested;
    if (err < 3.0 && cosine(v0, v1, 18) > 0.9) ++e.good;
  }
  std::sort(errs.begin(), errs.end());
  if (!errs.empty()) {
    e.median_err_deg = errs[errs.size() / 2];
    e.worst_err_deg = errs.back();
  }
  return e;
}

TEST(VisionOrientation, RotationEquivarianceOnPhotographLikeImage) {
  const ImageF img = testing::photo_like(161, 161, 3);
  for (double alpha : {30.0, 90.0, 145.0, 250.0}) {
    const Equivariance e = check_rotation(img, alpha);
    ASSERT_GT(e.tested, 200) << alpha;
    EXPECT_EQ(e.good, e.tested) << "alpha " << alpha << ": " << e.good << " of " << e.tested;
    EXPECT_LT(e.median_err_deg, 1.0) << alpha;
  }
}

TEST(VisionOrientation, RotationEquivarianceOnRenderedLikeScene) {
  const ImageF img = testing::rendered_like(161, 161, 4);
  for (double alpha : {30.0, 90.0, 145.0, 250.0}) {
    const Equivariance e = check_rotation(img, alpha);
    ASSERT_GT(e.tested, 100) << alpha;
    EXPECT_EQ(e.good, e.tested) << "alpha " << alpha << ": " << e.good << " of " << e.tested;
    EXPECT_LT(e.median_err_deg, 1.0) << alpha;
  }
}

// A compound sampled near the centre keeps its strength, and turns by alpha, when the image turns.
void check_compound_rotation(const ImageF& img, uint64_t seed) {
  VisionOptions o;
  const ImagePlanes p0 = compute_planes(img, o);
  const double cx = (img.width - 1) / 2.0, cy = (img.height - 1) / 2.0;
  int tested = 0;
  for (uint64_t k = 0; tested < 6 && k < 2000; ++k) {
    Rng rng(seed, k, Purpose::kTest, 3);
    int sx, sy;
    Feature f = sample_primitive(p0, PrimitiveKind::kTexel, rng, o, &sx, &sy);
    if (std::hypot(sx - cx, sy - cy) > 20 || p0.magnitude(sx, sy) < 4 * o.salient_floor) continue;
    Match anchor = evaluate_at(f, p0, sx, sy, o);
    std::optional<Feature> g = expand(f, anchor, p0, rng, o);
    if (!g) continue;
    g = expand(*g, anchor, p0, rng, o);
    if (!g) continue;
    ASSERT_EQ(g->order(), 3);
    const Match m0 = evaluate_at(*g, p0, sx, sy, o);
    EXPECT_GT(m0.strength, 0.999);
    ++tested;
    for (double alpha : {40.0, 90.0, 200.0}) {
      cv::Mat fwd;
      const ImagePlanes p1 = compute_planes(rotate(img, alpha, &fwd), o);
      const Match m1 = evaluate(*g, p1, o);
      const double ex =
          fwd.at<double>(0, 0) * sx + fwd.at<double>(0, 1) * sy + fwd.at<double>(0, 2);
      const double ey =
          fwd.at<double>(1, 0) * sx + fwd.at<double>(1, 1) * sy + fwd.at<double>(1, 2);
      // At a salient pixel next to the rotated source the compound is found as strongly, turned
      // by alpha; the best match over the image is at least as strong (a compound on a straight
      // edge also matches further along it).
      Match at_source;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = static_cast<int>(std::lround(ex)) + dx,
                    y = static_cast<int>(std::lround(ey)) + dy;
          if (!p1.is_salient(y * p1.width() + x)) continue;
          const Match m = evaluate_at(*g, p1, x, y, o);
          if (m.strength > at_source.strength) at_source = m;
        }
      EXPECT_GT(at_source.strength, 0.9)
          << "alpha " << alpha << " compound from " << sx << "," << sy;
      // Its orientation is the original's at the corresponding point, turned by alpha.
      cv::Mat inv;
      cv::invertAffineTransform(fwd, inv);
      const double bx = inv.at<double>(0, 0) * at_source.x + inv.at<double>(0, 1) * at_source.y +
                        inv.at<double>(0, 2);
      const double by = inv.at<double>(1, 0) * at_source.x + inv.at<double>(1, 1) * at_source.y +
                        inv.at<double>(1, 2);
      float v[18];
      double theta_src;
      steered_at(p0, bx, by, v, &theta_src);
      EXPECT_LT(dist_deg(at_source.orientation_deg, theta_src + alpha), 3.0) << "alpha " << alpha;
      EXPECT_GE(m1.strength, at_source.strength - 1e-6) << "alpha " << alpha;
    }
  }
  EXPECT_EQ(tested, 6);
}

TEST(VisionOrientation, CompoundStrengthSurvivesRotationPhotographLike) {
  check_compound_rotation(testing::photo_like(161, 161, 8), 11);
}

TEST(VisionOrientation, CompoundStrengthSurvivesRotationRenderedLike) {
  check_compound_rotation(testing::rendered_like(161, 161, 9), 12);
}

}  // namespace
}  // namespace graspcue::vision
