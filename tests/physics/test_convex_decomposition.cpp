// Convex hulls, mesh volumes and the convex decomposition of far-from-convex meshes: known
// volumes, exact coverage of the solid (every point of the solid is in a part, no point of a
// notch is), determinism, and grasps of a U-shaped mesh whose contacts reach the notch's floor,
// where a hull-only simulation could never touch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/object.h"
#include "physics/convex_hull.h"
#include "physics/grasp.h"
#include "physics/object_surface.h"
#include "tests/support/cell_solid.h"

namespace graspcue::physics {
namespace {

using graspcue::testing::cell_solid;
using graspcue::testing::u_block_mesh;

bool in_any_part(const Decomposition& d, const Eigen::Vector3d& p, double tol) {
  for (const auto& part : d.parts) {
    if (part.plane_distance(p) <= tol) return true;
  }
  return false;
}

TEST(ConvexHull, CubeVolumeCentroidAndPlaneDistance) {
  const TriangleMesh cube = cell_solid({"#"}, 1, 0.05);
  const ConvexHull hull = convex_hull(cube.vertices);
  EXPECT_NEAR(hull.volume, 0.05 * 0.05 * 0.05, 1e-12);
  EXPECT_NEAR((hull.centroid - Eigen::Vector3d(0.025, 0.025, 0.025)).norm(), 0, 1e-9);
  EXPECT_EQ(hull.faces.size(), 6u);
  EXPECT_NEAR(hull.plane_distance(Eigen::Vector3d(0.025, 0.025, 0.025)), -0.025, 1e-9);
  EXPECT_NEAR(hull.plane_distance(Eigen::Vector3d(0.08, 0.025, 0.025)), 0.03, 1e-9);
  // Flat or too few points: no volume.
  EXPECT_EQ(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).volume, 0);
  EXPECT_EQ(convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}).volume, 0);
}

TEST(ConvexHull, MeshVolumeOfCellSolids) {
  EXPECT_NEAR(mesh_volume(cell_solid({"###", "#.."}, 2, 0.01)), 8e-6, 1e-15);
  EXPECT_NEAR(mesh_volume(cell_solid({"#.#", "###"}, 1, 0.02, 33.0)), 5 * 8e-6, 1e-15);
}

TEST(ConvexDecomposition, ConvexMeshIsOnePartItsHull) {
  const TriangleMesh slab = cell_solid({"####", "####"}, 2, 0.01, 17.0);
  const Decomposition d = decompose_convex(slab);
  ASSERT_EQ(d.parts.size(), 1u);
  EXPECT_NEAR(d.parts_volume, d.mesh_volume, 1e-12);
  EXPECT_NEAR(d.mesh_volume, 16e-6, 1e-15);
}

// Points on a lattice through the cells: those in filled cells must be covered by a part, those
// in empty cells inside the overall box must not (the parts are exact hulls of solid pieces).
void expect_exact_coverage(const std::vector<std::string>& rows, int layers, double edge,
                           const Decomposition& d) {
  int covered = 0, excluded = 0;
  for (size_t j = 0; j < rows.size(); ++j) {
    for (size_t i = 0; i < rows[j].size(); ++i) {
      for (int k = 0; k < layers; ++k) {
        for (double f : {0.2, 0.5, 0.8}) {
          const Eigen::Vector3d p((i + f) * edge, (j + 1 - f) * edge, (k + f) * edge);
          if (rows[j][i] == '#') {
            EXPECT_TRUE(in_any_part(d, p, 1e-9)) << "solid point " << p.transpose();
            ++covered;
          } else {
            EXPECT_FALSE(in_any_part(d, p, 0.1 * edge)) << "notch point " << p.transpose();
            ++excluded;
          }
        }
      }
    }
  }
  EXPECT_GT(covered, 0);
  EXPECT_GT(excluded, 0);
}

TEST(ConvexDecomposition, LShapeSplitsIntoItsTwoBars) {
  const std::vector<std::string> rows = {"####", "#...", "#...", "#..."};
  const TriangleMesh l = cell_solid(rows, 2, 0.02);
  const Decomposition d = decompose_convex(l);
  EXPECT_NEAR(d.mesh_volume, 7 * 2 * 8e-6, 1e-12);
  EXPECT_GT(d.hull.volume, 1.5 * d.mesh_volume);  // far from convex
  EXPECT_GE(d.parts.size(), 2u);
  EXPECT_LE(d.parts.size(), 4u);
  // The cut lies on a cell boundary, so the parts are exactly the solid.
  EXPECT_NEAR(d.parts_volume, d.mesh_volume, 1e-9);
  expect_exact_coverage(rows, 2, 0.02, d);
}

