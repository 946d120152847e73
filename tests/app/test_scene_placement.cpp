// Several objects per scene (app/lib/scene_placement.h, docs/datasets.md): footprints, the exact
// separation test with a gap, and the seeded placement (gaps of at least 2 mm for every pair,
// whole outlines in view, the same poses for the same seed, the slot order, and the error when the
// objects do not fit).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/lib/scene_placement.h"
#include "core/errors.h"
#include "core/object.h"
#include "core/rng.h"
#include "physics/object_surface.h"

namespace graspcue::app {
namespace {

Polygon2 square(double x0, double y0, double side) {
  return {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
}

// Our own distance of two disjoint polygons: points every 0.2 mm along each outline (its
// vertices included), each against every edge of the other outline.
double outline_distance(const Polygon2& a, const Polygon2& b) {
  auto to_segment = [](const Eigen::Vector2d& p, const Eigen::Vector2d& u,
                       const Eigen::Vector2d& v) {
    const Eigen::Vector2d e = v - u;
    const double t = std::clamp((p - u).dot(e) / e.squaredNorm(), 0.0, 1.0);
    return (p - (u + t * e)).norm();
  };
  auto one_way = [&](const Polygon2& p, const Polygon2& q) {
    double best = 1e9;
    for (size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d& u = p[i];
      const Eigen::Vector2d& v = p[(i + 1) % p.size()];
      const int steps = std::max(1, static_cast<int>((v - u).norm() / 2e-4));
      for (int k = 0; k < steps; ++k) {
        const Eigen::Vector2d x = u + (v - u) * (static_cast<double>(k) / steps);
        for (size_t j = 0; j < q.size(); ++j) {
          best = std::min(best, to_segment(x, q[j], q[(j + 1) % q.size()]));
        }
      }
    }
    return best;
  };
  return std::min(one_way(a, b), one_way(b, a));
}

bool inside_convex(const Polygon2& poly, const Eigen::Vector2d& p) {
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i], d = p - poly[i];
    if (e.x() * d.y() - e.y() * d.x() < 0) return false;
  }
  return true;
}

std::vector<ObjectPtr> builtins(const std::vector<std::string>& names) {
  std::vector<ObjectPtr> out;
  for (const std::string& n : names) out.push_back(make_builtin_object(n));
  return out;
}

std::vector<SurfacePtr> surfaces_of(const std::vector<ObjectPtr>& objects) {
  std::vector<SurfacePtr> out;
  for (const ObjectPtr& o : objects) out.push_back(physics::build_object_surface(*o));
  return out;
}

std::vector<std::vector<PlacedSlot>> place_all(const ExperimentConfig& config,
                                               const std::vector<Scene>& scenes,
                                               const std::vector<ObjectPtr>& objects) {
  return place_scenes(config, scenes, objects, surfaces_of(objects));
}

TEST(ScenePlacement, FootprintIsTheConvexHullOfTheVertices) {
  const Polygon2 box = object_footprint(*make_builtin_object("box"));
  ASSERT_EQ(box.size(), 4u);  // 0.08 x 0.05, counterclockwise
  EXPECT_NEAR(polygon_signed_area(box), 0.08 * 0.05, 1e-12);
  const Polygon2 tri = object_footprint(*make_builtin_object("triangle"));
  EXPECT_EQ(tri.size(), 3u);
  EXPECT_NEAR(polygon_signed_area(tri), std::sqrt(3.0) / 4 * 0.06 * 0.06, 1e-9);
  // The L block's footprint is not convex: its hull is larger than it.
  const ObjectPtr l_block = make_builtin_object("l_block");
  EXPECT_GT(polygon_signed_area(object_footprint(*l_block)),
            polygon_signed_area(l_block->footprint) + 1e-6);
  EXPECT_TRUE(polygon_is_convex(object_footprint(*l_block)));
}

TEST(ScenePlacement, SeparationIsExactWithTheGap) {
  const Polygon2 a = square(0, 0, 1);
  // Side by side: the gap along x.
  EXPECT_TRUE(convex_polygons_apart(a, square(1.0021, 0.3, 1), 0.002));
  EXPECT_FALSE(convex_polygons_apart(a, square(1.0019, 0.3, 1), 0.002));
  EXPECT_FALSE(convex_polygons_apart(a, square(0.5, 0.5, 1), 0.002));  // overlapping
  EXPECT_FALSE(convex_polygons_apart(a, square(0.2, 0.2, 0.1), 0.0));  // one inside the other
  // Corner to corner along the diagonal, 2.5 mm apart: no edge normal shows more than
  // 2.5 / sqrt(2) = 1.77 mm, yet the polygons are 2.5 mm apart.
  const double s = 0.0025 / std::sqrt(2.0);
  EXPECT_NEAR(convex_polygon_distance(a, square(1 + s, 1 + s, 1)), 0.0025, 1e-12);
  EXPECT_TRUE(convex_polygons_apart(a, square(1 + s, 1 + s, 1), 0.002));
  const double t = 0.0015 / std::sqrt(2.0);
  EXPECT_FALSE(convex_polygons_apart(a, square(1 + t, 1 + t, 1), 0.002));
}

TEST(ScenePlacement, GapsOfAtLeastTwoMillimetresForAllPairsOverManySeeds) {
  const std::vector<PlacementObject> objects =
      placement_objects(builtins({"box", "triangle", "cylinder", "l_block"}));
  const VisibleTable table{render::RenderOptions{}};
  double smallest = 1e9;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    for (int image = 0; image < 4; ++image) {
      const std::vector<PlacedSlot> slots =
          place_objects(objects, table, image % 4, 4, seed, image);
      ASSERT_EQ(slots.size(), 4u);
      for (size_t i = 0; i < slots.size(); ++i) {
        const Polygon2 pi = posed_polygon(
            objects[static_cast<size_t>(slots[i].object_index)].footprint, slots[i].pose);
        for (size_t j = 0; j < i; ++j) {
          const Polygon2 pj = posed_polygon(
              objects[static_cast<size_t>(slots[j].object_index)].footprint, slots[j].pose);
          for (const auto& v : pi) ASSERT_FALSE(inside_convex(pj, v)) << seed << " " << image;
          for (const auto& v : pj) ASSERT_FALSE(inside_convex(pi, v)) << seed << " " << image;
          const double d = outline_distance(pi, pj);
          EXPECT_GE(d, 0.002) << "seed " << seed << " image " << image << " pair " << i << j;
          smallest = std::min(smallest, d);
        }
      }
    }
  }
  EXPECT_LT(smallest, 0.02) << "objects that never come close do not test the gap";
}

