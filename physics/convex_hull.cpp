#include "physics/convex_hull.h"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace graspcue::physics {

double ConvexHull::plane_distance(const Eigen::Vector3d& p) const {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& f : faces) best = std::max(best, f.normal_out.dot(p) - f.offset);
  return best;
}

ConvexHull convex_hull(const std::vector<Eigen::Vector3d>& points) {
  ConvexHull out;
  if (points.size() < 4) return out;
  std::vector<double> coords;
  coords.reserve(points.size() * 3);
  for (const auto& v : points) coords.insert(coords.end(), {v.x(), v.y(), v.z()});
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(points.size()), 0, 0);
  if (hull.vertices.size() < 4 || hull.faces.size() < 4) return out;
  // The hull's own vertices are single precision: take the exact input points instead.
  const bool mapped = hull.original_vertex_index.size() == hull.vertices.size();
  for (int i = 0; i < hull.vertices.size(); ++i) {
    const int original = mapped ? hull.original_vertex_index[i] : -1;
    if (original >= 0 && original < static_cast<int>(points.size())) {
      out.vertices.push_back(points[original]);
    } else {
      const btVector3& v = hull.vertices[i];
      out.vertices.emplace_back(v.x(), v.y(), v.z());
    }
  }
  // Faces (planar n-gons, counterclockwise seen from outside): Newell normal, and the volume and
  // centroid from a fan of tetrahedra around an interior reference point.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : out.vertices) ref += v;
  ref /= static_cast<double>(out.vertices.size());
  double volume = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  std::vector<int> loop;
  for (int f = 0; f < hull.faces.size(); ++f) {
    loop.clear();
    const btConvexHullComputer::Edge* start = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = start;
    do {
      loop.push_back(e->getSourceVertex());
      e = e->getNextEdgeOfFace();
    } while (e != start && loop.size() <= out.vertices.size());
    if (loop.size() < 3) continue;
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d& a = out.vertices[loop[i]];
      const Eigen::Vector3d& b = out.vertices[loop[(i + 1) % loop.size()]];
      newell += a.cross(b);
      centre += a;
    }
    centre /= static_cast<double>(loop.size());
    const double area2 = newell.norm();
    if (area2 <= 1e-18) continue;
    FacePlane plane;
    plane.normal_out = newell / area2;
    plane.offset = plane.normal_out.dot(centre);
    out.faces.push_back(plane);
    const Eigen::Vector3d& a0 = out.vertices[loop[0]];
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      const Eigen::Vector3d& a1 = out.vertices[loop[i]];
      const Eigen::Vector3d& a2 = out.vertices[loop[i + 1]];
      const double v6 = (a0 - ref).dot((a1 - ref).cross(a2 - ref));
      volume += v6 / 6.0;
      moment += v6 / 6.0 * (ref + a0 + a1 + a2) / 4.0;
    }
  }
  if (out.faces.size() < 4 || !(volume > 0)) {
    out.volume = 0;
    return out;
  }
  out.volume = volume;
  out.centroid = moment / volume;
  return out;
}

