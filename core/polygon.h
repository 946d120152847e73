#pragma once
// Plane polygons for extruded objects (docs/objects.md, "Extruded objects"): area, centroid and
// second moments, the validation of a configured footprint, ear-clipping triangulation and the
// convex decomposition that physics simulates. A polygon is a list of vertices in order, the last
// joined to the first; counterclockwise means positive signed area.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace graspcue {

using Polygon2 = std::vector<Eigen::Vector2d>;

// Signed area (shoelace): > 0 for a counterclockwise polygon.
double polygon_signed_area(const Polygon2& p);
// Area centroid; requires a non-zero area.
Eigen::Vector2d polygon_centroid(const Polygon2& p);
// Integrals over the polygon's area of x^2, y^2 and x y (signed like the area: positive for a
// counterclockwise polygon), about the coordinates' origin.
Eigen::Vector3d polygon_second_moments(const Polygon2& p);
// Convex and counterclockwise: no right turn at any vertex (collinear vertices allowed, within a
// tolerance relative to the polygon's size), positive area.
bool polygon_is_convex(const Polygon2& p);

// Limits on a configured footprint (scene.objects polygons). The largest distance from the
// footprint's centroid, where the hand is centred, is bounded by the hand's reach:
// physics::kHandReachM (0.15 m) less the fingertip radius (5 mm) and the opening's clearance
// (1 cm) of the default grasp options, so the fingertips open clear of every vertex
// (tests/physics/test_object_surface.cpp checks the value against physics).
struct PolygonLimits {
  size_t max_vertices = 256;
  double max_radius_m = 0.135;  // from the footprint's centroid
  double min_extent_m = 0.005;  // each side of the bounding box
  double min_edge_m = 1e-4;     // shorter edges (near-duplicate vertices) are refused
};

// Why `p` cannot be an object's footprint, or "" when it can: fewer than 3 or more than
// max_vertices vertices, a non-finite coordinate, an edge shorter than min_edge_m, two edges that
// cross or touch (not simple), clockwise order, an extent below min_extent_m, or a vertex farther
// than max_radius_m from the centroid. The text names vertices by 0-based index.
std::string polygon_problem(const Polygon2& p, const PolygonLimits& limits = {});

// The 2-D convex hull of points, counterclockwise, without collinear points (Andrew's monotone
// chain); fewer than three distinct points give what is left of them.
Polygon2 convex_hull(std::vector<Eigen::Vector2d> points);

// The polygon without vertices that lie on the line through their neighbours (within a tolerance
// relative to the polygon's size): the same region with only proper corners.
Polygon2 drop_collinear_vertices(const Polygon2& p);

// Triangulation of a simple counterclockwise polygon without collinear vertices by ear clipping:
// n - 2 counterclockwise triangles of vertex indices. Deterministic.
std::vector<std::array<int, 3>> triangulate_polygon(const Polygon2& p);

// A decomposition of a simple counterclockwise polygon without collinear vertices into convex
// counterclockwise pieces (lists of vertex indices) that tile it: the ear-clipping triangles,
// merged greedily across their shared diagonals while the union stays convex (Hertel-Mehlhorn: at
// most four times the minimum number of pieces). A convex polygon gives itself. Deterministic.
std::vector<std::vector<int>> convex_decomposition(const Polygon2& p);

// A configured extruded polygon (scene.objects = [{ polygon = [[x, y], ...], height = 0.04,
// density = 600 }]), as written: the object built from it is re-centred on the footprint's
// centroid (core/object.h, make_polygon_object).
struct PolygonSpec {
  std::string name;  // how trials.csv and results.json call it: "polygon<i>" unless named
  Polygon2 vertices;
  double height_m = 0.04;
  double density_kg_m3 = 600.0;
};

// Ranges of a PolygonSpec's numbers (docs/objects.md).
constexpr double kPolygonMinHeightM = 0.005, kPolygonMaxHeightM = 0.2;
constexpr double kPolygonMinDensity = 10.0, kPolygonMaxDensity = 25000.0;

// Why `spec` is unusable, or "" when it is fine: the footprint (polygon_problem, prefixed
// "polygon: "), "height: ..." or "density: ..." out of range, or "name: ..." not a plain name
// (1-64 characters of letters, digits, '_', '-', '.', and not a path).
std::string polygon_spec_problem(const PolygonSpec& spec, const PolygonLimits& limits = {});

// The generated range check of core/options.h (RangeCheck) for a polygon entry.
inline bool check_option_value(const PolygonSpec& spec, std::string* why) {
  const std::string problem = polygon_spec_problem(spec);
  if (problem.empty()) return true;
  *why = spec.name + ": " + problem;
  return false;
}

}  // namespace graspcue
