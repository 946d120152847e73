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

// A right prism over a simple counterclockwise polygon without collinear vertices: caps from the
// ear-clipping triangulation, a quad per edge; closed, every edge shared by two triangles in
// opposite directions.
TriangleMesh extruded(const Polygon2& poly, double h) {
  TriangleMesh m;
  const int n = static_cast<int>(poly.size());
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), h);
  for (const auto& t : triangulate_polygon(poly)) {
    m.triangles.push_back({t[0], t[2], t[1]});              // bottom, facing -z
    m.triangles.push_back({n + t[0], n + t[1], n + t[2]});  // top, facing +z
  }
  for (int i = 0; i < n; ++i) {
    int j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  return m;
}

// An axis-aligned rectangle [x0, x1] x [y0, y1], counterclockwise.
Polygon2 rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Polygon2 scaled(Polygon2 p, double s) {
  for (auto& v : p) v *= s;
  return p;
}

// Built-in extruded objects, authored in centimetres (docs/objects.md).
constexpr double kCm = 0.01;
// The arc's ring segments: 20 over 100 degrees, 5 degrees each, so the chords stray at most
// 6.5 cm (1 - cos 2.5 deg) = 0.06 mm from the outer circle.
constexpr int kArcSegments = 20;

ObjectPtr make_extruded_builtin(const std::string& name) {
  const double wood = 600.0;
  if (name == "l_block") {
    // Two 8 x 3 cm arms along +x and +y from a common corner, 4 cm tall; simulated as the
    // 8 x 3 arm and the 3 x 5 rest of the other one.
    const Polygon2 outline = {{0, 0}, {8, 0}, {8, 3}, {3, 3}, {3, 8}, {0, 8}};
    return make_prism_object(
        name, scaled(outline, kCm),
        {{scaled(rect(0, 0, 8, 3), kCm), wood}, {scaled(rect(0, 3, 3, 8), kCm), wood}}, 0.04,
        {0.55f, 0.25f, 0.7f});
  }
  if (name == "t_block") {
    // An 8 x 2.5 cm bar along x on top of a 6 x 2.5 cm stem along y, 4 cm tall.
    const Polygon2 outline = {{-1.25, 0}, {1.25, 0}, {1.25, 6}, {4, 6},
                              {4, 8.5},   {-4, 8.5}, {-4, 6},   {-1.25, 6}};
    return make_prism_object(
        name, scaled(outline, kCm),
        {{scaled(rect(-1.25, 0, 1.25, 6), kCm), wood}, {scaled(rect(-4, 6, 4, 8.5), kCm), wood}},
        0.04, {0.15f, 0.55f, 0.6f});
  }
  if (name == "hammer") {
    // A 14 x 2 cm handle along +x ending in a 3 x 6 cm head of four times its density, 2 cm
    // tall (17 cm long in all).
    const Polygon2 outline = {{0, -1}, {14, -1}, {14, -3}, {17, -3},
                              {17, 3}, {14, 3},  {14, 1},  {0, 1}};
    return make_prism_object(
        name, scaled(outline, kCm),
        {{scaled(rect(0, -1, 14, 1), kCm), wood}, {scaled(rect(14, -3, 17, 3), kCm), 4 * wood}},
        0.02, {0.6f, 0.4f, 0.2f});
  }
  if (name == "arc") {
    // The ring between radii 4 and 6.5 cm from 40 to 140 degrees (bulging towards +y), 2 cm
    // tall: kArcSegments ring segments, each a convex quadrilateral between two rays.
    const double r_in = 4 * kCm, r_out = 6.5 * kCm;
    Polygon2 outer, inner;
    for (int i = 0; i <= kArcSegments; ++i) {
      const double a = deg_to_rad(40.0 + 100.0 * i / kArcSegments);
      outer.emplace_back(r_out * std::cos(a), r_out * std::sin(a));
      inner.emplace_back(r_in * std::cos(a), r_in * std::sin(a));
    }
    Polygon2 outline = outer;
    outline.insert(outline.end(), inner.rbegin(), inner.rend());
    std::vector<PrismPart> parts;
    parts.reserve(kArcSegments);
    for (int i = 0; i < kArcSegments; ++i) {
      parts.push_back({{inner[i], outer[i], outer[i + 1], inner[i + 1]}, wood});
    }
    return make_prism_object(name, outline, parts, 0.02, {0.85f, 0.6f, 0.15f});
  }
  return nullptr;
}

}  // namespace

