#include "mesh/mesh_properties.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace graspcue::mesh {

MeshProperties measure_mesh(const TriangleMesh& mesh) {
  MeshProperties p;
  if (mesh.vertices.empty()) return p;
  p.min = p.max = mesh.vertices.front();
  for (const auto& v : mesh.vertices) {
    p.min = p.min.cwiseMin(v);
    p.max = p.max.cwiseMax(v);
  }
  // Tetrahedra against the bounds' centre rather than the origin: far-away meshes would
  // otherwise lose the volume to cancellation.
  const Eigen::Vector3d ref = 0.5 * (p.min + p.max);
  double six_volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  // (undirected edge key, 1 if traversed from the larger to the smaller index)
  std::vector<std::pair<uint64_t, uint8_t>> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - ref;
    const Eigen::Vector3d b = mesh.vertices[t[1]] - ref;
    const Eigen::Vector3d c = mesh.vertices[t[2]] - ref;
    const double v6 = a.dot(b.cross(c));
    six_volume += v6;
    moment += v6 * (a + b + c) / 4.0;  // tetra centroid (a + b + c + 0) / 4, weighted
    p.area_m2 += 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) {
      const uint64_t i = static_cast<uint32_t>(t[k]), j = static_cast<uint32_t>(t[(k + 1) % 3]);
      edges.emplace_back(i < j ? (i << 32 | j) : (j << 32 | i), i < j ? 0 : 1);
    }
  }
  p.signed_volume_m3 = six_volume / 6.0;
  p.volume_centroid = six_volume != 0.0 ? Eigen::Vector3d(ref + moment / six_volume) : ref;

  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i, backward = 0;
    while (j < edges.size() && edges[j].first == edges[i].first) backward += edges[j++].second;
    const size_t uses = j - i;
    ++p.edges;
    if (uses == 1) {
      ++p.boundary_edges;
    } else if (uses == 2) {
      if (backward != 1) ++p.misoriented_edges;
    } else {
      ++p.nonmanifold_edges;
    }
    i = j;
  }
  return p;
}

}  // namespace graspcue::mesh