double mesh_volume(const TriangleMesh& mesh) {
  double six_v = 0;
  for (const auto& t : mesh.triangles) {
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_v / 6.0;
}

namespace {

using Polygon = std::vector<Eigen::Vector3d>;

// Inside/outside of the solid on a regular grid, with prefix sums for the solid volume of any box
// of whole cells, and an exact point-in-solid test (parity of a vertical ray).
class SolidGrid {
 public:
  SolidGrid(const TriangleMesh& mesh, int cells_on_longest_side) : mesh_(mesh) {
    Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
    for (const auto& v : mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    origin_ = lo;
    const Eigen::Vector3d ext = hi - lo;
    h_ = ext.maxCoeff() / std::max(1, cells_on_longest_side);
    for (int a = 0; a < 3; ++a)
      n_[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / h_ - 1e-9)));
    // Rays never pass exactly through an edge or a vertex: the test points are shifted by a tiny
    // offset that no grid line or axis-aligned mesh edge shares.
    eps_ = Eigen::Vector2d(0.7316028, 0.4142135) * 1e-7 * h_;
    buckets_.assign(static_cast<size_t>(n_[0]) * n_[1], {});
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      Eigen::Vector2d tlo(std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity());
      Eigen::Vector2d thi = -tlo;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d p = mesh.vertices[mesh.triangles[t][k]].head<2>();
        tlo = tlo.cwiseMin(p);
        thi = thi.cwiseMax(p);
      }
      const int i0 = cell(0, tlo.x()), i1 = cell(0, thi.x() + 2 * eps_.x());
      const int j0 = cell(1, tlo.y()), j1 = cell(1, thi.y() + 2 * eps_.y());
      for (int i = i0; i <= i1; ++i) {
        for (int j = j0; j <= j1; ++j) buckets_[bucket(i, j)].push_back(static_cast<int>(t));
      }
    }
    // Cell centres, column by column.
    const int nx = n_[0], ny = n_[1], nz = n_[2];
    prefix_.assign(static_cast<size_t>(nx + 1) * (ny + 1) * (nz + 1), 0);
    std::vector<double> hits;
    std::vector<unsigned char> inside(static_cast<size_t>(nz));
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector2d q(origin_.x() + (i + 0.5) * h_ + eps_.x(),
                                origin_.y() + (j + 0.5) * h_ + eps_.y());
        column_hits(q, &hits);
        std::sort(hits.begin(), hits.end());
        size_t below = 0;
        for (int k = 0; k < nz; ++k) {
          const double z = origin_.z() + (k + 0.5) * h_;
          while (below < hits.size() && hits[below] <= z) ++below;
          inside[k] = ((hits.size() - below) % 2) == 1;
        }
        for (int k = 0; k < nz; ++k) at(i + 1, j + 1, k + 1) = inside[k];
      }
    }
    for (int i = 1; i <= nx; ++i) {
      for (int j = 1; j <= ny; ++j) {
        for (int k = 1; k <= nz; ++k) {
          at(i, j, k) += at(i - 1, j, k) + at(i, j - 1, k) + at(i, j, k - 1) - at(i - 1, j - 1, k) -
                         at(i - 1, j, k - 1) - at(i, j - 1, k - 1) + at(i - 1, j - 1, k - 1);
        }
      }
    }
  }

  double cell_volume() const { return h_ * h_ * h_; }

  Eigen::Vector3d lower() const { return origin_; }
  Eigen::Vector3d upper() const { return origin_ + h_ * Eigen::Vector3d(n_[0], n_[1], n_[2]); }

  // Inside cells in the box [lo, hi] (metres), a cell cut by the box counting with the share of
  // it inside the box (occupancy taken as uniform within a cell).
  double count(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    double total = 0;
    for (int m = 0; m < 8; ++m) {
      const Eigen::Vector3d p((m & 1) ? hi.x() : lo.x(), (m & 2) ? hi.y() : lo.y(),
                              (m & 4) ? hi.z() : lo.z());
      const int sign = ((m & 1) ^ ((m >> 1) & 1) ^ ((m >> 2) & 1)) ? -1 : 1;
      total += sign * cumulative(p);
    }
    return -total;
  }

  bool inside(const Eigen::Vector3d& p) const {
    std::vector<double> hits;
    column_hits(p.head<2>() + eps_, &hits);
    size_t above = 0;
    for (double z : hits) above += z > p.z();
    return above % 2 == 1;
  }

 private:
  int cell(int axis, double x) const {
    return std::clamp(static_cast<int>(std::floor((x - origin_[axis]) / h_)), 0, n_[axis] - 1);
  }
  size_t bucket(int i, int j) const { return static_cast<size_t>(i) * n_[1] + j; }
  // Entry (i, j, k) of the prefix sums: the inside cells whose three indices are below i, j, k.
  size_t prefix_index(int i, int j, int k) const {
    return (static_cast<size_t>(i) * (n_[1] + 1) + j) * (n_[2] + 1) + k;
  }
  long& at(int i, int j, int k) { return prefix_[prefix_index(i, j, k)]; }
  long at(int i, int j, int k) const { return prefix_[prefix_index(i, j, k)]; }
  // Inside cells in [origin, p]: the prefix sums interpolated trilinearly.
  double cumulative(const Eigen::Vector3d& p) const {
    int i[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      const double g = std::clamp((p[a] - origin_[a]) / h_, 0.0, static_cast<double>(n_[a]));
      i[a] = std::min(static_cast<int>(g), n_[a] - 1);
      f[a] = g - i[a];
    }
    double v = 0;
    for (int m = 0; m < 8; ++m) {
      const int dx = m & 1, dy = (m >> 1) & 1, dz = (m >> 2) & 1;
      const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
      if (w != 0) v += w * static_cast<double>(at(i[0] + dx, i[1] + dy, i[2] + dz));
    }
    return v;
  }

  // Heights where the vertical line through q crosses the surface.
  void column_hits(const Eigen::Vector2d& q, std::vector<double>* hits) const {
    hits->clear();
    const double fx = (q.x() - origin_.x()) / h_, fy = (q.y() - origin_.y()) / h_;
    if (fx < 0 || fy < 0 || fx >= n_[0] || fy >= n_[1]) return;
    for (int t : buckets_[bucket(cell(0, q.x()), cell(1, q.y()))]) {
      const auto& tri = mesh_.triangles[t];
      const Eigen::Vector3d& a = mesh_.vertices[tri[0]];
      const Eigen::Vector3d& b = mesh_.vertices[tri[1]];
      const Eigen::Vector3d& c = mesh_.vertices[tri[2]];
      const auto cross2 = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                             const Eigen::Vector2d& p) {
        return (v.x() - u.x()) * (p.y() - u.y()) - (v.y() - u.y()) * (p.x() - u.x());
      };
      const double wa = cross2(b, c, q), wb = cross2(c, a, q), wc = cross2(a, b, q);
      const double sum = wa + wb + wc;  // twice the projected area, signed
      if (sum == 0) continue;           // vertical triangle
      if ((wa < 0 || wb < 0 || wc < 0) && (wa > 0 || wb > 0 || wc > 0)) continue;
      hits->push_back((wa * a.z() + wb * b.z() + wc * c.z()) / sum);
    }
  }

  const TriangleMesh& mesh_;
  Eigen::Vector3d origin_;
  double h_ = 1;
  int n_[3] = {1, 1, 1};
  Eigen::Vector2d eps_;
  std::vector<std::vector<int>> buckets_;
  std::vector<long> prefix_;
};

