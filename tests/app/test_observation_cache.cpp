// The run's observation cache: kept from the first use to the last planned one, never beyond its
// budget, and never used twice once released.
#include <gtest/gtest.h>

#include <stdexcept>
#include <utility>

#include "app/lib/observation_cache.h"

namespace graspcue::app {
namespace {

// A scene of one image of w x h pixels: rgb (3 bytes) + grey (4 bytes) per pixel.
trial::SceneObservation fake(int w, int h, int* made) {
  ++*made;
  trial::Observation o;
  o.rgb = Image8(w, h, 3);
  o.grey = ImageF(w, h, 1);
  trial::SceneObservation scene;
  scene.stages.push_back(std::move(o));
  return scene;
}

TEST(ObservationCache, KeepsAnObservationUntilItsLastPlannedUse) {
  ObservationCache cache(3, 1 << 20);
  int made = 0;
  cache.expect(1, 3);
  const auto a = cache.get(1, [&] { return fake(10, 10, &made); });
  EXPECT_EQ(a->bytes(), 700u);
  EXPECT_EQ(cache.cached_bytes(), 700u);
  cache.release(1);
  const auto b = cache.get(1, [&] { return fake(10, 10, &made); });
  EXPECT_EQ(made, 1);
  EXPECT_EQ(a.get(), b.get());
  cache.release(1);
  cache.release(1);
  EXPECT_EQ(cache.cached_bytes(), 0u);
  EXPECT_EQ(cache.peak_bytes(), 700u);
  EXPECT_THROW(cache.release(1), std::logic_error);
}

TEST(ObservationCache, ASingleUseIsNeverCached) {
  ObservationCache cache(2, 1 << 20);
  int made = 0;
  cache.expect(0);
  cache.get(0, [&] { return fake(4, 4, &made); });
  EXPECT_EQ(cache.cached_bytes(), 0u);
  cache.release(0);
  EXPECT_EQ(cache.peak_bytes(), 0u);
}

TEST(ObservationCache, NeverHoldsMoreThanItsBudget) {
  ObservationCache cache(4, 1500);  // room for two 700-byte observations
  int made = 0;
  for (int s = 0; s < 4; ++s) cache.expect(s, 2);
  for (int s = 0; s < 4; ++s) cache.get(s, [&] { return fake(10, 10, &made); });
  EXPECT_EQ(cache.cached_bytes(), 1400u);
  // Scenes 2 and 3 did not fit: their second use recomputes; 0 and 1 come from the cache.
  for (int s = 0; s < 4; ++s) cache.get(s, [&] { return fake(10, 10, &made); });
  EXPECT_EQ(made, 6);
  EXPECT_LE(cache.peak_bytes(), 1500u);
  for (int s = 0; s < 4; ++s) {
    cache.release(s);
    cache.release(s);
  }
  EXPECT_EQ(cache.cached_bytes(), 0u);
}

}  // namespace
}  // namespace graspcue::app
