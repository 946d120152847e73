#pragma once
// Seeded random streams. Every random draw in graspcue comes from a stream derived from
// (seed, trial, purpose, [index]) by hashing, never from a shared generator, so a result does not
// depend on the order in which threads ask for numbers. Distributions are implemented here (not
// std::*_distribution, whose output is implementation-defined) so bytes are stable across
// toolchains.
#include <cstdint>
#include <string_view>

namespace graspcue {

// 64-bit mixing function (SplitMix64 finaliser).
uint64_t mix64(uint64_t x);
// Stable 64-bit hash of a string (FNV-1a followed by mix64).
uint64_t hash_string(std::string_view s);

// What a stream is used for. Adding a purpose never changes the streams of the others.
enum class Purpose : uint64_t {
  kScene = 1,              // object choice and pose jitter
  kNativeStart = 2,        // native controller's random start orientation
  kRender = 3,             // path tracer samples (further keyed by pixel)
  kSensorNoise = 4,        // sensor noise model (further keyed by pixel)
  kContactNoise = 5,       // simulated tactile noise
  kFeatureChoice = 6,      // the learner's choice of the feature to expand
  kTrainingNoise = 7,      // noise and outliers on the recorded training signal
  kMixtureInit = 8,        // restarts of the mixture fit
  kFoldSplit = 9,          // cross-validation fold assignment
  kPhysics = 10,           // anything physics draws
  kFeaturePrimitive = 11,  // the pixel a new primitive feature is sampled at
  kFeatureExpand = 12,     // the primitive an expansion adds to a feature
  kTestOutlier = 13,       // which test scenes are turned after the image, and by how much
  kDatasetCamera = 14,     // a dataset image's camera tilt and yaw
  kScenePlacement = 15,    // the poses of a dataset image's objects (several per scene)
  kTest = 1000,            // unit tests
};

// xoshiro256** generator, seeded through SplitMix64 from a derived key.
class Rng {
 public:
  Rng(uint64_t seed, uint64_t trial, Purpose purpose, uint64_t index = 0);
  explicit Rng(uint64_t key);

  uint64_t next_u64();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n > 0. Unbiased (rejection).
  uint64_t below(uint64_t n);
  // Standard normal (Box-Muller, no cached second value so every draw is a pure function of state).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  // Poisson with the given mean (Knuth for small means, normal approximation with continuity above
  // 64).
  uint64_t poisson(double mean);

 private:
  uint64_t s_[4];
};

// The key of a stream: a pure function of its coordinates.
uint64_t stream_key(uint64_t seed, uint64_t trial, Purpose purpose, uint64_t index = 0);

}  // namespace graspcue