// Every vertex of every placed mesh projects into the camera's image [0, width] x [0, height].
void expect_in_view(const std::vector<ObjectPtr>& models, const std::vector<PlacedSlot>& slots,
                    const render::Camera& cam) {
  for (const PlacedSlot& s : slots) {
    for (const Eigen::Vector3d& v : models[static_cast<size_t>(s.object_index)]->mesh.vertices) {
      const Eigen::Vector3d w = pose_point(s.pose, v);
      double u = 0, vv = 0;
      cam.project(w.x(), w.y(), w.z(), &u, &vv);
      EXPECT_GE(u, 0.0);
      EXPECT_LE(u, cam.width);
      EXPECT_GE(vv, 0.0);
      EXPECT_LE(vv, cam.height);
    }
  }
}

TEST(ScenePlacement, ObjectsStayInsideTheVisibleTable) {
  render::RenderOptions o;
  const VisibleTable table(o);
  EXPECT_NEAR(table.x_min, -0.16, 1e-12);
  EXPECT_NEAR(table.x_max, 0.16, 1e-12);
  EXPECT_NEAR(table.y_min, -0.12, 1e-12);
  EXPECT_NEAR(table.y_max, 0.12, 1e-12);
  const std::vector<ObjectPtr> models = builtins({"box", "triangle", "cylinder"});
  const std::vector<PlacementObject> objects = placement_objects(models);
  const render::Camera cam(o);
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    expect_in_view(models, place_objects(objects, table, 1, 3, seed, 7), cam);
  }
}

