// The tactile sensor's surface model (docs/physics.md, "Touch and the tactile sensor"): faces of
// the convex hull, the face a fingertip touches (not Bullet's pseudo-normal at an edge), centres of
// mass.
#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "core/object.h"
#include "core/polygon.h"
#include "physics/convex_hull.h"
#include "physics/grasp_options.h"
#include "physics/object_surface.h"

namespace graspcue::physics {
namespace {

TEST(ObjectSurface, BoxHasSixFacesAndItsCentreOfMass) {
  const ObjectSurface s(*make_builtin_object("box"));
  EXPECT_EQ(s.faces().size(), 6u);  // coplanar triangles merged into faces
  EXPECT_NEAR((s.centre_of_mass() - Eigen::Vector3d(0, 0, 0.02)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(s.footprint_radius(), std::hypot(0.04, 0.025), 1e-9);
  EXPECT_NEAR(s.height(), 0.04, 1e-12);
}

TEST(ObjectSurface, TriangleFacesPointAt60_180_300) {
  const ObjectSurface s(*make_builtin_object("triangle"));
  ASSERT_EQ(s.faces().size(), 5u);
  int side = 0;
  for (const auto& f : s.faces()) {
    if (std::fabs(f.normal_out.z()) > 0.5) continue;
    const double a = wrap_deg(rad_to_deg(std::atan2(f.normal_out.y(), f.normal_out.x())));
    EXPECT_NEAR(dist_deg(a, 60.0, 120.0), 0.0, 1e-6);
    EXPECT_NEAR(f.offset, 0.06 / (2 * std::sqrt(3.0)), 1e-9);  // inradius
    ++side;
  }
  EXPECT_EQ(side, 3);
  EXPECT_NEAR((s.centre_of_mass() - Eigen::Vector3d(0, 0, 0.02)).norm(), 0.0, 1e-9);
}

TEST(ObjectSurface, TouchPicksTheFaceTheFingertipIsInFrontOf) {
  const ObjectSurface s(*make_builtin_object("box"));
  // A fingertip of radius 5 mm in front of the +x face, near the corner with the +y face.
  const Eigen::Vector3d tip(0.045, 0.022, 0.02);
  const SurfaceContact c = s.touch(Eigen::Vector3d(0.0401, 0.022, 0.02), tip);
  EXPECT_NEAR((c.normal_out - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(c.position.x(), 0.04, 1e-12);  // projected onto the face plane
  EXPECT_NEAR(c.position.y(), 0.022, 1e-12);
  // Touching the vertical edge itself from a direction 30 deg off +x: still the +x face, whatever
  // the pseudo-normal in between would be; 60 deg off: the +y face.
  const Eigen::Vector3d edge(0.04, 0.025, 0.02);
  const auto dir = [](double deg) {
    return Eigen::Vector3d(std::cos(deg_to_rad(deg)), std::sin(deg_to_rad(deg)), 0);
  };
  EXPECT_NEAR(s.touch(edge, edge + 0.005 * dir(30)).normal_out.x(), 1.0, 1e-9);
  EXPECT_NEAR(s.touch(edge, edge + 0.005 * dir(60)).normal_out.y(), 1.0, 1e-9);
}

TEST(ObjectSurface, CylinderNormalsAreExactlyRadial) {
  const ObjectSurface s(*make_builtin_object("cylinder"));
  EXPECT_TRUE(s.is_cylinder());
  for (double deg : {0.0, 2.8, 45.0, 123.4, 271.0}) {
    const Eigen::Vector3d dir(std::cos(deg_to_rad(deg)), std::sin(deg_to_rad(deg)), 0);
    const SurfaceContact c = s.touch(0.0249 * dir + Eigen::Vector3d(0, 0, 0.02),
                                     0.030 * dir + Eigen::Vector3d(0, 0, 0.02));
    EXPECT_NEAR((c.normal_out - dir).norm(), 0.0, 1e-12);
    EXPECT_NEAR((c.position - (0.025 * dir + Eigen::Vector3d(0, 0, 0.02))).norm(), 0.0, 1e-12);
  }
}

TEST(ObjectSurface, ExtrudedBuiltinsAreTheirConvexPartsWithTheirMassProperties) {
  for (const char* name : {"l_block", "t_block", "hammer", "arc"}) {
    SCOPED_TRACE(name);
    const ObjectPtr o = make_builtin_object(name);
    const ObjectSurface s(*o);
    ASSERT_EQ(s.parts().size(), o->parts.size());
    double volume = 0;
    for (size_t i = 0; i < s.parts().size(); ++i) {
      const ConvexHull& part = s.parts()[i];
      // Convex: the hull of the part's corners is no larger than the part's own prism.
      EXPECT_NEAR(part.volume, polygon_signed_area(o->parts[i].polygon) * o->height(), 1e-15);
      for (const auto& v : part.vertices) EXPECT_LE(part.plane_distance(v), 1e-12);
      volume += part.volume;
    }
    // The parts tile the object: their volumes add up to the mesh's.
    EXPECT_NEAR(volume, mesh_volume(o->mesh), 1e-15);
    const MassProperties mp = prism_mass_properties(o->parts, o->height());
    EXPECT_NEAR((s.centre_of_mass() - mp.centre_of_mass).norm(), 0.0, 1e-15);
    ASSERT_TRUE(s.inertia().has_value());
    EXPECT_NEAR((*s.inertia() - mp.inertia_kg_m2).norm(), 0.0, 1e-15);
    EXPECT_NEAR(s.height(), o->height(), 1e-15);
  }
  // The hammer's centre of mass lies 2.79 cm from its footprint's centroid towards the head.
  const ObjectSurface hammer(*make_builtin_object("hammer"));
  EXPECT_NEAR(hammer.centre_of_mass().x(), 0.1312 - (28 * 0.07 + 18 * 0.155) / 46, 1e-9);
  // The box keeps Bullet's own inertia.
  EXPECT_FALSE(ObjectSurface(*make_builtin_object("box")).inertia().has_value());
}

TEST(ObjectSurface, ConfiguredPolygonsFitTheHandsReach) {
  // core/polygon.h's limit is the hand's reach less the default fingertip radius and clearance.
  const GraspOptions o;
  EXPECT_NEAR(PolygonLimits{}.max_radius_m, kHandReachM - o.fingertip_radius_m - o.open_clearance_m,
              1e-15);
}

TEST(ObjectSurface, FlatMeshIsRejected) {
  ObjectModel flat;
  flat.kind = ShapeKind::kMesh;
  flat.mesh.vertices = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0.01, 0.01, 0}};
  flat.mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_THROW(ObjectSurface{flat}, std::invalid_argument);
}

}  // namespace
}  // namespace graspcue::physics
