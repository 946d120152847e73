#pragma once
// Internal to graspcue_mesh: runs assimp on a file in a resource-limited child process (a fresh
// exec of /proc/self/exe that stops in an ELF constructor before main) and returns the raw
// triangle soup it produced. Knows nothing about validation or objects.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh_loader.h"

namespace graspcue::mesh::detail {

struct RawSoup {
  bool ok = false;
  std::string problem;            // when !ok: one line, e.g. "the importer crashed (signal 11)"
  std::vector<double> xyz;        // 3 per vertex, as assimp gave them (after node transforms)
  std::vector<uint32_t> indices;  // 3 per triangle, into xyz / 3 (unchecked: the caller checks)
};

// Never throws for problems of the file (they come back in `problem`); throws RunFailure when no
// child process can be started. Imports are serialised within the process.
RawSoup import_in_child(const std::string& path, const MeshLimits& limits);

}  // namespace graspcue::mesh::detail
