#pragma once
// The object description shared by physics and render (they never include each other): a built-in
// shape or a validated mesh, in the object's own frame. Object frame: origin at the footprint
// centre (the centre of rotational symmetry for built-ins), z = 0 on the bottom, z up.
#include <Eigen/Dense>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace graspcue {

enum class ShapeKind { kBox, kCube, kTriangle, kCylinder, kMesh };

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // counterclockwise seen from outside
};

struct ObjectModel {
  std::string name;  // "box", "cube", "triangle", "cylinder", or the mesh file's path
  ShapeKind kind = ShapeKind::kBox;
  // Built-ins: box/cube (x, y, z extents); triangle (side, side, height); cylinder (diameter,
  // diameter, height). Meshes: the axis-aligned extents after scaling.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  TriangleMesh mesh;  // always filled (exact for polyhedra, 64 facets for the cylinder)
  double mass_kg = 0.1;
  double friction = 0.5;
  // Rotational symmetry about the vertical axis, degrees: box 180, cube 90, triangle 120,
  // cylinder 0 (continuous: every orientation is equivalent), meshes 360 (none known).
  double symmetry_period_deg = 360.0;
  std::array<float, 3> albedo = {0.7f, 0.2f, 0.15f};  // linear RGB for the renderer
  double height() const { return size.z(); }
};

using ObjectPtr = std::shared_ptr<const ObjectModel>;

// Pose on the table: centre at (x, y) metres, turned yaw degrees counterclockwise seen from above.
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw_deg = 0.0;
};

bool is_builtin_object(const std::string& name);
const std::vector<std::string>& builtin_object_names();
// Throws BadInput("FLAG: unknown object 'NAME' (built-ins: ...)") for an unknown name.
ObjectPtr make_builtin_object(const std::string& name, const std::string& flag = "--object");

// Error of an orientation estimate modulo a symmetry period (0 means continuous: always 0).
double symmetric_error_deg(double a_deg, double b_deg, double symmetry_period_deg);

// Parses "X,Y,YAW" (metres, metres, degrees); throws BadInput naming `flag` when malformed.
Pose2D parse_pose(const std::string& text, const std::string& flag = "--pose");

// Vertices of the mesh transformed into world coordinates for a pose (z unchanged).
Eigen::Vector3d pose_point(const Pose2D& pose, const Eigen::Vector3d& p_object);

}  // namespace graspcue
