#include "core/object.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/angles.h"
#include "core/errors.h"

namespace graspcue {
namespace {

// A right prism over a convex counterclockwise polygon (in xy), from z = 0 to z = h.
TriangleMesh prism(const std::vector<Eigen::Vector2d>& poly, double h) {
  TriangleMesh m;
  const int n = static_cast<int>(poly.size());
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), h);
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});          // bottom, facing -z
    m.triangles.push_back({n, n + i, n + i + 1});  // top, facing +z
  }
  for (int i = 0; i < n; ++i) {
    int j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  return m;
}

std::vector<Eigen::Vector2d> rectangle(double sx, double sy) {
  return {{-sx / 2, -sy / 2}, {sx / 2, -sy / 2}, {sx / 2, sy / 2}, {-sx / 2, sy / 2}};
}

}  // namespace

const std::vector<std::string>& builtin_object_names() {
  static const std::vector<std::string> names = {"box", "cube", "triangle", "cylinder"};
  return names;
}

bool is_builtin_object(const std::string& name) {
  for (const auto& n : builtin_object_names()) {
    if (n == name) return true;
  }
  return false;
}

ObjectPtr make_builtin_object(const std::string& name, const std::string& flag) {
  auto obj = std::make_shared<ObjectModel>();
  obj->name = name;
  // Densities of painted wood (~600 kg/m^3); friction 0.5 against the fingertips.
  const double density = 600.0;
  if (name == "box") {
    obj->kind = ShapeKind::kBox;
    obj->size = {0.08, 0.05, 0.04};
    obj->mesh = prism(rectangle(0.08, 0.05), 0.04);
    obj->symmetry_period_deg = 180.0;
    obj->albedo = {0.75f, 0.22f, 0.12f};
    obj->mass_kg = density * 0.08 * 0.05 * 0.04;
  } else if (name == "cube") {
    obj->kind = ShapeKind::kCube;
    obj->size = {0.05, 0.05, 0.05};
    obj->mesh = prism(rectangle(0.05, 0.05), 0.05);
    obj->symmetry_period_deg = 90.0;
    obj->albedo = {0.2f, 0.45f, 0.75f};
    obj->mass_kg = density * 0.05 * 0.05 * 0.05;
  } else if (name == "triangle") {
    // Equilateral, 6 cm sides, centroid at the origin, one vertex on +x: vertices at 0, 120 and
    // 240 degrees, outward face normals at 60, 180 and 300 degrees.
    const double side = 0.06;
    const double r = side / std::sqrt(3.0);  // circumradius
    std::vector<Eigen::Vector2d> poly;
    for (int i = 0; i < 3; ++i) {
      const double a = deg_to_rad(120.0 * i);
      poly.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    obj->kind = ShapeKind::kTriangle;
    obj->size = {side, side, 0.04};
    obj->mesh = prism(poly, 0.04);
    obj->symmetry_period_deg = 120.0;
    obj->albedo = {0.2f, 0.6f, 0.25f};
    obj->mass_kg = density * (std::sqrt(3.0) / 4.0 * side * side) * 0.04;
  } else if (name == "cylinder") {
    const double d = 0.05;
    const int facets = 64;
    std::vector<Eigen::Vector2d> poly;
    for (int i = 0; i < facets; ++i) {
      const double a = 2.0 * kPi * i / facets;
      poly.emplace_back(d / 2 * std::cos(a), d / 2 * std::sin(a));
    }
    obj->kind = ShapeKind::kCylinder;
    obj->size = {d, d, 0.04};
    obj->mesh = prism(poly, 0.04);
    obj->symmetry_period_deg = 0.0;
    obj->albedo = {0.8f, 0.7f, 0.2f};
    obj->mass_kg = density * kPi * d * d / 4 * 0.04;
  } else {
    std::string list;
    for (const auto& n : builtin_object_names()) list += (list.empty() ? "" : ", ") + n;
    throw BadInput(flag + ": unknown object '" + name + "' (built-ins: " + list +
                   "; or a mesh file path)");
  }
  return obj;
}

double symmetric_error_deg(double a_deg, double b_deg, double symmetry_period_deg) {
  if (symmetry_period_deg <= 0.0) return 0.0;
  return dist_deg(a_deg, b_deg, symmetry_period_deg);
}

Pose2D parse_pose(const std::string& text, const std::string& flag) {
  double v[3];
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 3) throw BadInput(flag + ": expected X,Y,YAW (three numbers), got '" + text + "'");
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(d)) {
      throw BadInput(flag + ": '" + item + "' is not a finite number in '" + text + "'");
    }
    v[n++] = d;
  }
  if (n != 3) throw BadInput(flag + ": expected X,Y,YAW (three numbers), got '" + text + "'");
  if (std::fabs(v[0]) > 1.0 || std::fabs(v[1]) > 1.0) {
    throw BadInput(flag + ": position (" + std::to_string(v[0]) + ", " + std::to_string(v[1]) +
                   ") is off the table (|x|, |y| <= 1 m)");
  }
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d pose_point(const Pose2D& pose, const Eigen::Vector3d& p) {
  const double c = std::cos(deg_to_rad(pose.yaw_deg)), s = std::sin(deg_to_rad(pose.yaw_deg));
  return {pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y(), p.z()};
}

}  // namespace graspcue
