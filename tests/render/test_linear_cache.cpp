// The render cache (render/linear_cache.h): a cached image is the exact bytes of an uncached
// render, for the scene and the empty table, with any sensor noise; every input the path tracer
// sees changes the key, the sensor model and the thread count do not; a damaged entry is a miss
// that is rewritten; a folder that cannot be written is bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "core/errors.h"
#include "core/object.h"
#include "render/linear_cache.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"
#include "tests/support/run_binary.h"

namespace graspcue::render {
namespace {

namespace fs = std::filesystem;

RenderOptions small() {
  RenderOptions o = testing::fast_options(2);
  o.width = 64;
  o.height = 48;
  o.view_width_m = 0.16;
  return o;
}

struct TempDir : graspcue::testing::TempDir {
  TempDir() : graspcue::testing::TempDir("graspcue_linear_cache_") {}
};

void expect_same(const RenderOutput& a, const RenderOutput& b) {
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_EQ(a.depth_mm.data, b.depth_mm.data);
  EXPECT_EQ(a.mask.data, b.mask.data);
  EXPECT_EQ(a.hit_id.data, b.hit_id.data);
  EXPECT_EQ(a.rays, b.rays);
}

TEST(LinearCache, ACachedRenderIsTheUncachedBytesForSceneAndEmptyTable) {
  TempDir dir;
  const SceneDesc scene{make_builtin_object("box"), {0.01, -0.005, 33.0}};
  const Renderer plain(small());
  auto cache = std::make_shared<const LinearCache>(dir.path, "test-build");
  {
    const Renderer first(small(), cache);  // fills the cache
    expect_same(first.render(scene, 9, 4), plain.render(scene, 9, 4));
    expect_same(first.render({nullptr, scene.pose}, 9, 4, kEmptyTableExposure),
                plain.render({nullptr, scene.pose}, 9, 4, kEmptyTableExposure));
  }
  EXPECT_EQ(cache->stats().misses, 2u);
  EXPECT_EQ(cache->stats().hits, 0u);
  // A new renderer (a new run) reads both back, for another trial's sensor noise too.
  const Renderer second(small(), cache);
  expect_same(second.render(scene, 9, 5), plain.render(scene, 9, 5));
  expect_same(second.render({nullptr, scene.pose}, 9, 5, kEmptyTableExposure),
              plain.render({nullptr, scene.pose}, 9, 5, kEmptyTableExposure));
  EXPECT_EQ(cache->stats().hits, 2u);
}

TEST(LinearCache, TheSensorModelAndThreadsShareAnEntryThePathTracerInputsDoNot) {
  TempDir dir;
  auto cache = std::make_shared<const LinearCache>(dir.path, "test-build");
  const SceneDesc scene{make_builtin_object("triangle"), {0.0, 0.01, 12.0}};
  const Renderer base(small(), cache);
  base.render(scene, 3, 0);
  ASSERT_EQ(cache->stats().misses, 1u);

  // Sensor noise, blur, photon gain and threads: the same entry, and still the uncached bytes.
  RenderOptions sensor = small();
  sensor.noise = 16;
  sensor.blur_sigma_px = 1.0;
  sensor.photon_gain = 500;
  sensor.threads = 1;
  expect_same(Renderer(sensor, cache).render(scene, 3, 0), Renderer(sensor).render(scene, 3, 0));
  EXPECT_EQ(cache->stats().hits, 1u);
  EXPECT_EQ(cache->stats().misses, 1u);

  // Every one of these changes what is traced, so each is a new entry.
  int expected_misses = 1;
  auto expect_new_entry = [&](const RenderOptions& o, const SceneDesc& s, uint64_t seed,
                              const char* what) {
    expect_same(Renderer(o, cache).render(s, seed, 0), Renderer(o).render(s, seed, 0));
    EXPECT_EQ(cache->stats().misses, static_cast<uint64_t>(++expected_misses)) << what;
  };
  RenderOptions spp = small();
  spp.spp = 3;
  expect_new_entry(spp, scene, 3, "spp");
  RenderOptions light = small();
  light.light_x_m += 0.01;
  expect_new_entry(light, scene, 3, "light_x_m");
  RenderOptions texture = small();
  texture.table_texture = "cloth";
  expect_new_entry(texture, scene, 3, "table_texture");
  expect_new_entry(small(), scene, 4, "seed");
  expect_new_entry(small(), {scene.object, {0.0, 0.01, 12.5}}, 3, "yaw");
  expect_new_entry(small(), {scene.object, {0.0001, 0.01, 12.0}}, 3, "x");
  expect_new_entry(small(), {make_builtin_object("box"), scene.pose}, 3, "object");
  auto recoloured = std::make_shared<ObjectModel>(*scene.object);
  recoloured->albedo[1] += 0.1f;
  expect_new_entry(small(), {recoloured, scene.pose}, 3, "albedo");
  expect_new_entry(small(), {scene.object, scene.pose, Camera::looking_at_table(small(), 10, 0)}, 3,
                   "tilted camera");
  expect_new_entry(small(), {scene.object, scene.pose, Camera::looking_at_table(small(), 10, 5)}, 3,
                   "turned camera");
  // Another build never reads this build's entries.
  const auto other = std::make_shared<const LinearCache>(dir.path, "another-build");
  Renderer(small(), other).render(scene, 3, 0);
  EXPECT_EQ(other->stats().misses, 1u);
  EXPECT_EQ(other->stats().hits, 0u);
}

TEST(LinearCache, ADamagedEntryIsAMissAndIsRewritten) {
  TempDir dir;
  auto cache = std::make_shared<const LinearCache>(dir.path, "test-build");
  const SceneDesc scene{make_builtin_object("cylinder"), {0.0, 0.0, 0.0}};
  const RenderOutput reference = Renderer(small()).render(scene, 2, 0);
  Renderer(small(), cache).render(scene, 2, 0);
  const fs::path entry =
      cache->path_of(linear_cache_key(small(), scene, 2, kSceneExposure, cache->salt()));
  ASSERT_TRUE(fs::exists(entry));
  const auto size = fs::file_size(entry);

  // A flipped byte in the pixels, then a truncated file: both rejected, both recomputed.
  {
    std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 100));
    f.put('\x7f');
  }
  expect_same(Renderer(small(), cache).render(scene, 2, 0), reference);
  EXPECT_EQ(cache->stats().rejected, 1u);
  fs::resize_file(entry, size / 2);
  expect_same(Renderer(small(), cache).render(scene, 2, 0), reference);
  EXPECT_EQ(cache->stats().rejected, 2u);
  // The rewritten entry is whole again.
  EXPECT_EQ(fs::file_size(entry), size);
  expect_same(Renderer(small(), cache).render(scene, 2, 0), reference);
  EXPECT_EQ(cache->stats().hits, 1u);
}

TEST(LinearCache, AFolderThatCannotBeUsedIsBadInput) {
  TempDir dir;
  const fs::path file = dir.path / "a-file";
  std::ofstream(file) << "x";
  EXPECT_THROW(LinearCache(file, "b"), BadInput);
  EXPECT_THROW(LinearCache(file / "below", "b"), BadInput);
}

}  // namespace
}  // namespace graspcue::render
