#include "physics/object_surface.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace graspcue::physics {

ObjectSurface::ObjectSurface(const ObjectModel& object, const DecompositionOptions& options)
    : kind_(object.kind), size_(object.size), vertex_count_(object.mesh.vertices.size()) {
  const auto& vertices = object.mesh.vertices;
  if (vertices.size() < 4) throw std::invalid_argument("object mesh has fewer than 4 vertices");
  if (object.kind == ShapeKind::kMesh) {
    // The decomposition computes the mesh's hull anyway: take it from there.
    Decomposition decomposition = decompose_convex(object.mesh, options);
    hull_ = std::move(decomposition.hull);
    parts_ = std::move(decomposition.parts);
  } else if (object.kind == ShapeKind::kPrism) {
    hull_ = convex_hull(vertices);
    for (const PrismPart& part : object.parts) {
      std::vector<Eigen::Vector3d> corners;
      for (const auto& p : part.polygon) corners.emplace_back(p.x(), p.y(), 0.0);
      for (const auto& p : part.polygon) corners.emplace_back(p.x(), p.y(), object.height());
      parts_.push_back(convex_hull(corners));
      if (parts_.back().volume <= 0) throw std::invalid_argument("object part has no volume");
    }
    if (parts_.empty()) throw std::invalid_argument("extruded object without parts");
  } else {
    hull_ = convex_hull(vertices);
    parts_ = {hull_};
  }
  if (hull_.volume <= 0) throw std::invalid_argument("object's convex hull has no volume");
  double volume = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& part : parts_) {
    volume += part.volume;
    moment += part.volume * part.centroid;
  }
  com_ = moment / volume;
  if (object.kind == ShapeKind::kPrism) {
    const MassProperties mass = prism_mass_properties(object.parts, object.height());
    com_ = mass.centre_of_mass;
    inertia_ = mass.inertia_kg_m2;
  }
  for (const auto& v : hull_.vertices) {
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
  // The part the fingertip is nearest (its largest plane distance is smallest), then within it:
  // for a centre in front of a face's interior that face has the largest signed distance (every
  // other plane is at most as far, being tilted away); at an edge the face it faces most wins.
  const ConvexHull* part = &parts_.front();
  if (parts_.size() > 1) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& p : parts_) {
      const double d = p.plane_distance(tip_centre);
      if (d < nearest) {
        nearest = d;
        part = &p;
      }
    }
  }
  double best = -std::numeric_limits<double>::infinity();
  const FacePlane* chosen = &part->faces.front();
  for (const auto& f : part->faces) {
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

bool ObjectSurface::built_from(const ObjectModel& object) const {
  return object.kind == kind_ && object.size == size_ &&
         object.mesh.vertices.size() == vertex_count_;
}

std::shared_ptr<const ObjectSurface> build_object_surface(const ObjectModel& object) {
  return std::make_shared<const ObjectSurface>(object);
}

}  // namespace graspcue::physics
