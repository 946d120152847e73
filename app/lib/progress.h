#pragma once
// Progress of a run: one updating line on stderr when it is a terminal (done/total, rate, ETA) and
// always DIR/progress.json, rewritten atomically at most once a second.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>

namespace graspcue::app {

class Progress {
 public:
  Progress(std::filesystem::path json_path, int total, bool line);
  void add_done(int n);  // thread-safe
  void finish();         // final line and progress.json with "finished": true

 private:
  void report(bool force);
  std::filesystem::path path_;
  int total_;
  bool line_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace graspcue::app
