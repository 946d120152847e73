#pragma once
// Test and benchmark support: closed meshes made of filled cubic cells (L, U, H shapes...), whose
// volume, centre of mass and concavities are known by counting cells.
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

}  // namespace graspcue::testing