struct Part {
  Eigen::Vector3d lo, hi;         // the part's box
  std::vector<Polygon> polygons;  // the surface inside the box
  ConvexHull hull;
  double excess = 0;  // hull volume over solid volume (>= 0)
  bool splittable = true;
};

// Points closer than this to a split plane count as on it.
constexpr double kOnPlane = 1e-12;

// Keeps the part of `poly` with sign * (x[axis] - c) <= 0.
Polygon clip(const Polygon& poly, int axis, double c, double sign) {
  Polygon out;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = poly[i];
    const Eigen::Vector3d& q = poly[(i + 1) % n];
    double sp = sign * (p[axis] - c), sq = sign * (q[axis] - c);
    if (std::abs(sp) <= kOnPlane) sp = 0;
    if (std::abs(sq) <= kOnPlane) sq = 0;
    if (sp <= 0) out.push_back(p);
    if ((sp < 0 && sq > 0) || (sp > 0 && sq < 0)) {
      Eigen::Vector3d x = p + (sp / (sp - sq)) * (q - p);
      x[axis] = c;
      out.push_back(x);
    }
  }
  return out;
}

// Twice the polygon's vector area (Newell's method): its normal, outward for a counterclockwise
// loop seen from outside.
Eigen::Vector3d newell_normal(const Polygon& poly) {
  Eigen::Vector3d newell = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < poly.size(); ++i) newell += poly[i].cross(poly[(i + 1) % poly.size()]);
  return newell;
}

// Which sides of the plane x[axis] = c a surface polygon belongs to. The parts are the closures
// of the solid's open pieces, so a polygon only touching the plane from one side (along an edge
// or a vertex) does not belong to the other side, and a polygon lying in the plane belongs to the
// side whose solid it bounds (the side its outward normal points away from).
void polygon_sides(const Polygon& poly, int axis, double c, bool* left, bool* right) {
  *left = *right = false;
  for (const auto& v : poly) {
    const double s = v[axis] - c;
    if (s < -kOnPlane) *left = true;
    if (s > kOnPlane) *right = true;
  }
  if (!*left && !*right) {
    const Eigen::Vector3d newell = newell_normal(poly);
    *left = newell[axis] > 0;
    *right = newell[axis] < 0;
  }
}

// Search hulls use at most this many surface points of a part (evenly chosen polygons); the
// chosen split's parts get their exact hulls from all of them.
constexpr size_t kSearchPoints = 3000;
// Candidate planes through the part's own vertex coordinates, per axis (evenly chosen).
constexpr size_t kFeaturePlanes = 16;

class Decomposer {
 public:
  Decomposer(const TriangleMesh& mesh, const DecompositionOptions& options, double volume)
      : grid_(mesh, options.grid_cells), options_(options) {
    const double all = grid_.count(grid_.lower(), grid_.upper());
    // Cell counts calibrated to the exact volume (removes the grid's bias, not its noise).
    solid_per_cell_ = all > 0 ? volume / all : grid_.cell_volume();
    min_width_ = 2 * std::cbrt(grid_.cell_volume());
    feature_tolerance_ = 0.01 * volume;
  }

