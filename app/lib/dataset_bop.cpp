// The BOP pieces of `graspcue dataset` (docs/datasets.md, "BOP"): the model frame and the pose of
// an object in the camera, the models as PLY in millimetres, models_info.json (extents, diameter,
// symmetries found on the mesh), and the camera entries.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/lib/dataset.h"
#include "core/angles.h"

namespace graspcue::app {
using nlohmann::json;

namespace {

using Mat3 = std::array<double, 9>;  // row-major

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
    }
  }
  return c;
}

Mat3 rot_z(double deg) {
  const double a = deg_to_rad(deg), c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// A rotation entry snapped to the exact 0 and +-1 it stands for (cos 90 is 6e-17, not 0), so
// the symmetries read as they are meant.
double snap(double x) {
  for (double v : {0.0, 1.0, -1.0, 0.5, -0.5}) {
    if (std::fabs(x - v) < 1e-12) return v;
  }
  return x;
}

std::string ply_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", x);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos) s = "0.000000";  // no "-0.000000"
  return s;
}

// The 24 rotations of the cube (permutations of the axes with signs, determinant +1), which
// hold every rotation symmetry of a box or cube.
std::vector<Mat3> cube_rotations() {
  std::vector<Mat3> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Mat3 m{};
      for (int r = 0; r < 3; ++r) m[3 * r + p[r]] = (signs >> r & 1) ? -1.0 : 1.0;
      const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                         m[2] * (m[3] * m[7] - m[4] * m[6]);
      if (det > 0) out.push_back(m);
    }
  }
  return out;
}

bool same_rotation(const Mat3& a, const Mat3& b) {
  for (int k = 0; k < 9; ++k) {
    if (std::fabs(a[k] - b[k]) > 1e-9) return false;
  }
  return true;
}

// Whether p -> R (p - c) + c maps the vertex set onto itself (within 1 um). For the convex
// built-ins the vertices determine the solid, so this is the solid's symmetry.
bool maps_vertices_onto_themselves(const std::vector<Eigen::Vector3d>& v, const Mat3& r,
                                   const Eigen::Vector3d& c) {
  for (const auto& p : v) {
    const Eigen::Vector3d d = p - c;
    const Eigen::Vector3d q(r[0] * d.x() + r[1] * d.y() + r[2] * d.z() + c.x(),
                            r[3] * d.x() + r[4] * d.y() + r[5] * d.z() + c.y(),
                            r[6] * d.x() + r[7] * d.y() + r[8] * d.z() + c.z());
    bool found = false;
    for (const auto& w : v) {
      if ((w - q).norm() < 1e-6) {
        found = true;
        break;
      }
    }
    if (!found) return false;
  }
  return true;
}

}  // namespace

Eigen::Vector3d bop_model_origin(const ObjectModel& object) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& v : object.mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return 0.5 * (lo + hi);
}

BopPose bop_model_to_camera(const render::Camera& camera, const ObjectModel& object,
                            const Pose2D& pose) {
  // World from model: the object's yaw, and the model origin (its box centre, at half its height
  // above the table) carried to the pose.
  const Mat3 r_w = rot_z(pose.yaw_deg);
  const Eigen::Vector3d o = bop_model_origin(object);
  const double world[3] = {pose.x + r_w[0] * o.x() + r_w[1] * o.y(),
                           pose.y + r_w[3] * o.x() + r_w[4] * o.y(), o.z()};
  BopPose p;
  p.r = mul(camera.r_w2c, r_w);
  double c[3];
  camera.to_camera(world[0], world[1], world[2], c);
  for (int k = 0; k < 3; ++k) p.t_mm[k] = 1000.0 * c[k];
  return p;
}

std::string bop_model_ply(const ObjectModel& object) {
  // Every triangle with its own three vertices and its face normal: the built-ins are flat-faced,
  // so shared vertices would blur their normals across edges.
  const Eigen::Vector3d o = bop_model_origin(object);
  const auto& m = object.mesh;
  std::string body;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (const Eigen::Vector3d& p : {a, b, c}) {
      const Eigen::Vector3d q = 1000.0 * (p - o);
      body += ply_number(q.x()) + " " + ply_number(q.y()) + " " + ply_number(q.z()) + " " +
              ply_number(n.x()) + " " + ply_number(n.y()) + " " + ply_number(n.z()) + "\n";
    }
  }
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    body += "3 " + std::to_string(3 * i) + " " + std::to_string(3 * i + 1) + " " +
            std::to_string(3 * i + 2) + "\n";
  }
  std::string head = "ply\nformat ascii 1.0\ncomment graspcue object " + object.name +
                     ", millimetres, BOP model frame (docs/datasets.md)\n";
  head += "element vertex " + std::to_string(3 * m.triangles.size()) + "\n";
  head += "property float x\nproperty float y\nproperty float z\n";
  head += "property float nx\nproperty float ny\nproperty float nz\n";
  head += "element face " + std::to_string(m.triangles.size()) + "\n";
  head += "property list uchar int vertex_indices\nend_header\n";
  return head + body;
}

