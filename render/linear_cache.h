#pragma once
// A folder of path-traced linear images shared between runs (`experiment --render-cache DIR`).
//
// Several runs of one seed render the same scenes: a sweep over t_e, the training-signal noise or
// the sensor noise changes nothing the path tracer sees. The cache keeps the renderer's linear
// image (before the sensor model, so the sensor noise of every run is still applied afresh) under
// the SHA-256 of a key that names everything the image depends on: the path-tracing options (all
// render options except the sensor model's and the thread count), every object's triangles and
// albedo and pose, the image's own camera when it has one, the seed, the exposure index, and a
// salt that identifies the program build (a
// rebuilt renderer never reads images an older build made). A cached image is the exact bytes the
// renderer would compute, so results never depend on the cache (docs/rendering.md, "The render
// cache").
//
// Entries are written to a temporary file and renamed into place, so concurrent processes may
// share a folder; an entry that fails to parse or whose checksum or key does not match is
// treated as a miss and rewritten. Writing is best effort: a full disk costs speed, never a run.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "render/renderer.h"

namespace graspcue::render {

struct LinearCacheStats {
  uint64_t hits = 0;
  uint64_t misses = 0;    // no entry, or an entry rejected below
  uint64_t rejected = 0;  // entries that did not parse, failed the checksum or named another key
  uint64_t write_errors = 0;  // entries that could not be written
};

class LinearCache {
 public:
  // Creates `dir` if needed; throws BadInput("--render-cache: ...") when it cannot be a writable
  // folder. `salt` identifies the build (e.g. a hash of the executable).
  LinearCache(std::filesystem::path dir, std::string salt);

  // The image stored under `key`, if a valid entry exists. Thread-safe.
  std::optional<LinearRender> load(const std::string& key) const;
  // Stores `image` under `key` (best effort). Thread-safe.
  void store(const std::string& key, const LinearRender& image) const;

  const std::string& salt() const { return salt_; }
  const std::filesystem::path& dir() const { return dir_; }
  LinearCacheStats stats() const;
  // The file of `key` (for tests that damage an entry).
  std::filesystem::path path_of(const std::string& key) const;

 private:
  std::filesystem::path dir_;
  std::string salt_;
  mutable std::atomic<uint64_t> hits_{0}, misses_{0}, rejected_{0}, write_errors_{0};
};

// The cache key of a linear render: everything render_linear's bytes depend on, as text.
std::string linear_cache_key(const RenderOptions& options, const SceneDesc& scene, uint64_t seed,
                             uint32_t exposure_index, const std::string& salt);

}  // namespace graspcue::render