  const SolidGrid& grid() const { return grid_; }

  // The box corners where the box's own interior is inside the solid (tested a hair inside the
  // box: a corner on the solid's surface belongs to the part only from the solid's side).
  void add_inside_corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                          std::vector<Eigen::Vector3d>* points) const {
    const double hair = 1e-6 * min_width_;
    for (int m = 0; m < 8; ++m) {
      Eigen::Vector3d p, probe;
      for (int a = 0; a < 3; ++a) {
        const bool upper = (m >> a) & 1;
        p[a] = upper ? hi[a] : lo[a];
        probe[a] = upper ? p[a] - hair : p[a] + hair;
      }
      if (grid_.inside(probe)) points->push_back(p);
    }
  }

  double solid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    return solid_per_cell_ * grid_.count(lo, hi);
  }

  Part make_part(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                 std::vector<Polygon> polygons) const {
    Part part;
    part.lo = lo;
    part.hi = hi;
    part.polygons = std::move(polygons);
    std::vector<Eigen::Vector3d> points;
    add_inside_corners(lo, hi, &points);
    for (const auto& poly : part.polygons) points.insert(points.end(), poly.begin(), poly.end());
    part.hull = convex_hull(points);
    part.excess = std::max(0.0, part.hull.volume - solid(lo, hi));
    return part;
  }

  // The two halves of a part split by a plane x[axis] = c: their boxes (the part's box below and
  // above the plane) and their surfaces.
  struct SplitSurface {
    Eigen::Vector3d left_hi, right_lo;
    std::vector<Polygon> left, right;
  };

  // Splits every stride-th of `part`'s polygons (in order) by the plane x[axis] = c.
  static SplitSurface split_surface(const Part& part, int axis, double c, size_t stride) {
    SplitSurface out;
    out.left_hi = part.hi;
    out.right_lo = part.lo;
    out.left_hi[axis] = c;
    out.right_lo[axis] = c;
    for (size_t pi = 0; pi < part.polygons.size(); pi += stride) {
      const Polygon& poly = part.polygons[pi];
      bool to_left = false, to_right = false;
      polygon_sides(poly, axis, c, &to_left, &to_right);
      if (to_left) out.left.push_back(clip(poly, axis, c, 1.0));
      if (to_right) out.right.push_back(clip(poly, axis, c, -1.0));
    }
    return out;
  }

  // Excess of the two halves of `part` split by the plane x[axis] = c.
  double split_excess(const Part& part, int axis, double c) const {
    const size_t stride = std::max<size_t>(1, search_points(part) / kSearchPoints);
    const SplitSurface halves = split_surface(part, axis, c, stride);
    std::vector<Eigen::Vector3d> left, right;
    add_inside_corners(part.lo, halves.left_hi, &left);
    add_inside_corners(halves.right_lo, part.hi, &right);
    for (const Polygon& l : halves.left) left.insert(left.end(), l.begin(), l.end());
    for (const Polygon& r : halves.right) right.insert(right.end(), r.begin(), r.end());
    return std::max(0.0, convex_hull(left).volume - solid(part.lo, halves.left_hi)) +
           std::max(0.0, convex_hull(right).volume - solid(halves.right_lo, part.hi));
  }

  struct Candidate {
    double c = 0;
    bool feature = false;  // through vertices of the part's surface
  };

  // Candidate split coordinates along `axis`: evenly spaced, and through the part's walls facing
  // along the axis (where axis-aligned concavities end), at least min_width_ from the box's sides.
  std::vector<Candidate> candidates(const Part& part, int axis) const {
    const double lo = part.lo[axis] + min_width_, hi = part.hi[axis] - min_width_;
    std::vector<Candidate> out;
    if (!(hi > lo)) return out;
    const int k = options_.candidates_per_axis;
    for (int m = 1; m <= k; ++m) {
      out.push_back({part.lo[axis] + (part.hi[axis] - part.lo[axis]) * m / (k + 1), false});
    }
    // Walls: polygons facing along the axis. Without any (a turned shape), every vertex.
    std::vector<double> features;
    for (const auto& poly : part.polygons) {
      const Eigen::Vector3d newell = newell_normal(poly);
      const double c = poly.front()[axis];
      if (std::abs(newell[axis]) > 0.999 * newell.norm() && c > lo && c < hi) {
        features.push_back(c);
      }
    }
    if (features.empty()) {
      for (const auto& poly : part.polygons) {
        for (const auto& v : poly) {
          if (v[axis] > lo && v[axis] < hi) features.push_back(v[axis]);
        }
      }
    }
    std::sort(features.begin(), features.end());
    features.erase(std::unique(features.begin(), features.end(),
                               [this](double a, double b) { return b - a < 0.5 * min_width_; }),
                   features.end());
    const size_t step =
        std::max<size_t>(1, (features.size() + kFeaturePlanes - 1) / kFeaturePlanes);
    for (size_t i = 0; i < features.size(); i += step) out.push_back({features[i], true});
    out.erase(std::remove_if(out.begin(), out.end(),
                             [&](const Candidate& c) { return c.c < lo || c.c > hi; }),
              out.end());
    return out;
  }

  // Splits `part` at its best candidate plane; false when it cannot be split. The solid volumes
  // are estimates (a few tenths of a percent of noise per part), so among candidates whose excess
  // is within the noise of the best one, a plane through the part's own vertices wins: on
  // CAD-like shapes it is the exact cut that leaves no sliver of a wall behind.
  bool split(const Part& part, std::vector<Part>* children) const {
    struct Scored {
      int axis;
      Candidate candidate;
      double excess;
    };
    std::vector<Scored> scored;
    for (int axis = 0; axis < 3; ++axis) {
      for (const Candidate& c : candidates(part, axis)) {
        scored.push_back({axis, c, split_excess(part, axis, c.c)});
      }
    }
    if (scored.empty()) return false;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& s : scored) best = std::min(best, s.excess);
    const Scored* chosen = nullptr;
    for (const auto& s : scored) {
      if (s.excess == best && !chosen) chosen = &s;
    }
    const Scored* feature = nullptr;
    for (const auto& s : scored) {
      if (s.candidate.feature && s.excess <= best + feature_tolerance_ &&
          (!feature || s.excess < feature->excess)) {
        feature = &s;
      }
    }
    if (feature) chosen = feature;
    SplitSurface halves = split_surface(part, chosen->axis, chosen->candidate.c, 1);
    children->clear();
    children->push_back(make_part(part.lo, halves.left_hi, std::move(halves.left)));
    children->push_back(make_part(halves.right_lo, part.hi, std::move(halves.right)));
    return true;
  }

 private:
  static size_t search_points(const Part& part) {
    size_t n = 0;
    for (const auto& poly : part.polygons) n += poly.size();
    return n;
  }

  SolidGrid grid_;
  DecompositionOptions options_;
  double solid_per_cell_ = 0;
  double min_width_ = 0;
  double feature_tolerance_ = 0;
};

}  // namespace

