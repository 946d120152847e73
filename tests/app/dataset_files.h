#pragma once
// Shared by the dataset tests: a dataset folder's files as bytes, for byte-for-byte comparisons.
#include <filesystem>
#include <map>
#include <string>

#include "tests/support/run_binary.h"

namespace graspcue::testing {

// Every file of a dataset except manifest.json (which holds timestamps and paths) and the hidden
// state folder, relative path -> bytes.
inline std::map<std::string, std::string> dataset_files(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    if (!e.is_regular_file() || rel == "manifest.json" || rel.rfind(".graspcue", 0) == 0) continue;
    files[rel] = slurp(e.path());
  }
  return files;
}

}  // namespace graspcue::testing