json bop_model_info(const ObjectModel& object) {
  const Eigen::Vector3d o = bop_model_origin(object);
  std::vector<Eigen::Vector3d> v;  // model frame, metres
  for (const auto& p : object.mesh.vertices) v.push_back(p - o);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double diameter = 0;  // the largest distance between two vertices (BOP's definition)
  for (size_t i = 0; i < v.size(); ++i) {
    for (size_t j = i + 1; j < v.size(); ++j) diameter = std::max(diameter, (v[i] - v[j]).norm());
  }
  json info;
  info["diameter"] = 1000.0 * diameter;
  info["min_x"] = 1000.0 * lo.x();
  info["min_y"] = 1000.0 * lo.y();
  info["min_z"] = 1000.0 * lo.z();
  info["size_x"] = 1000.0 * (hi.x() - lo.x());
  info["size_y"] = 1000.0 * (hi.y() - lo.y());
  info["size_z"] = 1000.0 * (hi.z() - lo.z());

  // Symmetries, known only for the convex built-ins (whose vertices determine the solid): the
  // candidates turn about the vertical axis through the vertices' mean and flip about horizontal
  // axes at half height; each is kept when the mesh maps onto itself. The cylinder's turns are
  // one continuous symmetry, so only its flips are listed as discrete ones.
  const bool convex_builtin = object.kind == ShapeKind::kBox || object.kind == ShapeKind::kCube ||
                              object.kind == ShapeKind::kTriangle ||
                              object.kind == ShapeKind::kCylinder;
  json discrete = json::array(), continuous = json::array();
  if (convex_builtin) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : v) c += p;
    c /= static_cast<double>(v.size());
    c.z() = 0.5 * (lo.z() + hi.z());
    std::vector<Mat3> candidates;
    const Mat3 flip_x = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    const bool cylinder = object.kind == ShapeKind::kCylinder;
    for (int k = 0; k < 24; ++k) {
      if (!cylinder) candidates.push_back(rot_z(15.0 * k));
      if (!cylinder || k == 0) candidates.push_back(mul(rot_z(15.0 * k), flip_x));
    }
    if (!cylinder) {
      for (const Mat3& r : cube_rotations()) candidates.push_back(r);
    }
    std::vector<Mat3> kept;
    const Mat3 identity = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (Mat3 r : candidates) {
      for (double& x : r) x = snap(x);
      if (same_rotation(r, identity)) continue;
      if (std::any_of(kept.begin(), kept.end(), [&](const Mat3& k) { return same_rotation(k, r); }))
        continue;
      if (!maps_vertices_onto_themselves(v, r, c)) continue;
      kept.push_back(r);
      // As a 4 x 4 row-major transform of model points (mm): R p + (c - R c).
      json m = json::array();
      for (int row = 0; row < 3; ++row) {
        const double t =
            c[row] - (r[3 * row] * c.x() + r[3 * row + 1] * c.y() + r[3 * row + 2] * c.z());
        for (int col = 0; col < 3; ++col) m.push_back(r[3 * row + col]);
        m.push_back(snap(1000.0 * t));
      }
      for (double x : {0.0, 0.0, 0.0, 1.0}) m.push_back(x);
      discrete.push_back(std::move(m));
    }
    if (cylinder) {
      continuous.push_back(
          {{"axis", {0, 0, 1}}, {"offset", {snap(1000.0 * c.x()), snap(1000.0 * c.y()), 0}}});
    }
  }
  info["symmetries_discrete"] = std::move(discrete);
  info["symmetries_continuous"] = std::move(continuous);
  return info;
}

std::array<double, 9> camera_matrix(const render::Camera& camera) {
  return {camera.focal_px, 0, camera.cx, 0, camera.focal_px, camera.cy, 0, 0, 1};
}

}  // namespace graspcue::app
