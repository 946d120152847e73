// Scenes with several objects (SceneDesc::further_objects, docs/rendering.md, "Labels"): each
// object has its own hit id, whose pixels lie inside that object's projected silhouette and agree
// with the object rendered alone wherever the other does not cover it; the further object shades
// and shadows the scene; a scene without further objects renders exactly as before; the render
// cache key names every object.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"
#include "core/object.h"
#include "core/polygon.h"
#include "render/linear_cache.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {

// The projected silhouette of a posed object: the convex hull of its projected vertices (the
// built-ins are convex).
Polygon2 silhouette(const Camera& cam, const ObjectModel& object, const Pose2D& pose) {
  std::vector<Eigen::Vector2d> pts;
  for (const Eigen::Vector3d& v : object.mesh.vertices) {
    const Eigen::Vector3d w = pose_point(pose, v);
    double u = 0, vv = 0;
    cam.project(w.x(), w.y(), w.z(), &u, &vv);
    pts.emplace_back(u, -vv);  // image y up, so the hull stays counterclockwise
  }
  return convex_hull(pts);
}

// Signed distance of a point to a convex counterclockwise polygon's outline, as the largest
// distance outside an edge's line: > 0 outside, < 0 inside.
double outside_by(const Polygon2& poly, const Eigen::Vector2d& p) {
  double worst = -1e9;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i], d = p - poly[i];
    worst = std::max(worst, -(e.x() * d.y() - e.y() * d.x()) / e.norm());
  }
  return worst;
}

struct TwoObjects {
  ObjectPtr box = make_builtin_object("box");
  ObjectPtr cylinder = make_builtin_object("cylinder");
  Pose2D box_pose{-0.05, 0.02, 25.0};
  Pose2D cylinder_pose{0.045, -0.02, 0.0};
  SceneDesc scene() const {
    SceneDesc d(box, box_pose);
    d.further_objects.push_back({cylinder, cylinder_pose});
    return d;
  }
};

TEST(RenderMultiObject, EachHitIdLiesInsideItsObjectsSilhouette) {
  const RenderOptions o = testing::fast_options(2);
  const Renderer r(o);
  const TwoObjects t;
  const RenderOutput img = r.render(t.scene(), 3, 0);
  const Camera& cam = r.camera();
  const Polygon2 sil[2] = {silhouette(cam, *t.box, t.box_pose),
                           silhouette(cam, *t.cylinder, t.cylinder_pose)};
  int counts[3] = {0, 0, 0};
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const int id = img.hit_id.at(x, y);
      ASSERT_LE(id, 2);
      ++counts[id];
      EXPECT_EQ(img.mask.at(x, y), id > 0 ? 255 : 0);
      const Eigen::Vector2d c(x + 0.5, -(y + 0.5));
      if (id > 0) {
        EXPECT_LT(outside_by(sil[id - 1], c), 1e-3) << "id " << id << " at " << x << "," << y;
      } else {
        // The table shows only outside both silhouettes.
        EXPECT_GT(outside_by(sil[0], c), -1e-3) << x << "," << y;
        EXPECT_GT(outside_by(sil[1], c), -1e-3) << x << "," << y;
      }
    }
  }
  // The box is 80 x 50 mm, the cylinder 50 mm across, at 1 mm pixels (their tops 4 % larger).
  EXPECT_NEAR(counts[1], 80 * 50 * 1.04 * 1.04, 300);
  EXPECT_NEAR(counts[2], kPi * 25 * 25 * 1.04 * 1.04, 200);
}

