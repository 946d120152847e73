#pragma once
// Levelled logging to stderr. stdout is reserved for results (--json).
#include <sstream>
#include <string>

namespace graspcue {

enum class LogLevel : int { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

void set_log_level(LogLevel level);
LogLevel log_level();
void log_line(LogLevel level, const std::string& message);

namespace detail {
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream ss;
  (ss << ... << args);
  return ss.str();
}
}  // namespace detail

template <class... Args>
void log_error(const Args&... a) {
  log_line(LogLevel::kError, detail::concat(a...));
}
template <class... Args>
void log_warn(const Args&... a) {
  if (log_level() >= LogLevel::kWarn) log_line(LogLevel::kWarn, detail::concat(a...));
}
template <class... Args>
void log_info(const Args&... a) {
  if (log_level() >= LogLevel::kInfo) log_line(LogLevel::kInfo, detail::concat(a...));
}
template <class... Args>
void log_debug(const Args&... a) {
  if (log_level() >= LogLevel::kDebug) log_line(LogLevel::kDebug, detail::concat(a...));
}

}  // namespace graspcue
