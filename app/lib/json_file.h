#pragma once
// The JSON input files of the commands (--contacts, --match, --model): read and parsed in one
// place, so that every such flag reports an unreadable or malformed file the same way.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

namespace graspcue::app {

// The parsed contents of `path`. Throws BadInput as one line naming `flag` and the path:
// "FLAG: cannot read PATH: reason" or "FLAG: PATH: invalid JSON: parse error at line L, ...".
nlohmann::json read_json_file(const std::filesystem::path& path, std::string_view flag);

}  // namespace graspcue::app
