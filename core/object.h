#pragma once
// The object description shared by physics and render (they never include each other): a built-in
// shape, an extruded polygon or a validated mesh, in the object's own frame. Object frame: origin
// at the footprint centre (the centre of rotational symmetry for box, cube, triangle and cylinder;
// the footprint's area centroid for extruded polygons, kind kPrism; the bounding box's xy centre
// for meshes), z = 0 on the bottom, z up.
#include <Eigen/Dense>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/polygon.h"

namespace graspcue {

// kPrism: a right prism over a simple polygon (l_block, t_block, hammer, arc, and the polygons of
// scene.objects), simulated as the convex parts it lists.
enum class ShapeKind { kBox, kCube, kTriangle, kCylinder, kMesh, kPrism };

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // counterclockwise seen from outside
};

// One convex part of an extruded object: a convex counterclockwise polygon (object frame) extruded
// from z = 0 to the object's height, of uniform density.
struct PrismPart {
  Polygon2 polygon;
  double density_kg_m3 = 600.0;
};

struct ObjectModel {
  // "box", "cube", "triangle", "cylinder", "l_block", "t_block", "hammer", "arc", a configured
  // polygon's name ("polygon<i>" or its own), or the mesh file's path
  std::string name;
  ShapeKind kind = ShapeKind::kBox;
  // Built-ins: box/cube (x, y, z extents); triangle (side, side, height); cylinder (diameter,
  // diameter, height). Extruded polygons and meshes: the axis-aligned extents (after scaling).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  TriangleMesh mesh;  // always filled (exact for polyhedra, 64 facets for the cylinder)
  // kPrism only (empty otherwise): the footprint (simple, counterclockwise, object frame; its
  // area centroid at the origin) and the convex parts that tile it, which physics simulates.
  Polygon2 footprint;
  std::vector<PrismPart> parts;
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

// An extruded object (kind kPrism) from its footprint and the convex parts that tile it, both in
// the same coordinates (each part convex and counterclockwise; the footprint simple and
// counterclockwise), `height_m` tall: everything is shifted so that the footprint's area centroid
// is the origin; the mesh is the closed prism over the footprint (caps by ear clipping), the mass
// the parts' densities times their volumes. Symmetry period 360 (none), friction 0.5.
ObjectPtr make_prism_object(const std::string& name, const Polygon2& footprint,
                            const std::vector<PrismPart>& parts, double height_m,
                            const std::array<float, 3>& albedo);

// A configured extruded polygon: validated (polygon_spec_problem; BadInput "KEY.FIELD: problem",
// e.g. "scene.objects[1].polygon: is clockwise ..."), collinear vertices dropped, decomposed into
// convex parts (convex_decomposition), all of spec.density_kg_m3.
ObjectPtr make_polygon_object(const PolygonSpec& spec, const std::string& key);

// Mass, centre of mass and inertia tensor about the centre of mass (object frame axes, kg m^2)
// of an extruded object's parts with their densities.
struct MassProperties {
  double mass_kg = 0;
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();
};
MassProperties prism_mass_properties(const std::vector<PrismPart>& parts, double height_m);

// Error of an orientation estimate modulo a symmetry period (0 means continuous: always 0).
double symmetric_error_deg(double a_deg, double b_deg, double symmetry_period_deg);

// Parses "X,Y,YAW" (metres, metres, degrees); throws BadInput naming `flag` when malformed.
Pose2D parse_pose(const std::string& text, const std::string& flag = "--pose");
// Comma-separated finite numbers, min_count to max_count of them; throws BadInput naming `flag`
// and the expected `form` (e.g. "DX,DY (two numbers)").
std::vector<double> parse_numbers(const std::string& text, const std::string& flag,
                                  const std::string& form, size_t min_count, size_t max_count);

// Vertices of the mesh transformed into world coordinates for a pose (z unchanged).
Eigen::Vector3d pose_point(const Pose2D& pose, const Eigen::Vector3d& p_object);

}  // namespace graspcue