TEST(ConvexDecomposition, UAndHShapesAreCoveredExactly) {
  for (const auto& rows : std::vector<std::vector<std::string>>{
           {"#...#", "#...#", "#####"},
           {"#..#", "####", "#..#", "#..#"},
       }) {
    const Decomposition d = decompose_convex(cell_solid(rows, 2, 0.015));
    EXPECT_GE(d.parts.size(), 3u);
    EXPECT_LE(d.parts_volume, 1.04 * d.mesh_volume);
    EXPECT_GE(d.parts_volume, d.mesh_volume * (1 - 1e-9));
    expect_exact_coverage(rows, 2, 0.015, d);
  }
}

TEST(ConvexDecomposition, TurnedShapeMeetsTheConcavityBound) {
  // Turned 30 degrees the walls are no longer on the split grid: parts are hulls of box pieces of
  // the solid, so they may exceed it, but by no more than max_concavity in all.
  const TriangleMesh u = cell_solid({"#...#", "#...#", "#####"}, 2, 0.015, 30.0);
  DecompositionOptions options;
  const Decomposition d = decompose_convex(u, options);
  EXPECT_LT(static_cast<int>(d.parts.size()), options.max_parts);
  EXPECT_LE(d.parts_volume, (1 + options.max_concavity) * d.mesh_volume);
  EXPECT_GE(d.parts_volume, d.mesh_volume * (1 - 1e-9));
  // The middle of the notch (cell (2, 1) before turning) is in no part.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const double x = 2.5 * 0.015, y = 1.5 * 0.015;
  EXPECT_FALSE(in_any_part(d, Eigen::Vector3d(c * x - s * y, s * x + c * y, 0.015), 0.003));
  // Deterministic.
  const Decomposition again = decompose_convex(u, options);
  ASSERT_EQ(again.parts.size(), d.parts.size());
  for (size_t i = 0; i < d.parts.size(); ++i)
    EXPECT_EQ(again.parts[i].vertices, d.parts[i].vertices);
}

TEST(ConvexDecomposition, RandomCellSolidsAreCoveredWithinTheBound) {
  // Random blobs of cells (some touching only along an edge), straight and turned: every point of
  // the solid lies in a part, and the parts meet the concavity bound unless they ran out of parts.
  std::mt19937 rng(7);
  const DecompositionOptions options;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<std::string> rows(4, std::string(5, '.'));
    for (auto& row : rows) {
      for (char& c : row) c = (rng() % 100) < 60 ? '#' : '.';
    }
    rows[0][0] = '#';
    const double yaw = (trial % 3) * 25.0;
    const TriangleMesh mesh = cell_solid(rows, 2, 0.01, yaw);
    const Decomposition d = decompose_convex(mesh, options);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_FALSE(d.parts.empty());
    EXPECT_GE(d.parts_volume, d.mesh_volume * (1 - 1e-9));
    if (static_cast<int>(d.parts.size()) < options.max_parts) {
      EXPECT_LE(d.parts_volume, (1 + options.max_concavity) * d.mesh_volume + 1e-12);
    }
    const double c = std::cos(yaw * M_PI / 180), s = std::sin(yaw * M_PI / 180);
    for (int j = 0; j < 4; ++j) {
      for (int i = 0; i < 5; ++i) {
        if (rows[j][i] != '#') continue;
        for (double f : {0.25, 0.75}) {
          const double x = (i + f) * 0.01, y = (j + 1 - f) * 0.01;
          const Eigen::Vector3d p(c * x - s * y, s * x + c * y, f * 0.02);
          EXPECT_TRUE(in_any_part(d, p, 1e-9)) << p.transpose();
        }
      }
    }
  }
}

