#include "physics/object_surface.h"

#include <LinearMath/btConvexHullComputer.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace graspcue::physics {

ObjectSurface::ObjectSurface(const ObjectModel& object) {
  const auto& vertices = object.mesh.vertices;
  if (vertices.size() < 4) throw std::invalid_argument("object mesh has fewer than 4 vertices");
  std::vector<double> coords;
  coords.reserve(vertices.size() * 3);
  for (const auto& v : vertices) {
    coords.push_back(v.x());
    coords.push_back(v.y());
    coords.push_back(v.z());
  }
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(vertices.size()), 0, 0);
  if (hull.vertices.size() < 4 || hull.faces.size() < 4) {
    throw std::invalid_argument("object's convex hull is degenerate (flat or empty)");
  }
  // The hull's own vertices are single precision: take the exact input vertices instead.
  for (int i = 0; i < hull.vertices.size(); ++i) {
    const int original = hull.original_vertex_index.size() == hull.vertices.size()
                             ? hull.original_vertex_index[i]
                             : -1;
    if (original >= 0 && original < static_cast<int>(vertices.size())) {
      hull_vertices_.push_back(vertices[original]);
    } else {
      const btVector3& v = hull.vertices[i];
      hull_vertices_.emplace_back(v.x(), v.y(), v.z());
    }
  }
  // Faces (planar n-gons, counterclockwise seen from outside): Newell normal, and the volume and
  // centroid of the hull from a fan of tetrahedra around an interior reference point.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : hull_vertices_) ref += v;
  ref /= static_cast<double>(hull_vertices_.size());
  double volume = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int f = 0; f < hull.faces.size(); ++f) {
    std::vector<int> loop;
    const btConvexHullComputer::Edge* start = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = start;
    do {
      loop.push_back(e->getSourceVertex());
      e = e->getNextEdgeOfFace();
    } while (e != start && loop.size() <= hull_vertices_.size());
    if (loop.size() < 3) continue;
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d& a = hull_vertices_[loop[i]];
      const Eigen::Vector3d& b = hull_vertices_[loop[(i + 1) % loop.size()]];
      newell += a.cross(b);
      centre += a;
    }
    centre /= static_cast<double>(loop.size());
    const double area2 = newell.norm();
    if (area2 <= 1e-18) continue;
    FacePlane plane;
    plane.normal_out = newell / area2;
    plane.offset = plane.normal_out.dot(centre);
    faces_.push_back(plane);
    const Eigen::Vector3d& a0 = hull_vertices_[loop[0]];
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      const Eigen::Vector3d& a1 = hull_vertices_[loop[i]];
      const Eigen::Vector3d& a2 = hull_vertices_[loop[i + 1]];
      const double v6 = (a0 - ref).dot((a1 - ref).cross(a2 - ref));
      volume += v6 / 6.0;
      moment += v6 / 6.0 * (ref + a0 + a1 + a2) / 4.0;
    }
  }
  if (faces_.size() < 4 || !(volume > 0)) {
    throw std::invalid_argument("object's convex hull has no volume");
  }
  com_ = moment / volume;
  for (const auto& v : hull_vertices_) {
    footprint_radius_ = std::max(footprint_radius_, std::hypot(v.x(), v.y()));
    height_ = std::max(height_, v.z());
  }
  if (object.kind == ShapeKind::kCylinder) {
    // Bullet simulates the exact cylinder, so the sensor reports its exact normals.
    cylinder_ = true;
    radius_ = object.size.x() / 2;
    height_ = object.size.z();
    footprint_radius_ = radius_;
    com_ = Eigen::Vector3d(0, 0, height_ / 2);
  }
}

SurfaceContact ObjectSurface::touch(const Eigen::Vector3d& contact,
                                    const Eigen::Vector3d& tip_centre) const {
  SurfaceContact out;
  if (cylinder_) {
    const double side = std::hypot(tip_centre.x(), tip_centre.y()) - radius_;
    const double top = tip_centre.z() - height_;
    const double bottom = -tip_centre.z();
    if (side >= top && side >= bottom) {
      Eigen::Vector2d radial(tip_centre.x(), tip_centre.y());
      if (radial.norm() < 1e-12) radial = Eigen::Vector2d::UnitX();
      radial.normalize();
      out.normal_out = Eigen::Vector3d(radial.x(), radial.y(), 0);
      out.position = Eigen::Vector3d(radius_ * radial.x(), radius_ * radial.y(), contact.z());
    } else if (top >= bottom) {
      out.normal_out = Eigen::Vector3d::UnitZ();
      out.position = Eigen::Vector3d(contact.x(), contact.y(), height_);
    } else {
      out.normal_out = -Eigen::Vector3d::UnitZ();
      out.position = Eigen::Vector3d(contact.x(), contact.y(), 0);
    }
    return out;
  }
  // For a centre in front of a face's interior that face has the largest signed distance (every
  // other plane is at most as far, being tilted away); at an edge the face it faces most wins.
  double best = -std::numeric_limits<double>::infinity();
  const FacePlane* chosen = &faces_.front();
  for (const auto& f : faces_) {
    const double s = f.normal_out.dot(tip_centre) - f.offset;
    if (s > best) {
      best = s;
      chosen = &f;
    }
  }
  out.normal_out = chosen->normal_out;
  out.position = contact - (chosen->normal_out.dot(contact) - chosen->offset) * chosen->normal_out;
  return out;
}

}  // namespace graspcue::physics
