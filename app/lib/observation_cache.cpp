#include "app/lib/observation_cache.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace graspcue::app {

ObservationCache::ObservationCache(size_t scenes, size_t budget_bytes)
    : slots_(scenes), budget_(budget_bytes) {}

void ObservationCache::expect(int scene, int uses) {
  Slot& slot = slots_.at(static_cast<size_t>(scene));
  std::lock_guard<std::mutex> lock(slot.mutex);
  slot.remaining += uses;
}

std::shared_ptr<const trial::SceneObservation> ObservationCache::get(
    int scene, const std::function<trial::SceneObservation()>& make) {
  Slot& slot = slots_.at(static_cast<size_t>(scene));
  std::lock_guard<std::mutex> lock(slot.mutex);
  if (slot.obs) return slot.obs;
  auto obs = std::make_shared<const trial::SceneObservation>(make());
  {
    std::lock_guard<std::mutex> total_lock(total_mutex_);
    ++computed_;
  }
  // Kept only for a later planned use, and only within the budget.
  if (slot.remaining > 1) {
    const size_t bytes = obs->bytes();
    std::lock_guard<std::mutex> total_lock(total_mutex_);
    if (total_ + bytes <= budget_) {
      slot.obs = obs;
      slot.bytes = bytes;
      total_ += bytes;
      peak_ = std::max(peak_, total_);
    }
  }
  return obs;
}

void ObservationCache::release(int scene) {
  Slot& slot = slots_.at(static_cast<size_t>(scene));
  std::lock_guard<std::mutex> lock(slot.mutex);
  if (slot.remaining <= 0) {
    throw std::logic_error("ObservationCache: scene " + std::to_string(scene) +
                           " released more often than planned");
  }
  if (--slot.remaining == 0) drop_locked(slot);
}

void ObservationCache::drop_locked(Slot& slot) {
  if (!slot.obs) return;
  slot.obs.reset();
  std::lock_guard<std::mutex> total_lock(total_mutex_);
  total_ -= slot.bytes;
  slot.bytes = 0;
}

size_t ObservationCache::cached_bytes() const {
  std::lock_guard<std::mutex> lock(total_mutex_);
  return total_;
}

size_t ObservationCache::peak_bytes() const {
  std::lock_guard<std::mutex> lock(total_mutex_);
  return peak_;
}

int ObservationCache::computed() const {
  std::lock_guard<std::mutex> lock(total_mutex_);
  return computed_;
}

}  // namespace graspcue::app