TEST(RenderMultiObject, LabelsAgreeWithEachObjectRenderedAlone) {
  const Renderer r(testing::fast_options(1));
  const TwoObjects t;
  const LabelRender both = r.render_labels(t.scene());
  const LabelRender box = r.render_labels({t.box, t.box_pose});
  const LabelRender cyl = r.render_labels({t.cylinder, t.cylinder_pose});
  int box_px = 0, cyl_px = 0;
  for (size_t i = 0; i < both.hit_id.data.size(); ++i) {
    const int id = both.hit_id.data[i];
    // Each object's pixels are its own pixels alone; apart from each other they are all of them.
    if (id == 1) {
      EXPECT_NE(box.mask.data[i], 0);
    }
    if (id == 2) {
      EXPECT_NE(cyl.mask.data[i], 0);
    }
    if (box.mask.data[i] != 0 && cyl.mask.data[i] == 0) {
      EXPECT_EQ(id, 1);
      EXPECT_EQ(both.depth_mm.data[i], box.depth_mm.data[i]);
    }
    if (cyl.mask.data[i] != 0 && box.mask.data[i] == 0) {
      EXPECT_EQ(id, 2);
      EXPECT_EQ(both.depth_mm.data[i], cyl.depth_mm.data[i]);
    }
    box_px += id == 1;
    cyl_px += id == 2;
  }
  EXPECT_GT(box_px, 3000);
  EXPECT_GT(cyl_px, 1500);
}

TEST(RenderMultiObject, OneObjectRendersAsBeforeAndAFurtherObjectChangesTheImage) {
  const Renderer r(testing::fast_options(2));
  const TwoObjects t;
  const SceneDesc alone(t.box, t.box_pose);
  SceneDesc with_empty_list(t.box, t.box_pose);
  with_empty_list.further_objects.clear();
  const RenderOutput a = r.render(alone, 5, 1), b = r.render(with_empty_list, 5, 1);
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_EQ(a.depth_mm.data, b.depth_mm.data);
  EXPECT_EQ(a.hit_id.data, b.hit_id.data);
  EXPECT_EQ(a.rays, b.rays);
  // With the cylinder beside it, the box's own pixels away from the cylinder's shadow keep their
  // labels, and the image changes where the cylinder stands.
  const RenderOutput c = r.render(t.scene(), 5, 1);
  EXPECT_NE(a.rgb.data, c.rgb.data);
  const Camera& cam = r.camera();
  double u = 0, v = 0;
  cam.project(t.cylinder_pose.x, t.cylinder_pose.y, 0.04, &u, &v);
  EXPECT_EQ(c.hit_id.at(static_cast<int>(u), static_cast<int>(v)), 2);
  EXPECT_EQ(a.hit_id.at(static_cast<int>(u), static_cast<int>(v)), 0);
  cam.project(t.box_pose.x, t.box_pose.y, 0.04, &u, &v);
  EXPECT_EQ(c.hit_id.at(static_cast<int>(u), static_cast<int>(v)), 1);
}

TEST(RenderMultiObject, TheCacheKeyNamesEveryObject) {
  const RenderOptions o = testing::fast_options(2);
  const TwoObjects t;
  const std::string one = linear_cache_key(o, {t.box, t.box_pose}, 1, 0, "salt");
  const std::string two = linear_cache_key(o, t.scene(), 1, 0, "salt");
  EXPECT_NE(one, two);
  EXPECT_EQ(two, linear_cache_key(o, t.scene(), 1, 0, "salt"));
  SceneDesc moved = t.scene();
  moved.further_objects[0].pose.x += 1e-9;
  EXPECT_NE(linear_cache_key(o, moved, 1, 0, "salt"), two);
  SceneDesc other = t.scene();
  other.further_objects[0].object = make_builtin_object("triangle");
  EXPECT_NE(linear_cache_key(o, other, 1, 0, "salt"), two);
  SceneDesc swapped(t.cylinder, t.cylinder_pose);
  swapped.further_objects.push_back({t.box, t.box_pose});
  EXPECT_NE(linear_cache_key(o, swapped, 1, 0, "salt"), two);
}