// With a tilted, turned camera (dataset.camera_*) an object is kept only where that camera sees
// all of it: every vertex of every placed mesh projects into its image; and the straight-down
// check alone would have let some of these poses through.
TEST(ScenePlacement, ObjectsStayInsideATiltedCamerasView) {
  render::RenderOptions o;
  const std::vector<ObjectPtr> models = builtins({"box", "triangle", "cylinder"});
  const std::vector<PlacementObject> objects = placement_objects(models);
  const VisibleTable straight_down(o);
  int outside_straight_view = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const render::Camera cam =
        render::Camera::looking_at_table(o, 35.0, 12.0 * static_cast<double>(seed));
    const VisibleTable table(o, cam);
    expect_in_view(models, place_objects(objects, table, 0, 3, seed, 3), cam);
    // The same draws judged by the straight-down view: the tilted view is another region.
    for (int k = 0; k < 50; ++k) {
      Rng rng(seed, static_cast<uint64_t>(k), Purpose::kScenePlacement);
      Pose2D pose;
      pose.x = rng.uniform(straight_down.x_min, straight_down.x_max);
      pose.y = rng.uniform(straight_down.y_min, straight_down.y_max);
      const Polygon2 box = posed_polygon(objects[0].footprint, pose);
      outside_straight_view +=
          straight_down.holds(box, objects[0].top_m) != table.holds(box, objects[0].top_m);
    }
  }
  EXPECT_GT(outside_straight_view, 0) << "the two views never disagreed: the camera was not used";
}

TEST(ScenePlacement, SameSeedSamePosesAndSlotsFollowTheObjectList) {
  const std::vector<PlacementObject> objects =
      placement_objects(builtins({"box", "triangle", "cylinder"}));
  const VisibleTable table{render::RenderOptions{}};
  const auto a = place_objects(objects, table, 2, 3, 5, 11);
  const auto b = place_objects(objects, table, 2, 3, 5, 11);
  ASSERT_EQ(a.size(), 3u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].object_index, static_cast<int>((2 + k) % 3));
    EXPECT_EQ(a[k].pose.x, b[k].pose.x);
    EXPECT_EQ(a[k].pose.y, b[k].pose.y);
    EXPECT_EQ(a[k].pose.yaw_deg, b[k].pose.yaw_deg);
  }
  // More slots than objects: the list repeats.
  const auto five = place_objects(objects, table, 2, 5, 5, 11);
  ASSERT_EQ(five.size(), 5u);
  for (size_t k = 0; k < five.size(); ++k) {
    EXPECT_EQ(five[k].object_index, static_cast<int>((2 + k) % 3));
  }
  // Another seed or another image: other poses.
  EXPECT_NE(place_objects(objects, table, 2, 3, 6, 11)[0].pose.x, a[0].pose.x);
  EXPECT_NE(place_objects(objects, table, 2, 3, 5, 12)[0].pose.x, a[0].pose.x);
}

TEST(ScenePlacement, OneObjectPerSceneIsThePlannedScene) {
  ExperimentConfig config;
  config.scene.trials_per_object = 2;
  const std::vector<Scene> scenes = plan_scenes(config);
  const auto placed = place_all(config, scenes, builtins({"box", "triangle", "cylinder"}));
  ASSERT_EQ(placed.size(), scenes.size());
  for (size_t i = 0; i < scenes.size(); ++i) {
    ASSERT_EQ(placed[i].size(), 1u);
    EXPECT_EQ(placed[i][0].object_index, scenes[i].object_index);
    EXPECT_EQ(placed[i][0].pose.x, scenes[i].pose.x);
    EXPECT_EQ(placed[i][0].pose.yaw_deg, scenes[i].pose.yaw_deg);
  }
}

