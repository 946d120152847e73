#pragma once
// Geometric properties of a triangle mesh, for the loader's validation and for physics and render
// (volume, centre of mass, closedness) without re-deriving them. Pure geometry, no I/O.
#include <Eigen/Core>
#include <cstddef>

#include "core/object.h"

namespace graspcue::mesh {

struct MeshProperties {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // axis-aligned bounds
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  // Signed enclosed volume (positive for outward, counterclockwise triangles), surface area.
  double signed_volume_m3 = 0.0;
  double area_m2 = 0.0;
  // Centre of the enclosed volume (uniform density); the bounds' centre when the volume is zero.
  Eigen::Vector3d volume_centroid = Eigen::Vector3d::Zero();
  size_t edges = 0;              // distinct undirected edges
  size_t boundary_edges = 0;     // used by exactly one triangle
  size_t misoriented_edges = 0;  // used by two triangles in the same direction
  size_t nonmanifold_edges = 0;  // used by more than two triangles
  Eigen::Vector3d extent() const { return max - min; }
  // Share of edges that keep the surface from being closed and consistently oriented.
  double open_edge_fraction() const {
    return edges == 0 ? 1.0 : double(boundary_edges + misoriented_edges) / double(edges);
  }
};

// Triangles must index valid vertices (checked by the loader before). O(T log T).
MeshProperties measure_mesh(const TriangleMesh& mesh);

}  // namespace graspcue::mesh
