#include "core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "core/options.h"

namespace graspcue {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Twice the signed area of triangle (a, b, c): > 0 when c lies left of a -> b.
double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return cross(b - a, c - a);
}

// The squared diagonal of the bounding box: the scale of the tolerances.
double size_squared(const Polygon2& p) {
  if (p.empty()) return 0;
  Eigen::Vector2d lo = p.front(), hi = p.front();
  for (const auto& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).squaredNorm();
}

// Turns smaller than this (as twice a triangle's area, relative to the size squared) count as
// straight.
constexpr double kStraight = 1e-12;

// Whether c lies on segment a-b, given that it is collinear with it.
bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
}

// Whether the closed segments a-b and c-d share a point.
bool segments_touch(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
    return true;
  }
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string point_text(const Eigen::Vector2d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ")";
}

// Whether the counterclockwise index loop `piece` of `p` turns left or goes straight everywhere.
bool piece_is_convex(const Polygon2& p, const std::vector<int>& piece, double tol) {
  const size_t m = piece.size();
  for (size_t k = 0; k < m; ++k) {
    const Eigen::Vector2d& a = p[static_cast<size_t>(piece[k])];
    const Eigen::Vector2d& b = p[static_cast<size_t>(piece[(k + 1) % m])];
    const Eigen::Vector2d& c = p[static_cast<size_t>(piece[(k + 2) % m])];
    if (orient(a, b, c) < -tol) return false;
  }
  return true;
}

// The union of pieces a and b across their shared edge, or empty when they share none: a holds
// u -> v, b holds v -> u; the union runs v ... u along a, then b's vertices strictly between u
// and v.
std::vector<int> merge_pieces(const std::vector<int>& a, const std::vector<int>& b) {
  const size_t na = a.size(), nb = b.size();
  for (size_t i = 0; i < na; ++i) {
    const int u = a[i], v = a[(i + 1) % na];
    for (size_t j = 0; j < nb; ++j) {
      if (b[j] != v || b[(j + 1) % nb] != u) continue;
      std::vector<int> out;
      for (size_t k = 0; k < na; ++k) out.push_back(a[(i + 1 + k) % na]);  // v ... u
      for (size_t k = 2; k < nb; ++k) out.push_back(b[(j + k) % nb]);      // after u, before v
      return out;
    }
  }
  return {};
}

}  // namespace

