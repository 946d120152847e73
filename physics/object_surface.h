#pragma once
// The simulated object's surface as the tactile sensor interprets it (docs/physics.md, "Touch
// and the tactile sensor"): the face a fingertip touches is the face whose plane the fingertip is
// most in front of, and the contact normal is that face's normal, not Bullet's pseudo-normal at
// an edge. Polyhedra (box, cube, triangle, near-convex meshes) use the planar faces of their
// convex hull, which is exactly the shape Bullet simulates; far-from-convex meshes and extruded
// polygons (kind kPrism: the convex parts the model lists, each of its own density) use the faces
// of the convex part the fingertip is nearest (the same parts Bullet simulates as a compound); the
// cylinder uses its exact radial normal. Object frame (core/object.h).
//
// An ObjectSurface is an immutable value: built once per object (a decomposition costs
// milliseconds to seconds) by whoever owns the object, typically once per run, and shared by every
// trial of that object through GraspRequest::surface (physics/grasp.h). Nothing here is cached.
#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <vector>

#include "core/object.h"
#include "physics/convex_hull.h"

namespace graspcue::physics {

struct SurfaceContact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // on the chosen face
  Eigen::Vector3d normal_out = Eigen::Vector3d::UnitZ();  // unit, out of the object
};

class ObjectSurface {
 public:
  // Computes the convex hull of the mesh (merging coplanar triangles into faces), and for a mesh
  // (kind kMesh) far from convex its convex decomposition; an extruded polygon (kPrism) keeps the
  // model's convex parts. Throws std::invalid_argument when the hull is degenerate (flat or
  // empty).
  explicit ObjectSurface(const ObjectModel& object, const DecompositionOptions& options = {});

  // The face touched by a fingertip whose centre is `tip_centre` (object frame) at the measured
  // contact point `contact`: the point is projected onto that face.
  SurfaceContact touch(const Eigen::Vector3d& contact, const Eigen::Vector3d& tip_centre) const;

  bool is_cylinder() const { return cylinder_; }
  double cylinder_radius() const { return radius_; }  // 0 unless is_cylinder()
  // Whether this surface was built from a model of `object`'s shape: same kind, size and mesh
  // vertex count (a cheap guard against passing one object's surface with another object).
  bool built_from(const ObjectModel& object) const;
  // The faces of the whole object's convex hull.
  const std::vector<FacePlane>& faces() const { return hull_.faces; }
  const std::vector<Eigen::Vector3d>& hull_vertices() const { return hull_.vertices; }
  // The convex parts Bullet simulates: one (the hull) unless the mesh was decomposed or the
  // object is an extruded polygon.
  const std::vector<ConvexHull>& parts() const { return parts_; }
  // Centre of mass of the simulated solid: the hull, or the union of the parts (uniform density,
  // except an extruded polygon's parts, each of its own density).
  const Eigen::Vector3d& centre_of_mass() const { return com_; }
  // Extruded polygons: the exact inertia tensor about the centre of mass (object frame axes,
  // kg m^2) from the parts and their densities; empty for the other kinds, whose inertia Bullet
  // computes from its shape.
  const std::optional<Eigen::Matrix3d>& inertia() const { return inertia_; }
  // Largest horizontal distance of the surface from the object frame's vertical axis.
  double footprint_radius() const { return footprint_radius_; }
  double height() const { return height_; }

 private:
  ShapeKind kind_ = ShapeKind::kBox;
  Eigen::Vector3d size_ = Eigen::Vector3d::Zero();
  size_t vertex_count_ = 0;
  bool cylinder_ = false;
  double radius_ = 0;  // cylinder
  double height_ = 0;
  ConvexHull hull_;
  std::vector<ConvexHull> parts_;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> inertia_;
  double footprint_radius_ = 0;
};

// The surface of `object` as an immutable shared value, to build once per object and pass to every
// grasp of it (GraspRequest::surface). A pure function of the model: thread-safe, no cache.
// Throws std::invalid_argument as the constructor does.
std::shared_ptr<const ObjectSurface> build_object_surface(const ObjectModel& object);

}  // namespace graspcue::physics