Decomposition decompose_convex(const TriangleMesh& mesh, const DecompositionOptions& options) {
  Decomposition out;
  out.mesh_volume = mesh_volume(mesh);
  out.hull = convex_hull(mesh.vertices);
  if (!(out.mesh_volume > 0) || out.hull.volume <= 0 ||
      out.hull.volume - out.mesh_volume <= options.max_concavity * out.mesh_volume) {
    out.parts_volume = out.hull.volume;
    out.parts.push_back(out.hull);
    return out;
  }
  const Decomposer decomposer(mesh, options, out.mesh_volume);
  const SolidGrid& grid = decomposer.grid();
  std::vector<Polygon> surface;
  surface.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    surface.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  }
  std::vector<Part> parts;
  parts.push_back(decomposer.make_part(grid.lower(), grid.upper(), std::move(surface)));
  const double allowed = options.max_concavity * out.mesh_volume;
  std::vector<Part> children;
  while (static_cast<int>(parts.size()) < options.max_parts) {
    double total = 0;
    int worst = -1;
    for (size_t i = 0; i < parts.size(); ++i) {
      total += parts[i].excess;
      if (parts[i].splittable && (worst < 0 || parts[i].excess > parts[worst].excess)) {
        worst = static_cast<int>(i);
      }
    }
    if (total <= allowed || worst < 0) break;
    if (!decomposer.split(parts[worst], &children)) {
      parts[worst].splittable = false;
      continue;
    }
    parts.erase(parts.begin() + worst);
    for (Part& c : children) {
      if (c.hull.volume > 0) parts.push_back(std::move(c));
    }
  }
  for (Part& p : parts) {
    out.parts_volume += p.hull.volume;
    out.parts.push_back(std::move(p.hull));
  }
  if (out.parts.empty()) {  // cannot happen for a closed mesh; keep the object simulable anyway
    out.parts_volume = out.hull.volume;
    out.parts.push_back(out.hull);
  }
  return out;
}

}  // namespace graspcue::physics
