// The general camera pose (Camera::looking_at_table, datasets only): known answers from the
// geometry of a camera tilted about the table origin, checked on Camera's projections and on the
// renderer's depth, mask and hit id; the zero pose is exactly the straight-down camera.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "core/angles.h"
#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {

// Odd sizes put a pixel centre on the principal point (cx = 32.5, cy = 24.5).
RenderOptions small_options() {
  RenderOptions o;
  o.width = 65;
  o.height = 49;
  o.spp = 1;
  o.view_width_m = 0.16;
  return o;
}

TEST(CameraPose, ZeroPoseIsTheStraightDownCamera) {
  const RenderOptions o = small_options();
  const Camera a(o), b = Camera::looking_at_table(o, 0.0, 0.0);
  EXPECT_TRUE(b.straight_down);
  EXPECT_EQ(a.r_w2c, b.r_w2c);
  EXPECT_EQ(a.position, b.position);
  // The general formulas agree with the straight-down ones on the default pose.
  Camera general(o);
  general.straight_down = false;
  for (const auto& p : {std::array<double, 3>{0.03, -0.02, 0.04}, {-0.05, 0.01, 0.0}}) {
    double u1, v1, u2, v2;
    a.project(p[0], p[1], p[2], &u1, &v1);
    general.project(p[0], p[1], p[2], &u2, &v2);
    EXPECT_NEAR(u1, u2, 1e-9);
    EXPECT_NEAR(v1, v2, 1e-9);
  }
  const Renderer r(o);
  const ObjectPtr box = make_builtin_object("box");
  const auto plain = r.render_labels({box, {0.01, 0.0, 20.0}});
  const auto posed = r.render_labels({box, {0.01, 0.0, 20.0}, b});
  EXPECT_EQ(plain.depth_mm.data, posed.depth_mm.data);
  EXPECT_EQ(plain.mask.data, posed.mask.data);
}

TEST(CameraPose, RotationIsProperAndLooksAtTheOrigin) {
  const RenderOptions o = small_options();
  for (double tilt : {0.0, 20.0, 45.0}) {
    for (double yaw : {0.0, 37.0, -120.0}) {
      const Camera c = Camera::looking_at_table(o, tilt, yaw);
      const auto& r = c.r_w2c;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          double d = 0;
          for (int k = 0; k < 3; ++k) d += r[3 * i + k] * r[3 * j + k];
          EXPECT_NEAR(d, i == j ? 1.0 : 0.0, 1e-12);
        }
      }
      const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                         r[2] * (r[3] * r[7] - r[4] * r[6]);
      EXPECT_NEAR(det, 1.0, 1e-12);
      // Height above the table and distance from the origin.
      EXPECT_NEAR(c.position[2], o.camera_height_m * std::cos(tilt * kPi / 180), 1e-12);
      EXPECT_NEAR(std::hypot(c.position[0], c.position[1], c.position[2]), o.camera_height_m,
                  1e-12);
      // The origin is on the optical axis, at depth height_m.
      double u, v, cam[3];
      c.project(0, 0, 0, &u, &v);
      EXPECT_NEAR(u, c.cx, 1e-9);
      EXPECT_NEAR(v, c.cy, 1e-9);
      c.to_camera(0, 0, 0, cam);
      EXPECT_NEAR(cam[2], o.camera_height_m, 1e-12);
      // No roll: image right is horizontal.
      EXPECT_NEAR(r[2], 0.0, 1e-12);
      // pixel_to_table and project invert each other.
      for (double col : {0.0, 20.0, 64.0}) {
        for (double row : {0.0, 30.0, 48.0}) {
          double x, y;
          c.pixel_to_table(col, row, &x, &y);
          c.project(x, y, 0.0, &u, &v);
          EXPECT_NEAR(u, col + 0.5, 1e-9);
          EXPECT_NEAR(v, row + 0.5, 1e-9);
        }
      }
    }
  }
}

TEST(CameraPose, YawTurnsTheImage) {
  // Yaw 90: image right is world +y, so world +x is image down.
  const Camera c = Camera::looking_at_table(small_options(), 0.0, 90.0);
  double u, v;
  c.project(0.05, 0.0, 0.0, &u, &v);
  EXPECT_NEAR(u, c.cx, 1e-9);
  EXPECT_NEAR(v, c.cy + c.focal_px * 0.05 / 1.0, 1e-9);
  c.project(0.0, 0.05, 0.0, &u, &v);
  EXPECT_NEAR(u, c.cx + c.focal_px * 0.05, 1e-9);
  EXPECT_NEAR(v, c.cy, 1e-9);
}

