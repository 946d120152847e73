#pragma once
// The observations of a run's scenes that are in flight. A scene's observation (two renders) is
// used by several units (the training streams that learn from it, its vision test, its native
// grasps); the cache keeps it from the first use until the last planned use has released it, and
// never holds more than a byte budget (an observation that does not fit is handed out uncached
// and recomputed by the next user: renders are deterministic, so results never depend on what was
// cached). Memory therefore follows what is in flight, not the length of the run.
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "app/trial/observe.h"

namespace graspcue::app {

class ObservationCache {
 public:
  ObservationCache(size_t scenes, size_t budget_bytes);

  // Plans `uses` more uses of `scene` (call before the run starts).
  void expect(int scene, int uses = 1);
  // The scene's observation (every image of it): cached, or made by `make` (on this thread; a
  // concurrent get of the same scene waits for it).
  std::shared_ptr<const trial::SceneObservation> get(
      int scene, const std::function<trial::SceneObservation()>& make);
  // One planned use of `scene` is over (also for a use that was skipped, e.g. resumed from the
  // journal); the last one drops the cached observation.
  void release(int scene);

  size_t cached_bytes() const;
  size_t peak_bytes() const;
  int computed() const;  // observations made so far (cache misses)

 private:
  struct Slot {
    std::mutex mutex;
    std::shared_ptr<const trial::SceneObservation> obs;
    size_t bytes = 0;
    int remaining = 0;
  };
  void drop_locked(Slot& slot);

  std::vector<Slot> slots_;
  size_t budget_;
  mutable std::mutex total_mutex_;
  size_t total_ = 0, peak_ = 0;
  int computed_ = 0;
};

}  // namespace graspcue::app