const std::vector<std::string>& builtin_object_names() {
  static const std::vector<std::string> names = {"box",     "cube",    "triangle", "cylinder",
                                                 "l_block", "t_block", "hammer",   "arc"};
  return names;
}

MassProperties prism_mass_properties(const std::vector<PrismPart>& parts, double h) {
  MassProperties out;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d about_origin = Eigen::Matrix3d::Zero();
  for (const PrismPart& part : parts) {
    const double area = polygon_signed_area(part.polygon);
    const Eigen::Vector2d c = polygon_centroid(part.polygon);
    const Eigen::Vector3d s = polygon_second_moments(part.polygon);  // x^2, y^2, xy
    const double rho = part.density_kg_m3;
    const double m = rho * area * h;
    out.mass_kg += m;
    moment += m * Eigen::Vector3d(c.x(), c.y(), h / 2);
    const double xx = rho * h * s.x(), yy = rho * h * s.y(), zz = m * h * h / 3;
    const double xy = rho * h * s.z(), xz = m * c.x() * h / 2, yz = m * c.y() * h / 2;
    Eigen::Matrix3d i;
    i << yy + zz, -xy, -xz, -xy, xx + zz, -yz, -xz, -yz, xx + yy;
    about_origin += i;
  }
  if (!(out.mass_kg > 0)) return out;
  const Eigen::Vector3d com = moment / out.mass_kg;
  out.centre_of_mass = com;
  out.inertia_kg_m2 =
      about_origin -
      out.mass_kg * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  return out;
}

ObjectPtr make_prism_object(const std::string& name, const Polygon2& footprint,
                            const std::vector<PrismPart>& parts, double height_m,
                            const std::array<float, 3>& albedo) {
  const Eigen::Vector2d c = polygon_centroid(footprint);
  auto obj = std::make_shared<ObjectModel>();
  obj->name = name;
  obj->kind = ShapeKind::kPrism;
  for (const auto& v : footprint) obj->footprint.push_back(v - c);
  for (const auto& part : parts) {
    PrismPart p = part;
    for (auto& v : p.polygon) v -= c;
    obj->parts.push_back(std::move(p));
  }
  Eigen::Vector2d lo = obj->footprint.front(), hi = lo;
  for (const auto& v : obj->footprint) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  obj->size = {hi.x() - lo.x(), hi.y() - lo.y(), height_m};
  obj->mesh = extruded(drop_collinear_vertices(obj->footprint), height_m);
  obj->mass_kg = prism_mass_properties(obj->parts, height_m).mass_kg;
  obj->symmetry_period_deg = 360.0;
  obj->albedo = albedo;
  return obj;
}

ObjectPtr make_polygon_object(const PolygonSpec& spec, const std::string& key) {
  const std::string problem = polygon_spec_problem(spec);
  if (!problem.empty()) throw BadInput(key + "." + problem);
  const Polygon2 footprint = drop_collinear_vertices(spec.vertices);
  std::vector<PrismPart> parts;
  for (const auto& piece : convex_decomposition(footprint)) {
    PrismPart part;
    for (int i : piece) part.polygon.push_back(footprint[static_cast<size_t>(i)]);
    part.density_kg_m3 = spec.density_kg_m3;
    parts.push_back(std::move(part));
  }
  return make_prism_object(spec.name, footprint, parts, spec.height_m, {0.45f, 0.5f, 0.6f});
}

bool is_builtin_object(const std::string& name) {
  for (const auto& n : builtin_object_names()) {
    if (n == name) return true;
  }
  return false;
}

ObjectPtr make_builtin_object(const std::string& name, const std::string& flag) {
  if (ObjectPtr extruded_object = make_extruded_builtin(name)) return extruded_object;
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

std::vector<double> parse_numbers(const std::string& text, const std::string& flag,
                                  const std::string& form, size_t min_count, size_t max_count) {
  const std::string expected = flag + ": expected " + form + ", got '" + text + "'";
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (v.size() >= max_count) throw BadInput(expected);
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(d)) {
      throw BadInput(flag + ": '" + item + "' is not a finite number in '" + text + "'");
    }
    v.push_back(d);
  }
  if (v.size() < min_count || text.empty() || text.back() == ',') throw BadInput(expected);
  return v;
}

Pose2D parse_pose(const std::string& text, const std::string& flag) {
  const std::vector<double> v = parse_numbers(text, flag, "X,Y,YAW (three numbers)", 3, 3);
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