Polygon2 convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon2 hull(2 * points.size());
  size_t k = 0;
  for (const Eigen::Vector2d& p : points) {  // lower chain
    while (k >= 2 && orient(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  const size_t lower = k + 1;
  for (size_t i = points.size() - 1; i-- > 0;) {  // upper chain
    while (k >= lower && orient(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

double polygon_signed_area(const Polygon2& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return a / 2;
}

Eigen::Vector2d polygon_centroid(const Polygon2& p) {
  // Relative to the first vertex, for accuracy far from the origin.
  const Eigen::Vector2d& o = p.front();
  double a = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d u = p[i] - o, v = p[(i + 1) % p.size()] - o;
    const double w = cross(u, v);
    a += w;
    c += w * (u + v);
  }
  if (a == 0) throw std::invalid_argument("polygon_centroid: zero area");
  return o + c / (3 * a);
}

Eigen::Vector3d polygon_second_moments(const Polygon2& p) {
  double xx = 0, yy = 0, xy = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    const double w = cross(a, b);
    xx += w * (a.x() * a.x() + a.x() * b.x() + b.x() * b.x());
    yy += w * (a.y() * a.y() + a.y() * b.y() + b.y() * b.y());
    xy += w * (a.x() * b.y() + 2 * a.x() * a.y() + 2 * b.x() * b.y() + b.x() * a.y());
  }
  return {xx / 12, yy / 12, xy / 24};
}

bool polygon_is_convex(const Polygon2& p) {
  if (p.size() < 3 || !(polygon_signed_area(p) > 0)) return false;
  std::vector<int> all(p.size());
  std::iota(all.begin(), all.end(), 0);
  return piece_is_convex(p, all, kStraight * size_squared(p));
}

std::string polygon_problem(const Polygon2& p, const PolygonLimits& limits) {
  const size_t n = p.size();
  if (n < 3) return "needs at least 3 vertices, got " + std::to_string(n);
  if (n > limits.max_vertices) {
    return "has " + std::to_string(n) + " vertices, more than the limit " +
           std::to_string(limits.max_vertices);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i].x()) || !std::isfinite(p[i].y())) {
      return "has a non-finite vertex " + std::to_string(i) + " " + point_text(p[i]);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    const double len = (p[j] - p[i]).norm();
    if (!(len >= limits.min_edge_m)) {
      return "has vertices " + std::to_string(i) + " and " + std::to_string(j) + " only " +
             num(len) + " m apart (the shortest edge allowed is " + num(limits.min_edge_m) + " m)";
    }
  }
  // Simple: no two edges share a point except neighbours at their common vertex, and neighbours
  // do not double back along each other.
  const double tol = kStraight * size_squared(p);
  for (size_t i = 0; i < n; ++i) {
    const size_t i1 = (i + 1) % n, i2 = (i + 2) % n;
    const Eigen::Vector2d e0 = p[i1] - p[i], e1 = p[i2] - p[i1];
    if (std::abs(cross(e0, e1)) <= tol && e0.dot(e1) < 0) {
      return "is not simple: edges " + std::to_string(i) + " and " + std::to_string(i1) +
             " double back along each other at vertex " + std::to_string(i1) + " " +
             point_text(p[i1]);
    }
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // neighbours across vertex 0
      if (segments_touch(p[i], p[i1], p[j], p[(j + 1) % n])) {
        return "is not simple: edge " + std::to_string(i) + " (vertices " + std::to_string(i) +
               "-" + std::to_string(i1) + ") and edge " + std::to_string(j) + " (vertices " +
               std::to_string(j) + "-" + std::to_string((j + 1) % n) +
               ") cross or touch (self-intersecting)";
      }
    }
  }
  const double area = polygon_signed_area(p);
  if (!(area > 0)) {
    return "is clockwise (signed area " + num(area) +
           " m^2): list the vertices counterclockwise, seen from above";
  }
  Eigen::Vector2d lo = p.front(), hi = p.front();
  for (const auto& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector2d extent = hi - lo;
  if (extent.minCoeff() < limits.min_extent_m) {
    return "is only " + num(extent.minCoeff()) + " m wide along " +
           (extent.x() < extent.y() ? "x" : "y") + " (at least " + num(limits.min_extent_m) + " m)";
  }
  const Eigen::Vector2d c = polygon_centroid(p);
  size_t far = 0;
  for (size_t i = 1; i < n; ++i) {
    if ((p[i] - c).norm() > (p[far] - c).norm()) far = i;
  }
  const double r = (p[far] - c).norm();
  if (r > limits.max_radius_m) {
    return "reaches " + num(r) + " m from its centroid " + point_text(c) + " at vertex " +
           std::to_string(far) + ", beyond the hand's reach (at most " + num(limits.max_radius_m) +
           " m: the hand opens to 0.15 m, less the fingertip radius and clearance)";
  }
  return "";
}

Polygon2 drop_collinear_vertices(const Polygon2& p) {
  const double tol = kStraight * size_squared(p);
  Polygon2 out = p;
  bool changed = true;
  while (changed && out.size() > 3) {
    changed = false;
    for (size_t i = 0; i < out.size() && out.size() > 3; ++i) {
      const size_t m = out.size();
      const Eigen::Vector2d& a = out[(i + m - 1) % m];
      const Eigen::Vector2d& b = out[i];
      const Eigen::Vector2d& c = out[(i + 1) % m];
      if (std::abs(orient(a, b, c)) <= tol) {
        out.erase(out.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return out;
}

std::vector<std::array<int, 3>> triangulate_polygon(const Polygon2& p) {
  std::vector<std::array<int, 3>> out;
  const size_t n = p.size();
  if (n < 3) return out;
  const double tol = kStraight * size_squared(p);
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  const auto at = [&](int i) -> const Eigen::Vector2d& { return p[static_cast<size_t>(i)]; };
  while (idx.size() > 3) {
    const size_t m = idx.size();
    // Of the ears (convex corners whose triangle holds no other remaining vertex, boundary
    // included), clip the one whose smallest angle is largest: no slivers where avoidable.
    size_t best = m;
    double best_quality = -1;
    for (size_t k = 0; k < m; ++k) {
      const int i0 = idx[(k + m - 1) % m], i1 = idx[k], i2 = idx[(k + 1) % m];
      const Eigen::Vector2d &a = at(i0), &b = at(i1), &c = at(i2);
      const double turn = orient(a, b, c);
      if (turn <= tol) continue;
      bool empty = true;
      for (int j : idx) {
        if (j == i0 || j == i1 || j == i2) continue;
        const Eigen::Vector2d& q = at(j);
        if (orient(a, b, q) >= -tol && orient(b, c, q) >= -tol && orient(c, a, q) >= -tol) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      // sin of the smallest angle, as twice the area over the two longest sides' product.
      std::array<double, 3> len = {(b - a).norm(), (c - b).norm(), (a - c).norm()};
      std::sort(len.begin(), len.end());
      const double quality = turn / (len[1] * len[2]);
      if (quality > best_quality) {
        best_quality = quality;
        best = k;
      }
    }
    if (best == m) {
      // Only for a polygon that is not simple: clip the sharpest convex corner and go on.
      double sharpest = -std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < m; ++k) {
        const double turn = orient(at(idx[(k + m - 1) % m]), at(idx[k]), at(idx[(k + 1) % m]));
        if (turn > sharpest) {
          sharpest = turn;
          best = k;
        }
      }
    }
    out.push_back({idx[(best + m - 1) % m], idx[best], idx[(best + 1) % m]});
    idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(best));
  }
  out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

std::vector<std::vector<int>> convex_decomposition(const Polygon2& p) {
  if (polygon_is_convex(p)) {
    std::vector<int> all(p.size());
    std::iota(all.begin(), all.end(), 0);
    return {all};
  }
  std::vector<std::vector<int>> pieces;
  for (const auto& t : triangulate_polygon(p)) pieces.push_back({t[0], t[1], t[2]});
  const double tol = kStraight * size_squared(p);
  // Greedy: merge the first pair (in a fixed order) whose union across a shared diagonal is
  // convex, until no pair is left. Each merge removes one diagonal.
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t a = 0; a < pieces.size() && !merged; ++a) {
      for (size_t b = a + 1; b < pieces.size() && !merged; ++b) {
        std::vector<int> u = merge_pieces(pieces[a], pieces[b]);
        if (u.empty() || !piece_is_convex(p, u, tol)) continue;
        pieces[a] = std::move(u);
        pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(b));
        merged = true;
      }
    }
  }
  return pieces;
}

std::string polygon_spec_problem(const PolygonSpec& spec, const PolygonLimits& limits) {
  const std::string& name = spec.name;
  bool plain = !name.empty() && name.size() <= 64 && name != "." && name != "..";
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
    plain = plain && ok;
  }
  if (!plain) {
    return "name: = \"" + name +
           "\" must be 1-64 letters, digits, '_', '-' or '.' (a name, not a path)";
  }
  if (!(spec.height_m >= kPolygonMinHeightM && spec.height_m <= kPolygonMaxHeightM)) {
    return "height: = " + option_value_text(spec.height_m) + " is out of range [" +
           option_value_text(kPolygonMinHeightM) + ", " + option_value_text(kPolygonMaxHeightM) +
           "] (m)";
  }
  if (!(spec.density_kg_m3 >= kPolygonMinDensity && spec.density_kg_m3 <= kPolygonMaxDensity)) {
    return "density: = " + option_value_text(spec.density_kg_m3) + " is out of range [" +
           option_value_text(kPolygonMinDensity) + ", " + option_value_text(kPolygonMaxDensity) +
           "] (kg/m^3)";
  }
  const std::string problem = polygon_problem(spec.vertices, limits);
  if (!problem.empty()) return "polygon: " + problem;
  return "";
}

}  // namespace graspcue