TEST(ObjectSurfaceParts, DecomposedMeshHasPartsAndTheirCentreOfMass) {
  auto u = std::make_shared<ObjectModel>();
  u->kind = ShapeKind::kMesh;
  u->name = "u.obj";
  // U opening towards +y, 8 x 3 cells of 1 cm, 3 cells high.
  u->mesh = cell_solid({"########", "##....##", "##....##"}, 3, 0.01);
  const ObjectSurface surface(*u);
  EXPECT_GE(surface.parts().size(), 3u);
  // Centre of mass of the solid: cells counted by hand (rows from y = 0: 8 + 4 + 4 cells).
  const double e = 0.01;
  const double mx = 4.0 * e;
  const double my = (8 * 0.5 + 4 * 1.5 + 4 * 2.5) * e / 16;
  EXPECT_NEAR(surface.centre_of_mass().x(), mx, 1e-6);
  EXPECT_NEAR(surface.centre_of_mass().y(), my, 1e-6);
  EXPECT_NEAR(surface.centre_of_mass().z(), 1.5 * e, 1e-6);
  // A fingertip in the notch, in front of the floor's inner face (y = 1 cell): that face.
  const Eigen::Vector3d tip(4 * e, 1.8 * e, 1.5 * e);
  const SurfaceContact sc = surface.touch(Eigen::Vector3d(4 * e, 1.0 * e, 1.5 * e), tip);
  EXPECT_NEAR(sc.normal_out.y(), 1.0, 1e-9);
  EXPECT_NEAR(sc.position.y(), 1.0 * e, 1e-9);
  // The same tip against the hull alone would see the hull's face across the opening.
  const ConvexHull hull = convex_hull(u->mesh.vertices);
  EXPECT_LT(hull.plane_distance(tip), 0);
}

// The U block (tests/support/cell_solid.h: 6 x 5 cm, 3 cm high, its notch's floor at y = +0.5 cm
// and the hull's face across the notch at y = +2.5 cm) as a mesh object of 600 kg/m^3.
ObjectPtr u_block() {
  auto u = std::make_shared<ObjectModel>();
  u->kind = ShapeKind::kMesh;
  u->name = "u_block.obj";
  u->mesh = u_block_mesh();
  u->size = Eigen::Vector3d(0.06, 0.05, 0.03);
  u->mass_kg = mesh_volume(u->mesh) * 600.0;
  u->friction = 0.5;
  return u;
}

double distance_to_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Minimum over the face interior (when p projects inside) and the three edges.
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d q = p - n.dot(p - a) * n;
  const auto side = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return (v - u).cross(q - u).dot(n) >= 0;
  };
  if (side(a, b) && side(b, c) && side(c, a)) return std::abs(n.dot(p - a));
  const auto seg = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const double t = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    return (p - (u + t * (v - u))).norm();
  };
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    best = std::min(best, distance_to_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                               mesh.vertices[t[2]]));
  }
  return best;
}

TEST(GraspDecomposedMesh, UBlockThumbReachesTheNotchFloor) {
  const ObjectPtr u = u_block();
  EXPECT_NEAR(u->mass_kg, (0.06 * 0.03 + 2 * 0.015 * 0.02) * 0.03 * 600.0, 1e-9);
  const auto surface = build_object_surface(*u);  // once, for every grasp below
  EXPECT_GE(surface->parts().size(), 3u);
  // Thumb towards +y: it comes down the notch; finger 1 meets the base's outer face (y = -2.5 cm).
  GraspRequest req;
  req.object = u;
  req.fingers = 2;
  req.initial_orientation_deg = 90.0;
  const GraspResult built_here = run_grasp(req, GraspOptions{});  // surface built for the call
  req.surface = surface;
  const GraspResult r = run_grasp(req, GraspOptions{});
  EXPECT_EQ(r.sim_steps, built_here.sim_steps);  // the same surface either way
  EXPECT_EQ(r.final_orientation_deg, built_here.final_orientation_deg);
  ASSERT_EQ(r.contacts.size(), 2u);
  EXPECT_TRUE(r.stable);
  ASSERT_TRUE(r.mu0.has_value());
  EXPECT_LT(*r.mu0, 0.1);
  EXPECT_NEAR(r.contacts[0].position.y(), 0.005, 0.002);  // the notch floor, not the hull's 0.025
  EXPECT_NEAR(r.contacts[1].position.y(), -0.025, 0.002);
  // From other starts too, every final contact lies on the real surface.
  for (double start : {0.0, 45.0, 90.0, 135.0, 200.0, 300.0}) {
    req.initial_orientation_deg = start;
    const GraspResult g = run_grasp(req, GraspOptions{});
    for (const auto& c : g.contacts) {
      EXPECT_LT(distance_to_mesh(u->mesh, c.position), 0.002)
          << "start " << start << " finger " << c.finger << " at " << c.position.transpose();
    }
  }
}

}  // namespace
}  // namespace graspcue::physics