TEST(ScenePlacement, TooManyLargeObjectsIsTheError) {
  ExperimentConfig config;
  config.scene.objects = {"hammer"};
  config.scene.trials_per_object = 1;
  config.scene.objects_per_scene = 8;
  const std::vector<Scene> scenes = plan_scenes(config);
  try {
    place_all(config, scenes, builtins({"hammer"}));
    FAIL() << "eight hammers fit";
  } catch (const BadInput& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("scene.objects_per_scene: 8 objects do not fit on the visible table", 0),
              0u)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

// scene.allow_contact (docs/datasets.md, "Several objects per scene"): every object after the
// first is placed against a neighbour and the drop settles the scene, so in every image each object
// touches another (footprints within 0.5 mm: Bullet's contact margins keep touching bodies a
// fraction of a millimetre apart) and none sinks into one (their centres stay further apart than
// the sum of the objects' inscribed radii, 2.5 cm for any two of these); all stay upright in view;
// the same seed gives the same poses.
TEST(ScenePlacement, TouchingObjectsSettleAgainstEachOtherUprightInView) {
  ExperimentConfig config;
  config.scene.trials_per_object = 4;
  config.scene.objects_per_scene = 3;
  config.scene.allow_contact = true;
  const std::vector<ObjectPtr> models = builtins({"box", "triangle", "cylinder"});
  const std::vector<Scene> scenes = plan_scenes(config);
  const auto placed = place_all(config, scenes, models);
  const VisibleTable table(config.render);
  std::vector<Polygon2> footprints;
  for (const ObjectPtr& m : models) footprints.push_back(object_footprint(*m));
  for (size_t i = 0; i < placed.size(); ++i) {
    ASSERT_EQ(placed[i].size(), 3u);
    for (size_t a = 0; a < placed[i].size(); ++a) {
      const PlacedSlot& sa = placed[i][a];
      const Polygon2 fa = posed_polygon(footprints[static_cast<size_t>(sa.object_index)], sa.pose);
      EXPECT_TRUE(table.holds(fa, 0.04)) << "image " << i;
      double nearest = 1.0;
      for (size_t b = 0; b < placed[i].size(); ++b) {
        if (b == a) continue;
        const PlacedSlot& sb = placed[i][b];
        const Polygon2 fb =
            posed_polygon(footprints[static_cast<size_t>(sb.object_index)], sb.pose);
        nearest = std::min(nearest, convex_polygon_distance(fa, fb));
        EXPECT_GT(std::hypot(sa.pose.x - sb.pose.x, sa.pose.y - sb.pose.y), 0.025) << "image " << i;
      }
      EXPECT_LT(nearest, 5e-4) << "image " << i << " object " << a;
    }
  }
  const auto again = place_all(config, scenes, models);
  EXPECT_EQ(again[3][2].pose.x, placed[3][2].pose.x);
  EXPECT_EQ(again[3][2].pose.yaw_deg, placed[3][2].pose.yaw_deg);
  // Without contact the same scenes keep their 2 mm gaps (the default placement is unchanged).
  config.scene.allow_contact = false;
  const auto apart = place_all(config, scenes, models);
  for (const auto& image : apart) {
    for (size_t a = 0; a < image.size(); ++a) {
      for (size_t b = a + 1; b < image.size(); ++b) {
        EXPECT_GE(convex_polygon_distance(
                      posed_polygon(footprints[static_cast<size_t>(image[a].object_index)],
                                    image[a].pose),
                      posed_polygon(footprints[static_cast<size_t>(image[b].object_index)],
                                    image[b].pose)),
                  kPlacementGapM);
      }
    }
  }
}

// The settled scene is kept only upright and at rest (the thresholds of settle_kept).
TEST(ScenePlacement, ASettledSceneIsKeptOnlyUprightAndAtRest) {
  physics::SettleOutcome rest;
  EXPECT_TRUE(settle_kept(rest));
  rest.max_tilt_deg = kSettledTiltDeg;
  EXPECT_FALSE(settle_kept(rest));
  rest.max_tilt_deg = 0;
  rest.max_height_m = kSettledHeightM;
  EXPECT_FALSE(settle_kept(rest));
  rest.max_height_m = 0;
  rest.max_speed_mps = kSettledSpeedMps;
  EXPECT_FALSE(settle_kept(rest));
}

}  // namespace
}  // namespace graspcue::app