// Depth of the table along the centre column of a camera tilted by tau: the ray at image offset
// b = (row + 0.5 - cy) / f leaves the axis by atan(b) towards the camera's foot, so it meets the
// table at depth h cos(tau) / (cos(tau) + b sin(tau)) along the axis (the camera is h cos(tau)
// above the table). The yaw only turns the world about the vertical: the same depths.
TEST(CameraPose, TiltedTableDepthHasItsClosedForm) {
  const RenderOptions o = small_options();
  const Renderer r(o);
  for (double tilt : {15.0, 40.0}) {
    for (double yaw : {0.0, 70.0}) {
      const Camera c = Camera::looking_at_table(o, tilt, yaw);
      const auto labels = r.render_labels({nullptr, {}, c});
      const double t = tilt * kPi / 180, h = o.camera_height_m * 1000.0;
      for (int row = 0; row < o.height; ++row) {
        const double b = (row + 0.5 - c.cy) / c.focal_px;
        const double expected = h * std::cos(t) / (std::cos(t) + b * std::sin(t));
        EXPECT_NEAR(labels.depth_mm.at(32, row), expected, 0.51)
            << tilt << " " << yaw << " " << row;
        EXPECT_EQ(labels.hit_id.at(32, row), 0);
      }
      // Image bottom is nearer than image top.
      EXPECT_LT(labels.depth_mm.at(32, o.height - 1), labels.depth_mm.at(32, 0));
    }
  }
}

// A box seen by a tilted, turned camera: every mask pixel centre lies inside the convex hull of
// the projected corners (grown by a hair), the hull's area matches the mask's up to the boundary
// pixels, and the hit id is 1 exactly on the mask.
TEST(CameraPose, TiltedBoxMaskIsTheProjectedHull) {
  const RenderOptions o = small_options();
  const Renderer r(o);
  const ObjectPtr box = make_builtin_object("box");
  const Pose2D pose{0.012, -0.008, 25.0};
  for (double tilt : {0.0, 30.0, 45.0}) {
    const Camera c = Camera::looking_at_table(o, tilt, 110.0);
    std::vector<std::array<double, 2>> pts;
    const double yaw = pose.yaw_deg * kPi / 180;
    for (const auto& p : box->mesh.vertices) {
      const double x = pose.x + std::cos(yaw) * p.x() - std::sin(yaw) * p.y();
      const double y = pose.y + std::sin(yaw) * p.x() + std::cos(yaw) * p.y();
      double u, v;
      c.project(x, y, p.z(), &u, &v);
      pts.push_back({u, v});
    }
    // Convex hull (monotone chain), counterclockwise in (u, v).
    std::sort(pts.begin(), pts.end());
    auto cross = [](const std::array<double, 2>& a, const std::array<double, 2>& b,
                    const std::array<double, 2>& p) {
      return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    };
    std::vector<std::array<double, 2>> hull(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
      hull[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
      hull[k++] = pts[i - 1];
    }
    hull.resize(k - 1);
    double area = 0, perimeter = 0;
    for (size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      area += 0.5 * (a[0] * b[1] - a[1] * b[0]);
      perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
    }
    // Signed distance of p inside the hull (positive inside).
    auto inside = [&](double u, double v) {
      double d = 1e9;
      for (size_t i = 0; i < hull.size(); ++i) {
        const auto& a = hull[i];
        const auto& b = hull[(i + 1) % hull.size()];
        d = std::min(d, cross(a, b, {u, v}) / std::hypot(b[0] - a[0], b[1] - a[1]));
      }
      return d;
    };
    const auto labels = r.render_labels({box, pose, c});
    int mask_px = 0;
    for (int y = 0; y < o.height; ++y) {
      for (int x = 0; x < o.width; ++x) {
        const bool on = labels.mask.at(x, y) != 0;
        EXPECT_EQ(labels.hit_id.at(x, y), on ? 1 : 0);
        const double d = inside(x + 0.5, y + 0.5);
        if (on) {
          ++mask_px;
          EXPECT_GT(d, -1e-3) << "tilt " << tilt << " pixel " << x << "," << y;
        } else {
          EXPECT_LT(d, 1e-3) << "tilt " << tilt << " pixel " << x << "," << y;
        }
      }
    }
    EXPECT_GT(mask_px, 100);
    EXPECT_NEAR(mask_px, area, 0.5 * perimeter) << "tilt " << tilt;
  }
}

// The path-traced image of a posed camera: finite, the object brighter than the table, and the
// same bytes for 1 and 2 threads.
TEST(CameraPose, TiltedRenderIsDeterministic) {
  RenderOptions o = small_options();
  o.spp = 4;
  const ObjectPtr box = make_builtin_object("box");
  o.threads = 1;
  const Renderer r1(o);
  o.threads = 2;
  const Renderer r2(o);
  const Camera c = Camera::looking_at_table(o, 35.0, -60.0);
  const auto a = r1.render({box, {0.0, 0.0, 10.0}, c}, 3, 7);
  const auto b = r2.render({box, {0.0, 0.0, 10.0}, c}, 3, 7);
  EXPECT_EQ(a.rgb.data, b.rgb.data);
  EXPECT_EQ(a.depth_mm.data, b.depth_mm.data);
  double on = 0, off = 0;
  int n_on = 0, n_off = 0;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const double g = a.rgb.at(x, y, 0) + a.rgb.at(x, y, 1) + a.rgb.at(x, y, 2);
      if (a.mask.at(x, y)) {
        on += g;
        ++n_on;
      } else {
        off += g;
        ++n_off;
      }
    }
  }
  ASSERT_GT(n_on, 50);
  EXPECT_GT(on / n_on, off / n_off + 60);
  // The empty table with a posed camera is rendered, not taken from the straight-down cache.
  const auto empty = r1.render({nullptr, {}, c}, 3, 7, kEmptyTableExposure);
  const auto empty_down = r1.render({nullptr, {}}, 3, 7, kEmptyTableExposure);
  EXPECT_NE(empty.depth_mm.data, empty_down.depth_mm.data);
}

