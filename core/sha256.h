#pragma once
#include <string>
#include <string_view>

namespace graspcue {
// Lower-case hex SHA-256 of a byte string (FIPS 180-4).
std::string sha256_hex(std::string_view bytes);
}  // namespace graspcue
