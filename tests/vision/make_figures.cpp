// Writes the figures of docs/features.md:
//   vision_make_figures OUT_DIR   ->  OUT_DIR/basis_filters.png, OUT_DIR/compound_match.png
// Regenerate with: build/release/tests/vision/vision_make_figures docs/images
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/image.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace gv = graspcue::vision;

namespace {

void save(const cv::Mat& bgr_or_grey, const std::string& path) {
  graspcue::Image8 img(bgr_or_grey.cols, bgr_or_grey.rows, bgr_or_grey.channels());
  cv::Mat rgb;
  if (bgr_or_grey.channels() == 3) {
    cv::cvtColor(bgr_or_grey, rgb, cv::COLOR_BGR2RGB);
  } else {
    rgb = bgr_or_grey;
  }
  for (int r = 0; r < rgb.rows; ++r)
    std::memcpy(&img.data[static_cast<size_t>(r) * rgb.cols * rgb.channels()], rgb.ptr(r),
                static_cast<size_t>(rgb.cols) * rgb.channels());
  graspcue::write_file_atomic(path, graspcue::encode_png(img));
  std::printf("wrote %s\n", path.c_str());
}

// The 18 basis kernels: row 0 fine scale, row 1 coarse, columns L_x L_y L_xx L_xy L_yy L_xxx L_xxy
// L_xyy L_yyy. Drawn as the image pattern each responds to most (the correlation taps, y up),
// mid grey = 0, each tile scaled to its own maximum.
void basis_figure(const std::string& path) {
  const gv::VisionOptions o;
  const int ij[9][2] = {{1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
  const int tile = gv::kernel_radius(o.sigma_coarse_px) * 2 + 1, zoom = 3, gap = 6;
  cv::Mat fig(2 * tile * zoom + 3 * gap, 9 * tile * zoom + 10 * gap, CV_8UC1, cv::Scalar(255));
  const double sig[2] = {o.sigma_fine_px, o.sigma_coarse_px};
  for (int s = 0; s < 2; ++s)
    for (int b = 0; b < 9; ++b) {
      const std::vector<float> kx = gv::kernel_x(ij[b][0], sig[s]),
                               ky = gv::kernel_y(ij[b][1], sig[s]);
      const int r = static_cast<int>(kx.size() / 2), R = tile / 2;
      cv::Mat k(tile, tile, CV_32F, cv::Scalar(0));
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) k.at<float>(R + dy, R + dx) = kx[dx + r] * ky[dy + r];
      double mx;
      cv::minMaxLoc(cv::abs(k), nullptr, &mx);
      cv::Mat k8;
      k.convertTo(k8, CV_8U, 127.0 / mx, 128.0);
      cv::Mat big;
      cv::resize(k8, big, cv::Size(tile * zoom, tile * zoom), 0, 0, cv::INTER_NEAREST);
      big.copyTo(fig(cv::Rect(gap + b * (tile * zoom + gap), gap + s * (tile * zoom + gap),
                              tile * zoom, tile * zoom)));
    }
  save(fig, path);
}

// A compound of order 3 sampled from a scene, drawn where it matches best on the scene turned by
// 30 degrees: the anchor (circle) with its orientation theta_f (arrow), lines to the constituents'
// expected positions x_j and ticks for their expected orientations theta_f + psi_j.
void compound_figure(const std::string& path) {
  const gv::VisionOptions o;
  const int w = 320, h = 240;
  const graspcue::ImageF scene = gv::testing::rendered_like(w, h, 1);
  const gv::ImagePlanes p0 = gv::compute_planes(scene, o);
  gv::Feature f;
  for (uint64_t k = 0;; ++k) {
    graspcue::Rng rng(1, k, graspcue::Purpose::kFeaturePrimitive, 0);
    int sx, sy;
    f = gv::sample_primitive(p0, gv::PrimitiveKind::kTexel, rng, o, &sx, &sy);
    if (std::hypot(sx - w / 2.0, sy - h / 2.0) > 40 || p0.magnitude(sx, sy) < 20) continue;
    const gv::Match anchor = gv::evaluate_at(f, p0, sx, sy, o);
    auto g = gv::expand(f, anchor, p0, rng, o);
    if (g) g = gv::expand(*g, anchor, p0, rng, o);
    if (g && g->parts[1].d_px > 12 && g->parts[2].d_px > 12) {
      f = *g;
      break;
    }
  }
  cv::Mat src(h, w, CV_32F, const_cast<float*>(scene.data.data()));
  cv::Mat rot;
  cv::warpAffine(src, rot,
                 cv::getRotationMatrix2D(cv::Point2f((w - 1) / 2.f, (h - 1) / 2.f), 30, 1.0),
                 src.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  graspcue::ImageF turned(w, h, 1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) turned.at(c, r) = rot.at<float>(r, c);
  const gv::ImagePlanes p1 = gv::compute_planes(turned, o);
  const gv::Match m = gv::evaluate(f, p1, o);
  std::printf("compound strength %.3f at (%g, %g), theta %.1f deg\n", m.strength, m.x, m.y,
              m.orientation_deg);
  cv::Mat grey8, fig;
  rot.convertTo(grey8, CV_8U);
  cv::cvtColor(grey8, fig, cv::COLOR_GRAY2BGR);
  cv::resize(fig, fig, cv::Size(w * 2, h * 2), 0, 0, cv::INTER_LINEAR);
  auto px = [](double x, double y) {
    return cv::Point(static_cast<int>(2 * x + 1), static_cast<int>(2 * y + 1));
  };
  const double t0 = graspcue::deg_to_rad(m.orientation_deg);
  auto tick = [&](double x, double y, double t, double len, const cv::Scalar& colour) {
    cv::arrowedLine(fig, px(x, y), px(x + len * std::cos(t), y - len * std::sin(t)), colour, 2,
                    cv::LINE_AA, 0, 0.3);
  };
  for (size_t j = 1; j < f.parts.size(); ++j) {
    const auto& part = f.parts[j];
    const double a = t0 + graspcue::deg_to_rad(part.phi_deg);
    const double xj = m.x + part.d_px * std::cos(a), yj = m.y - part.d_px * std::sin(a);
    cv::line(fig, px(m.x, m.y), px(xj, yj), cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
    cv::circle(fig, px(xj, yj), 5, cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
    tick(xj, yj, t0 + graspcue::deg_to_rad(part.psi_deg), 10, cv::Scalar(255, 120, 0));
  }
  cv::circle(fig, px(m.x, m.y), 6, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  tick(m.x, m.y, t0, 14, cv::Scalar(0, 0, 255));
  save(fig, path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vision_make_figures OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  basis_figure(dir + "/basis_filters.png");
  compound_figure(dir + "/compound_match.png");
  return 0;
}
