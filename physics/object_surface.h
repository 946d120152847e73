#pragma once
// The simulated object's surface as the tactile sensor interprets it (DESIGN.md section 4): the
// face a fingertip touches is the face whose plane the fingertip is most in front of, and the
// contact normal is that face's normal, not Bullet's pseudo-normal at an edge. Polyhedra (box,
// cube, triangle, meshes) use the planar faces of their convex hull, which is exactly the shape
// Bullet simulates; the cylinder uses its exact radial normal. Object frame (core/object.h).
#include <Eigen/Core>
#include <vector>

#include "core/object.h"

namespace graspcue::physics {

struct FacePlane {
  Eigen::Vector3d normal_out = Eigen::Vector3d::UnitZ();  // unit, pointing out of the object
  double offset = 0;                                      // normal_out . p = offset on the face
};

struct SurfaceContact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // on the chosen face
  Eigen::Vector3d normal_out = Eigen::Vector3d::UnitZ();  // unit, out of the object
};

class ObjectSurface {
 public:
  // Computes the convex hull of the mesh (merging coplanar triangles into faces). Throws
  // std::invalid_argument when the hull is degenerate (flat or empty).
  explicit ObjectSurface(const ObjectModel& object);

  // The face touched by a fingertip whose centre is `tip_centre` (object frame) at the measured
  // contact point `contact`: the point is projected onto that face.
  SurfaceContact touch(const Eigen::Vector3d& contact, const Eigen::Vector3d& tip_centre) const;

  bool is_cylinder() const { return cylinder_; }
  const std::vector<FacePlane>& faces() const { return faces_; }
  const std::vector<Eigen::Vector3d>& hull_vertices() const { return hull_vertices_; }
  // Centre of mass of the (uniform-density) hull, object frame.
  const Eigen::Vector3d& centre_of_mass() const { return com_; }
  // Largest horizontal distance of the surface from the object frame's vertical axis.
  double footprint_radius() const { return footprint_radius_; }
  double height() const { return height_; }

 private:
  bool cylinder_ = false;
  double radius_ = 0;  // cylinder
  double height_ = 0;
  std::vector<FacePlane> faces_;
  std::vector<Eigen::Vector3d> hull_vertices_;
  Eigen::Vector3d com_ = Eigen::Vector3d::Zero();
  double footprint_radius_ = 0;
};

}  // namespace graspcue::physics
