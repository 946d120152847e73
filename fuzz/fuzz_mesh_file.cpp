// libFuzzer target: a mesh file through the whole loader (assimp in its resource-limited child
// process, then the parent's validation: counts, finiteness, indices, extent, closedness, volume).
// Input: one byte choosing the file type (the importer picks its parser by the extension), then
// the file's bytes. Accepted failure: BadInput. Properties of every accepted mesh: finite vertices,
// valid indices, extents within the limits, resting on z = 0, centred in xy, positive mass.
#include <cmath>
#include <memory>
#include <string>

#include "fuzz/fuzz_common.h"
#include "mesh/mesh_loader.h"
#include "mesh/mesh_properties.h"

namespace {
const char* const kSuffixes[] = {".obj", ".stl", ".ply", ".off", ".gltf", ".glb", ".dae", ".3ds"};
constexpr size_t kNumSuffixes = sizeof(kSuffixes) / sizeof(kSuffixes[0]);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  if (size < 1) return 0;
  static std::unique_ptr<fuzz::InputFile> files[kNumSuffixes];
  const size_t kind = data[0] % kNumSuffixes;
  if (!files[kind]) files[kind] = std::make_unique<fuzz::InputFile>(kSuffixes[kind]);
  const std::string& path = files[kind]->write(data + 1, size - 1);
  mesh::MeshLimits limits;
  limits.timeout_s = 3;  // a hang is reported by the loader as BadInput after this
  fuzz::only_bad_input([&] {
    const ObjectPtr obj = mesh::load_mesh_object(path, 1.0, 'z', limits, "--object");
    fuzz::require(obj && !obj->mesh.triangles.empty(), "a mesh with triangles");
    const auto& v = obj->mesh.vertices;
    for (const auto& p : v) fuzz::require(p.allFinite(), "finite vertices");
    for (const auto& t : obj->mesh.triangles) {
      for (int i : t) fuzz::require(i >= 0 && static_cast<size_t>(i) < v.size(), "valid index");
    }
    const mesh::MeshProperties props = mesh::measure_mesh(obj->mesh);
    fuzz::require(props.extent().maxCoeff() <= limits.max_extent_m + 1e-12, "extent limit");
    fuzz::require(std::fabs(props.min.z()) <= 1e-9, "rests on z = 0");
    fuzz::require(std::fabs(props.min.x() + props.max.x()) <= 1e-9 &&
                      std::fabs(props.min.y() + props.max.y()) <= 1e-9,
                  "centred in xy");
    fuzz::require(props.signed_volume_m3 > 0.0, "outward (positive volume)");
    fuzz::require(obj->mass_kg > 0.0 && std::isfinite(obj->mass_kg), "positive mass");
  });
  return 0;
}
