// Render throughput against the raw-Embree limit (docs/performance.md, render section).
//   bench_render --benchmark_filter=. --benchmark_min_time=1
// Counters: Mrays/s over the wall clock of one image (the full renderer counts every logical ray:
// primary, shadow, bounce, including those it answers without Embree: analytic table plane and
// rays that miss the object's bounding box).
#include <benchmark/benchmark.h>

#include <string>

#include "core/image.h"
#include "core/object.h"
#include "render/renderer.h"

namespace {
using graspcue::make_builtin_object;
using graspcue::render::Renderer;
using graspcue::render::RenderOptions;
using graspcue::render::SceneDesc;

SceneDesc box_scene() { return {make_builtin_object("box"), {0.01, -0.005, 25.0}}; }

RenderOptions options(int threads, int spp = 16) {
  RenderOptions o;
  o.threads = threads;
  o.spp = spp;
  return o;
}

// The full renderer: path tracing + sensor model, 320 x 240, 16 spp.
void BM_Render(benchmark::State& state) {
  const Renderer r(options(static_cast<int>(state.range(0))));
  const SceneDesc scene = box_scene();
  uint64_t rays = 0, trial = 0;
  for (auto _ : state) {
    const auto out = r.render(scene, 1, trial++);
    rays += out.rays;
    benchmark::DoNotOptimize(out.rgb.data.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The empty table (rendered once per scene for segmentation by differencing): after the first
// trial of a seed only the sensor model runs.
void BM_RenderEmptyTable(benchmark::State& state) {
  const Renderer r(options(static_cast<int>(state.range(0))));
  uint64_t rays = 0, trial = 0;
  for (auto _ : state) {
    const auto out = r.render({nullptr, {}}, 1, trial++);
    rays += out.rays;
    benchmark::DoNotOptimize(out.rgb.data.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderEmptyTable)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Path tracing only (no sensor model, no cache), one thread; arg 1 = empty table.
void trace_loop(benchmark::State& state, const SceneDesc& scene) {
  const Renderer r(options(1));
  uint64_t rays = 0, seed = 1;
  for (auto _ : state) {
    const auto out = r.render_linear(scene, seed++);
    rays += out.rays;
    benchmark::DoNotOptimize(out.rgb.data.data());
  }
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

void BM_RenderLinear(benchmark::State& state) {
  trace_loop(state, state.range(0) ? SceneDesc{} : box_scene());
}
BENCHMARK(BM_RenderLinear)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Path tracing only, one thread, of a scene with three objects (datasets with
// scene.objects_per_scene = 3): the box as above, a triangle and a cylinder beside it.
void BM_RenderLinearThreeObjects(benchmark::State& state) {
  SceneDesc scene = box_scene();
  scene.further_objects.push_back({make_builtin_object("triangle"), {-0.09, 0.05, 70.0}});
  scene.further_objects.push_back({make_builtin_object("cylinder"), {0.09, 0.06, 0.0}});
  trace_loop(state, scene);
}
BENCHMARK(BM_RenderLinearThreeObjects)->Unit(benchmark::kMillisecond)->UseRealTime();

// The pixel-centre labels alone (a dataset's full mask of one instance), one thread.
void BM_RenderLabels(benchmark::State& state) {
  RenderOptions o = options(1);
  const Renderer r(o);
  const SceneDesc scene = box_scene();
  for (auto _ : state) {
    const auto out = r.render_labels(scene);
    benchmark::DoNotOptimize(out.mask.data.data());
  }
}
BENCHMARK(BM_RenderLabels)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same mask from the window around the box's projected vertices (Renderer::render_mask).
void BM_RenderMask(benchmark::State& state) {
  const Renderer r(options(1));
  const SceneDesc scene = box_scene();
  for (auto _ : state) {
    const auto mask = r.render_mask(scene);
    benchmark::DoNotOptimize(mask.data.data());
  }
}
BENCHMARK(BM_RenderMask)->Unit(benchmark::kMillisecond)->UseRealTime();

// PNG encoding (graspcue::encode_png) of what a dataset writes per image: the 320 x 240 camera
// image with sensor noise (arg 0) and the box's 8-bit mask (arg 1).
void BM_EncodePng(benchmark::State& state) {
  const Renderer r(options(1));
  const auto out = r.render(box_scene(), 1, 0);
  const graspcue::Image8& img = state.range(0) == 0 ? out.rgb : out.mask;
  size_t bytes = 0;
  for (auto _ : state) {
    const std::string png = graspcue::encode_png(img);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodePng)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Sensor model alone on a 320 x 240 linear image, one thread.
void BM_Sensor(benchmark::State& state) {
  graspcue::ImageF lin(320, 240, 3, 0.2f);
  RenderOptions o = options(1);
  uint64_t trial = 0;
  for (auto _ : state) {
    auto img = graspcue::render::apply_sensor(lin, o, 1, trial++);
    benchmark::DoNotOptimize(img.data.data());
  }
}
BENCHMARK(BM_Sensor)->Unit(benchmark::kMillisecond)->UseRealTime();

// Renderer construction (table texture cache); done once per experiment.
void BM_RendererConstruction(benchmark::State& state) {
  for (auto _ : state) {
    Renderer r(options(1));
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_RendererConstruction)->Unit(benchmark::kMillisecond)->UseRealTime();

// The limit: the same scene entirely in Embree, primary + shadow + one bounce per sample, no
// shading, one thread; arg 0 = rtcIntersect1/rtcOccluded1, 1 = 4 x 4 packets (rtcIntersect16).
void BM_RawEmbree(benchmark::State& state) {
  const RenderOptions o = options(1);
  const SceneDesc scene = box_scene();
  uint64_t rays = 0, seed = 1;
  double seconds = 0;
  for (auto _ : state) {
    const auto res = graspcue::render::trace_raw_embree(scene, o, seed++, state.range(0) != 0);
    rays += res.rays;
    seconds += res.seconds;
    benchmark::DoNotOptimize(res.checksum);
  }
  state.counters["rays/s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["trace_only_rays/s"] = static_cast<double>(rays) / seconds;
}
BENCHMARK(BM_RawEmbree)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
