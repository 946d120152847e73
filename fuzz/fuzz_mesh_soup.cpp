// libFuzzer target: the mesh validation after assimp, on arbitrary triangle soups. The validation
// is not exposed on a soup (it runs inside mesh::load_mesh_object right after the import), so the
// soup decoded from the input is written as an OBJ file, which assimp passes through unchanged,
// and loaded; measure_mesh (the geometry the validation relies on) also runs in-process on it.
// Input: byte 0 = vertex count - 1 (1..256), then per vertex 3 x int16 (little endian) scaled by a
// per-input unit (byte 1: 1e-5 .. 1e+3 m, so tiny, normal and huge extents are all reachable),
// then triangles as 3 bytes each (indices modulo the vertex count). Accepted failure: BadInput.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "fuzz/fuzz_common.h"
#include "mesh/mesh_loader.h"
#include "mesh/mesh_properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  if (size < 2) return 0;
  const int n = data[0] + 1;
  const double unit = std::pow(10.0, -5.0 + 8.0 * data[1] / 255.0);
  size_t pos = 2;
  TriangleMesh soup;
  std::string obj = "# fuzz soup\n";
  char line[128];
  for (int i = 0; i < n; ++i) {
    double xyz[3] = {0, 0, 0};
    for (double& c : xyz) {
      if (pos + 2 <= size) {
        c = static_cast<int16_t>(data[pos] | (data[pos + 1] << 8)) * unit;
        pos += 2;
      }
    }
    soup.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", xyz[0], xyz[1], xyz[2]);
    obj += line;
  }
  while (pos + 3 <= size) {
    const std::array<int, 3> t = {data[pos] % n, data[pos + 1] % n, data[pos + 2] % n};
    pos += 3;
    soup.triangles.push_back(t);
    std::snprintf(line, sizeof line, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    obj += line;
  }
  // In-process: measure_mesh on any soup with valid indices (its documented precondition).
  const mesh::MeshProperties props = mesh::measure_mesh(soup);
  fuzz::require(
      props.boundary_edges + props.misoriented_edges + props.nonmanifold_edges <= props.edges,
      "edge classes add up");
  fuzz::require(props.open_edge_fraction() >= 0.0 && props.open_edge_fraction() <= 1.0,
                "open edge fraction in [0, 1]");

  static fuzz::InputFile file(".obj");
  const std::string& path = file.write(reinterpret_cast<const uint8_t*>(obj.data()), obj.size());
  mesh::MeshLimits limits;
  limits.timeout_s = 3;
  fuzz::only_bad_input([&] {
    const ObjectPtr o = mesh::load_mesh_object(path, 1.0, 'z', limits, "--object");
    const mesh::MeshProperties p = mesh::measure_mesh(o->mesh);
    fuzz::require(p.open_edge_fraction() <= limits.max_open_edge_fraction + 1e-12,
                  "accepted meshes are closed enough");
    fuzz::require(p.extent().maxCoeff() <= limits.max_extent_m + 1e-12 &&
                      p.extent().minCoeff() >= limits.min_extent_m - 1e-12,
                  "accepted meshes respect the extent limits");
  });
  return 0;
}
