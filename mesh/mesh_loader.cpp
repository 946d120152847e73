#include "mesh/mesh_loader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>

#include "core/errors.h"
#include "mesh/import_child.h"
#include "mesh/mesh_properties.h"

namespace graspcue::mesh {
namespace {

std::string num(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

std::string percent(double fraction) { return num(100.0 * fraction) + "%"; }

void check_parameters(double scale, char up) {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    throw BadInput("--scale: must be a finite number > 0, got " + num(scale));
  }
  if (up != 'z' && up != 'y') {
    throw BadInput(std::string("--up: must be z or y, got '") + up + "'");
  }
}

// Merges vertices with identical coordinates (STL and many exporters repeat every corner) and
// remaps the triangles; triangles that collapse onto a repeated index are dropped.
TriangleMesh weld(const std::vector<double>& xyz, const std::vector<uint32_t>& indices) {
  const size_t n = xyz.size() / 3;
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t i) { return std::tie(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); };
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
  TriangleMesh mesh;
  std::vector<int> remap(n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[k];
    if (k == 0 || key(order[k - 1]) != key(i)) {
      mesh.vertices.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    remap[i] = static_cast<int>(mesh.vertices.size() - 1);
  }
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const std::array<int, 3> tri = {remap[indices[t]], remap[indices[t + 1]],
                                    remap[indices[t + 2]]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) continue;
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

}  // namespace

ObjectPtr load_mesh_object(const std::string& path, double scale, char up, const MeshLimits& limits,
                           const std::string& flag) {
  check_parameters(scale, up);
  auto fail = [&](const std::string& problem) -> void {
    throw BadInput(flag + ": " + path + ": " + problem);
  };
  const std::string after_scale = "(after --scale " + num(scale) + ")";

  struct stat st;
  if (::stat(path.c_str(), &st) != 0) fail(std::string("cannot read it: ") + strerror(errno));
  if (!S_ISREG(st.st_mode)) fail("not a regular file");
  if (st.st_size == 0) fail("empty file");
  if (static_cast<uint64_t>(st.st_size) > limits.max_file_bytes) {
    fail("file of " + std::to_string(st.st_size) + " bytes is over the limit of " +
         std::to_string(limits.max_file_bytes));
  }

  const detail::RawSoup soup = detail::import_in_child(path, limits);
  if (!soup.ok) {
    // assimp often repeats the path; the message already starts with it.
    std::string problem = soup.problem;
    for (size_t at; !path.empty() && (at = problem.find(path)) != std::string::npos;) {
      problem.replace(at, path.size(), "the file");
    }
    fail(problem);
  }
  if (soup.indices.empty()) fail("contains no triangles");
  const size_t raw_vertices = soup.xyz.size() / 3;
  for (size_t i = 0; i < soup.xyz.size(); ++i) {
    if (!std::isfinite(soup.xyz[i])) {
      fail("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    }
  }
  for (size_t i = 0; i < soup.indices.size(); ++i) {
    if (soup.indices[i] >= raw_vertices) {
      fail("triangle " + std::to_string(i / 3) + " refers to a vertex out of range (" +
           std::to_string(raw_vertices) + " vertices)");
    }
  }

  TriangleMesh mesh = weld(soup.xyz, soup.indices);
  if (mesh.triangles.empty()) fail("all triangles are degenerate");
  if (mesh.vertices.size() > limits.max_vertices) {
    fail(std::to_string(mesh.vertices.size()) + " distinct vertices, over the limit of " +
         std::to_string(limits.max_vertices));
  }
  for (auto& v : mesh.vertices) {
    // y-up files: +90 degrees about x takes +y to +z (a rotation, so windings stay outward).
    if (up == 'y') v = Eigen::Vector3d(v.x(), -v.z(), v.y());
    v *= scale;
  }

  MeshProperties props = measure_mesh(mesh);
  const Eigen::Vector3d extent = props.extent();
  if (!extent.allFinite()) fail("coordinates overflow " + after_scale);
  if (extent.maxCoeff() > limits.max_extent_m) {
    fail("extent " + num(extent.maxCoeff()) + " m " + after_scale + " exceeds the " +
         num(limits.max_extent_m) + " m limit");
  }
  if (props.open_edge_fraction() > limits.max_open_edge_fraction) {
    fail("not a closed surface: " + percent(props.open_edge_fraction()) + " of its " +
         std::to_string(props.edges) + " edges are open or inconsistently oriented (limit " +
         percent(limits.max_open_edge_fraction) + ")");
  }
  const double box_volume = extent.prod();
  const double volume = std::fabs(props.signed_volume_m3);
  if (!(box_volume > 0.0) || !(volume >= limits.min_volume_fraction * box_volume)) {
    fail("encloses almost no volume: " + percent(box_volume > 0.0 ? volume / box_volume : 0.0) +
         " of its bounding box (limit " + percent(limits.min_volume_fraction) + ")");
  }
  if (extent.minCoeff() < limits.min_extent_m) {
    fail("smallest extent " + num(extent.minCoeff()) + " m " + after_scale + " is below the " +
         num(limits.min_extent_m * 1000.0) + " mm limit");
  }
  // Inward-wound files (negative volume) are turned outward, as core/object.h promises.
  if (props.signed_volume_m3 < 0.0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  const Eigen::Vector3d shift(0.5 * (props.min.x() + props.max.x()),
                              0.5 * (props.min.y() + props.max.y()), props.min.z());
  for (auto& v : mesh.vertices) v -= shift;

  auto obj = std::make_shared<ObjectModel>();
  obj->name = path;
  obj->kind = ShapeKind::kMesh;
  obj->size = extent;
  obj->mesh = std::move(mesh);
  obj->mass_kg = volume * kMeshDensityKgM3;
  obj->friction = kMeshFriction;
  obj->symmetry_period_deg = 360.0;
  obj->albedo = {0.65f, 0.6f, 0.55f};
  return obj;
}

ObjectPtr resolve_object(const std::string& name_or_path, double scale, char up,
                         const std::string& flag) {
  check_parameters(scale, up);
  // Built-ins have fixed sizes: scale and up apply to mesh files only (an experiment's
  // scene.mesh_scale applies to the meshes among scene.objects).
  if (is_builtin_object(name_or_path)) return make_builtin_object(name_or_path, flag);
  struct stat st;
  if (::stat(name_or_path.c_str(), &st) != 0) {
    const int err = errno;
    // A bare word is most likely a mistyped built-in: say so (and list them).
    if (name_or_path.find_first_of("./") == std::string::npos) {
      return make_builtin_object(name_or_path, flag);
    }
    throw BadInput(flag + ": " + name_or_path + ": cannot read it: " + strerror(err) +
                   " (and it is not a built-in object)");
  }
  return load_mesh_object(name_or_path, scale, up, MeshLimits{}, flag);
}

}  // namespace graspcue::mesh
