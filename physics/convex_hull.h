#pragma once
// Convex polyhedra and the approximate convex decomposition of far-from-convex meshes
// (docs/physics.md, "Meshes"). Bullet simulates convex shapes only, so a mesh is simulated as its
// convex hull when that hull is close to the mesh, and otherwise as a compound of convex parts.
#include <Eigen/Core>
#include <vector>

#include "core/object.h"

namespace graspcue::physics {

struct FacePlane {
  Eigen::Vector3d normal_out = Eigen::Vector3d::UnitZ();  // unit, pointing out of the object
  double offset = 0;                                      // normal_out . p = offset on the face
};

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;  // the input points that are hull vertices (exact)
  std::vector<FacePlane> faces;           // coplanar triangles merged into one face
  double volume = 0;                      // 0 when the points are flat or fewer than 4
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // Largest signed distance of p from the face planes: < 0 inside, 0 on the surface, and for a
  // point outside a lower bound of its distance (equal to it in front of a face's interior).
  double plane_distance(const Eigen::Vector3d& p) const;
};

// The convex hull of `points`; volume 0 (and possibly no faces) when it is degenerate.
ConvexHull convex_hull(const std::vector<Eigen::Vector3d>& points);

// Enclosed volume of a closed, outward-wound triangle mesh (divergence theorem).
double mesh_volume(const TriangleMesh& mesh);

struct DecompositionOptions {
  // Stop splitting when the parts' hulls exceed the mesh's volume by at most this fraction of it.
  double max_concavity = 0.04;
  int max_parts = 24;
  // Cells of the inside/outside grid along the mesh's longest side: the split planes lie on it.
  int grid_cells = 64;
  // Split planes tried per axis and split (evenly spaced over the part's extent).
  int candidates_per_axis = 7;
};

struct Decomposition {
  std::vector<ConvexHull> parts;  // disjoint (they touch along the split planes)
  ConvexHull hull;                // of the whole mesh (its volume 0 when degenerate)
  double mesh_volume = 0;         // exact
  double parts_volume = 0;        // sum of the parts' hull volumes (>= mesh_volume)
};

// Splits the solid bounded by `mesh` with axis-aligned planes, always splitting the part whose
// hull exceeds its solid volume the most, at the candidate plane that leaves the least such excess.
// Each part is the exact convex hull of (solid intersected with its box): the mesh's triangles
// clipped to the box plus the box corners inside the solid. Deterministic. A mesh whose hull is
// already within max_concavity (or whose hull or volume is degenerate) gives one part, its hull.
Decomposition decompose_convex(const TriangleMesh& mesh, const DecompositionOptions& options = {});

}  // namespace graspcue::physics
