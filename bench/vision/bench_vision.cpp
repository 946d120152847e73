// Vision benchmarks (docs/performance.md, vision section). 320 x 240, the default image size.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace gv = graspcue::vision;

namespace {

const graspcue::ImageF& scene() {
  static const graspcue::ImageF img = gv::testing::rendered_like(320, 240, 1);
  return img;
}
const graspcue::ImageF& other_scene() {
  static const graspcue::ImageF img = gv::testing::photo_like(320, 240, 2);
  return img;
}

// Baseline: the 18 basis maps as 18 separate cv::sepFilter2D calls.
void BM_OpenCvBank18SepFilter2D(benchmark::State& state) {
  cv::setNumThreads(1);
  const gv::VisionOptions o;
  cv::Mat src(240, 320, CV_32F, const_cast<float*>(scene().data.data()));
  const int ij[9][2] = {{1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
  std::vector<cv::Mat> kx, ky;
  for (double s : {o.sigma_fine_px, o.sigma_coarse_px})
    for (const auto& p : ij) {
      kx.push_back(cv::Mat(gv::kernel_x(p[0], s)).clone());
      ky.push_back(cv::Mat(gv::kernel_y(p[1], s)).clone());
    }
  std::vector<cv::Mat> dst(18);
  for (auto _ : state) {
    for (int i = 0; i < 18; ++i) {
      cv::sepFilter2D(src, dst[i], CV_32F, kx[i], ky[i], cv::Point(-1, -1), 0,
                      cv::BORDER_REFLECT_101);
    }
    benchmark::DoNotOptimize(dst[17].data);
  }
}
BENCHMARK(BM_OpenCvBank18SepFilter2D)->Unit(benchmark::kMillisecond);

// The fused bank (shared row filtering) + magnitude + salient pixels + steering of the eval set.
void BM_ComputePlanes(benchmark::State& state) {
  gv::VisionOptions o;
  o.salient_only = state.range(0) == 0;
  for (auto _ : state) {
    gv::ImagePlanes p = gv::compute_planes(scene(), o);
    benchmark::DoNotOptimize(p.eval_count());
  }
  state.SetLabel(o.salient_only ? "salient pixels steered" : "all pixels steered");
}
BENCHMARK(BM_ComputePlanes)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

std::vector<gv::Feature> make_model(const gv::ImagePlanes& p, int count, int order) {
  const gv::VisionOptions o;
  std::vector<gv::Feature> fs;
  for (int i = 0; fs.size() < static_cast<size_t>(count); ++i) {
    graspcue::Rng rng(1, static_cast<uint64_t>(i), graspcue::Purpose::kFeaturePrimitive, 0);
    int sx, sy;
    gv::Feature f = gv::sample_primitive(
        p, i % 4 ? gv::PrimitiveKind::kTexel : gv::PrimitiveKind::kEdgel, rng, o, &sx, &sy);
    const gv::Match m = gv::evaluate_at(f, p, sx, sy, o);
    while (f.order() < order) {
      auto g = gv::expand(f, m, p, rng, o);
      if (!g) break;
      f = *g;
    }
    if (f.order() == order) fs.push_back(f);
  }
  return fs;
}

// state.range(0): threads; range(1): 0 = evaluate_all (blocked), 1 = one evaluate() per feature;
// range(2): feature order; range(3): 0 = features from this image, 1 = from another image.
void BM_EvaluateModel(benchmark::State& state) {
  const gv::VisionOptions o;
  const gv::ImagePlanes planes = gv::compute_planes(scene(), o);
  const gv::ImagePlanes source = gv::compute_planes(other_scene(), o);
  const int order = static_cast<int>(state.range(2));
  const std::vector<gv::Feature> fs = make_model(state.range(3) ? source : planes, 200, order);
  tbb::task_arena arena(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    arena.execute([&] {
      if (state.range(1) == 0) {
        benchmark::DoNotOptimize(gv::evaluate_all(fs, planes, o).data());
      } else {
        for (const auto& f : fs) benchmark::DoNotOptimize(gv::evaluate(f, planes, o).strength);
      }
    });
  }
  state.SetLabel(std::to_string(planes.eval_count()) + " eval px, " +
                 (state.range(3) ? "features from another image" : "features from this image"));
}
BENCHMARK(BM_EvaluateModel)
    ->ArgNames({"threads", "one_per_pass", "order", "foreign"})
    ->Args({1, 0, 1, 0})
    ->Args({2, 0, 1, 0})
    ->Args({1, 1, 1, 0})
    ->Args({1, 0, 3, 0})
    ->Args({2, 0, 3, 0})
    ->Args({2, 0, 3, 1})
    ->Args({2, 0, 1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
