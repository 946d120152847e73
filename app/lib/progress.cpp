#include "app/lib/progress.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"

namespace graspcue::app {

Progress::Progress(std::filesystem::path json_path, int total, bool line)
    : path_(std::move(json_path)), total_(total), line_(line) {
  start_ = last_ = std::chrono::steady_clock::now();
  report(true);
}

void Progress::add_done(int n) {
  done_ += n;
  report(false);
}

void Progress::report(bool force) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < std::chrono::seconds(1)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int done = done_.load();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : -1.0;
  nlohmann::json j = {{"done", done},
                      {"total", total_},
                      {"elapsed_s", elapsed},
                      {"rate_per_s", rate},
                      {"finished", false}};
  j["eta_s"] = eta >= 0 ? nlohmann::json(eta) : nlohmann::json(nullptr);
  try {
    write_file_atomic(path_, j.dump() + "\n");
  } catch (const RunFailure& e) {
    log_warn(e.what());  // progress is advisory; the run's own outputs report real failures
  }
  if (line_) {
    std::fprintf(stderr, "\r%d/%d grasps  %.2f/s  ETA %s   ", done, total_, rate,
                 eta >= 0 ? (std::to_string(static_cast<int>(eta)) + " s").c_str() : "?");
    std::fflush(stderr);
  }
}

void Progress::finish() {
  report(true);
  nlohmann::json j = {{"done", done_.load()}, {"total", total_}, {"finished", true}};
  try {
    write_file_atomic(path_, j.dump() + "\n");
  } catch (const RunFailure& e) {
    log_warn(e.what());
  }
  if (line_) std::fprintf(stderr, "\n");
}

}  // namespace graspcue::app
