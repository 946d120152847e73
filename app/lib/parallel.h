#pragma once
// A fixed pool of workers over the independent units of a run (experiment's folds and grasps,
// dataset's images). Each unit writes only its own state, so results never depend on `jobs`.
#include <cstddef>
#include <functional>

namespace graspcue::app {

// Calls body(i) for every i in [0, n) on min(jobs, n) threads (at least one: the caller's). After
// the first exception no new index starts; it is rethrown once all workers have stopped.
void parallel_for(int jobs, size_t n, const std::function<void(size_t)>& body);

}  // namespace graspcue::app
