#include "app/lib/json_file.h"

#include <string>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue::app {

nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view flag) {
  const std::string text = read_file(path, flag);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e400
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 7: ...";
    // the bracketed id means nothing to a user.
    std::string what = e.what();
    const size_t close = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && close != std::string::npos) {
      what = what.substr(close + 2);
    }
    throw BadInput(std::string(flag) + ": " + path.string() + ": invalid JSON: " + what);
  }
}

}  // namespace graspcue::app