// Six objects: more than the four the tracer's far test takes at once (docs/rendering.md,
// "Several objects"), in a 3 x 2 grid (cells 100 x 110 mm, the objects at most 80 mm long).
struct SixObjects {
  std::vector<ObjectPtr> objects;
  std::vector<Pose2D> poses;
  SixObjects() {
    const char* names[6] = {"box", "cylinder", "triangle", "cube", "cylinder", "box"};
    for (int k = 0; k < 6; ++k) {
      objects.push_back(make_builtin_object(names[k]));
      poses.push_back({-0.1 + 0.1 * (k % 3), k < 3 ? 0.055 : -0.055, 17.0 * k});
    }
  }
  // The scene with the objects in the given order (order[i] is hit id i + 1).
  SceneDesc scene(const std::vector<int>& order) const {
    SceneDesc d(objects[order[0]], poses[order[0]]);
    for (size_t i = 1; i < order.size(); ++i) {
      d.further_objects.push_back({objects[order[i]], poses[order[i]]});
    }
    return d;
  }
};

// Each pixel shows the nearest of the objects that cover it when each is rendered alone, at its
// depth; pixels no object covers alone show the table.
TEST(RenderMultiObject, SixObjectsLabelTheNearestOfEachObjectAlone) {
  const Renderer r(testing::fast_options(1));
  const SixObjects six;
  const LabelRender all = r.render_labels(six.scene({0, 1, 2, 3, 4, 5}));
  std::vector<LabelRender> alone;
  for (int k = 0; k < 6; ++k) alone.push_back(r.render_labels({six.objects[k], six.poses[k]}));
  int covered[6] = {0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < all.hit_id.data.size(); ++i) {
    int nearest = -1;
    for (int k = 0; k < 6; ++k) {
      if (alone[k].mask.data[i] == 0) continue;
      if (nearest < 0 || alone[k].depth_mm.data[i] < alone[nearest].depth_mm.data[i]) nearest = k;
    }
    ASSERT_EQ(all.hit_id.data[i], nearest + 1) << "pixel " << i;
    if (nearest >= 0) {
      EXPECT_EQ(all.depth_mm.data[i], alone[nearest].depth_mm.data[i]);
      ++covered[nearest];
    }
  }
  for (int k = 0; k < 6; ++k) EXPECT_GT(covered[k], 1000) << "object " << k;
}

// Which object is nearest, and whether any object stands between a point and the light, do not
// depend on the order the objects are listed in (nor so on which of the far test's groups of four
// an object falls in): the same image in the reverse order, the hit ids relabelled.
TEST(RenderMultiObject, SixObjectsRenderTheSameInAnyOrder) {
  const Renderer r(testing::fast_options(2));
  const SixObjects six;
  const LinearRender forward = r.render_linear(six.scene({0, 1, 2, 3, 4, 5}), 7);
  const LinearRender reverse = r.render_linear(six.scene({5, 4, 3, 2, 1, 0}), 7);
  EXPECT_EQ(forward.rgb.data, reverse.rgb.data);
  EXPECT_EQ(forward.depth_mm.data, reverse.depth_mm.data);
  EXPECT_EQ(forward.rays, reverse.rays);
  for (size_t i = 0; i < forward.hit_id.data.size(); ++i) {
    const int id = forward.hit_id.data[i];
    ASSERT_EQ(reverse.hit_id.data[i], id == 0 ? 0 : 7 - id) << "pixel " << i;
  }
}

// A further object without its model is bad input for every kind of render.
TEST(RenderMultiObject, AMissingFurtherObjectIsBadInput) {
  const Renderer r(testing::fast_options(1));
  SceneDesc d(make_builtin_object("box"), {0.0, 0.0, 0.0});
  d.further_objects.push_back({nullptr, {0.05, 0.0, 0.0}});
  EXPECT_THROW(r.render_labels(d), BadInput);
  EXPECT_THROW(r.render_mask(d), BadInput);
  EXPECT_THROW(r.render(d, 1, 0), BadInput);
}

}  // namespace
}  // namespace graspcue::render
