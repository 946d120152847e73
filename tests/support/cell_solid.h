#pragma once
// Test and benchmark support: closed meshes made of filled cubic cells (L, U, H shapes...), whose
// volume, centre of mass and concavities are known by counting cells.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/object.h"

namespace graspcue::testing {

// A solid made of filled cubic cells (cell edge `edge` metres, rows listed from y = 0 upwards,
// '#' filled), `layers` cells high, turned `yaw_deg` about z. Its surface is every cell face
// between a filled and an empty cell, wound counterclockwise seen from outside, vertices welded.
inline TriangleMesh cell_solid(const std::vector<std::string>& rows, int layers, double edge,
                               double yaw_deg = 0) {
  const int ny = static_cast<int>(rows.size());
  const int nx = static_cast<int>(rows.front().size());
  auto filled = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < layers && rows[j][i] == '#';
  };
  TriangleMesh mesh;
  std::map<std::tuple<int, int, int>, int> index;
  const double c = std::cos(yaw_deg * M_PI / 180), s = std::sin(yaw_deg * M_PI / 180);
  auto vertex = [&](int i, int j, int k) {
    auto [it, inserted] = index.try_emplace({i, j, k}, static_cast<int>(mesh.vertices.size()));
    if (inserted) {
      const double x = i * edge, y = j * edge;
      mesh.vertices.emplace_back(c * x - s * y, s * x + c * y, k * edge);
    }
    return it->second;
  };
  const int dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      for (int k = 0; k < layers; ++k) {
        if (!filled(i, j, k)) continue;
        for (const auto& d : dirs) {
          if (filled(i + d[0], j + d[1], k + d[2])) continue;
          const int axis = d[0] != 0 ? 0 : (d[1] != 0 ? 1 : 2);
          const int sign = d[0] + d[1] + d[2];
          const int u = (axis + 1) % 3, w = (axis + 2) % 3;
          std::array<int, 3> base = {i, j, k};
          if (sign > 0) base[axis] += 1;
          std::array<int, 3> q[4];
          for (int m = 0; m < 4; ++m) {
            q[m] = base;
            q[m][u] += (m == 1 || m == 2);
            q[m][w] += (m >= 2);
          }
          // (u, w, axis) is right-handed: u x w = +axis.
          int id[4];
          for (int m = 0; m < 4; ++m) id[m] = vertex(q[m][0], q[m][1], q[m][2]);
          if (sign > 0) {
            mesh.triangles.push_back({id[0], id[1], id[2]});
            mesh.triangles.push_back({id[0], id[2], id[3]});
          } else {
            mesh.triangles.push_back({id[0], id[2], id[1]});
            mesh.triangles.push_back({id[0], id[3], id[2]});
          }
        }
      }
    }
  }
  return mesh;
}

// A U-shaped block (6 x 5 cm, 3 cm high): a 6 x 3 cm base and two 1.5 cm arms towards +y,
// centred on its footprint like every object. The notch between the arms is 3 cm wide and its
// floor lies at y = +0.5 cm; the convex hull closes the notch at y = +2.5 cm. Built from 4 x 3
// cells of 1/r cm per side (r = cells_per_cm, r^2 times the triangles of r = 1), 3 cm high, then
// stretched to 6 x 5 cm (x by 1.5; y: the rows of the base to 3 cm, those of the arms' ends to
// 2 cm), and turned `yaw_deg` about z.
inline TriangleMesh u_block_mesh(int cells_per_cm = 1, double yaw_deg = 0) {
  const int r = cells_per_cm;
  std::vector<std::string> rows;
  for (int j = 0; j < 3 * r; ++j) {
    std::string row(4 * r, '#');
    if (j >= 2 * r) std::fill(row.begin() + r, row.end() - r, '.');
    rows.push_back(row);
  }
  TriangleMesh mesh = cell_solid(rows, 3 * r, 0.01 / r);
  const double c = std::cos(yaw_deg * M_PI / 180), s = std::sin(yaw_deg * M_PI / 180);
  for (auto& v : mesh.vertices) {
    const double x = v.x() * 1.5 - 0.03;
    const double y = (v.y() <= 0.02 + 1e-12 ? v.y() * 1.5 : 0.03 + (v.y() - 0.02) * 2.0) - 0.025;
    v = Eigen::Vector3d(c * x - s * y, s * x + c * y, v.z());
  }
  return mesh;
}

}  // namespace graspcue::testing