// Renderer::render_mask traces only the window around the objects' projected vertices, and is
// exactly render_labels' mask: for straight-down and tilted, turned cameras, convex and concave
// objects, objects cut by the image's edge, two objects together and the empty table.
TEST(CameraPose, MaskOfTheProjectedWindowIsTheFullImagesMask) {
  RenderOptions o;
  o.width = 160;
  o.height = 120;
  o.spp = 1;
  o.view_width_m = 0.32;
  const Renderer r(o);
  const ObjectPtr box = make_builtin_object("box"), arc = make_builtin_object("arc"),
                  hammer = make_builtin_object("hammer");
  int compared = 0;
  for (const auto& [tilt, yaw] :
       {std::pair<double, double>{0.0, 0.0}, {30.0, 0.0}, {45.0, 130.0}}) {
    const Camera c = Camera::looking_at_table(o, tilt, yaw);
    for (const ObjectPtr& object : {box, arc, hammer}) {
      // In the middle, and half out of view at the image's right edge.
      for (const Pose2D& pose : {Pose2D{0.01, -0.02, 25.0}, Pose2D{0.16, 0.0, 70.0}}) {
        const SceneDesc scene{object, pose, c};
        const Image8 full = r.render_labels(scene).mask;
        const Image8 windowed = r.render_mask(scene);
        int object_px = 0;
        for (uint8_t m : full.data) object_px += m != 0;
        EXPECT_GT(object_px, 50) << object->name << " tilt " << tilt;
        EXPECT_EQ(windowed.data, full.data) << object->name << " tilt " << tilt << " x " << pose.x;
        ++compared;
      }
    }
    SceneDesc two{box, {-0.05, 0.03, 10.0}, c};
    two.further_objects.push_back({hammer, {0.05, -0.03, 100.0}});
    EXPECT_EQ(r.render_mask(two).data, r.render_labels(two).mask.data) << "tilt " << tilt;
    const SceneDesc empty{nullptr, {}, c};
    EXPECT_EQ(r.render_mask(empty).data, r.render_labels(empty).mask.data);
  }
  EXPECT_EQ(compared, 18);
}

}  // namespace
}  // namespace graspcue::render
