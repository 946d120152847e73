// Camera conventions (CONTRACT.md) checked on the renderer's mask and depth: known answers from the
// pinhole projection of the object's top face (z = h) and footprint.
#include <gtest/gtest.h>

#include <cmath>

#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {
using testing::fast_options;
using testing::mask_centroid;

constexpr double kPi = 3.14159265358979323846;

// Area of the silhouette in pixels at the default camera (1 mm pixels at z = 0, camera 1 m up): for
// a prism whose top face (at height h) projects over its bottom face, the silhouette is the top
// face scaled by 1 / (1 - h).
double silhouette_px(double footprint_m2, double h) {
  return footprint_m2 / std::pow(1.0 - h, 2) / 1e-6;
}

class Geometry : public ::testing::Test {
 protected:
  // One spp: masks and depth come from the pixel-centre rays, the samples only shade.
  Renderer renderer{fast_options(1)};
};

TEST_F(Geometry, ObjectAtOriginIsCentred) {
  for (const char* name : {"box", "triangle", "cylinder"}) {
    const auto out = renderer.render({make_builtin_object(name), {0, 0, 0}}, 1, 0);
    const auto c = mask_centroid(out.mask);
    ASSERT_GT(c.pixels, 1000) << name;
    // Mean pixel index of a centred region is (W - 1) / 2, (H - 1) / 2.
    EXPECT_NEAR(c.col, 159.5, 0.05) << name;
    EXPECT_NEAR(c.row, 119.5, 0.05) << name;
  }
}

TEST_F(Geometry, PlusXMovesRightPlusYMovesUp) {
  const auto box = make_builtin_object("box");
  const auto c0 = mask_centroid(renderer.render({box, {0, 0, 0}}, 1, 0).mask);
  const auto cx = mask_centroid(renderer.render({box, {0.05, 0, 0}}, 1, 0).mask);
  const auto cy = mask_centroid(renderer.render({box, {0, 0.04, 0}}, 1, 0).mask);
  // The footprint centre projects 50 px right, the top face centre 50 / 0.96 = 52.1 px: the
  // silhouette's centroid lies between.
  EXPECT_GT(cx.col - c0.col, 50.0);
  EXPECT_LT(cx.col - c0.col, 52.1);
  EXPECT_NEAR(cx.row, c0.row, 0.05);
  // +y is up: towards row 0.
  EXPECT_LT(cy.row - c0.row, -40.0);
  EXPECT_GT(cy.row - c0.row, -41.7);
  EXPECT_NEAR(cy.col, c0.col, 0.05);
}

TEST_F(Geometry, YawRotatesTheMaskCounterclockwise) {
  const auto box = make_builtin_object("box");
  for (double yaw : {30.0, 65.0}) {
    const auto m0 = renderer.render({box, {0, 0, 0}}, 1, 0).mask;
    const auto m1 = renderer.render({box, {0, 0, yaw}}, 1, 0).mask;
    const double ccw = testing::iou(testing::rotate_mask(m0, yaw, 160, 120), m1);
    const double cw = testing::iou(testing::rotate_mask(m0, -yaw, 160, 120), m1);
    EXPECT_GT(ccw, 0.9) << yaw;
    EXPECT_LT(cw, 0.8) << yaw;  // the other sense of rotation does not match
  }
  // The triangle's vertex on +x at yaw 0 (core/object.h) is at +90 degrees (image up) at yaw 90:
  // the topmost mask row is then near that vertex's projection, the column at the centre.
  const auto m = renderer.render({make_builtin_object("triangle"), {0, 0, 90}}, 1, 0).mask;
  int top = m.height, top_col_sum = 0, top_count = 0;
  for (int y = 0; y < m.height && top == m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      if (m.at(x, y)) {
        top = y;
        top_col_sum += x;
        ++top_count;
      }
    }
  }
  const double r_top_px = 0.06 / std::sqrt(3.0) / 0.96 / 1e-3;  // circumradius of the top face
  EXPECT_NEAR(120.0 - top, r_top_px, 1.5);
  EXPECT_NEAR(static_cast<double>(top_col_sum) / top_count, 159.5, 1.0);
}

TEST_F(Geometry, TableDepthIsConstantAndTopIsItsHeightCloser) {
  const auto out = renderer.render({make_builtin_object("box"), {0.03, -0.02, 20}}, 1, 0);
  int table = 0, object = 0;
  for (int y = 0; y < out.mask.height; ++y) {
    for (int x = 0; x < out.mask.width; ++x) {
      if (out.mask.at(x, y) == 0) {
        ASSERT_EQ(out.depth_mm.at(x, y), 1000) << x << "," << y;
        ++table;
      } else {
        ++object;
        EXPECT_GE(out.depth_mm.at(x, y), 960);
        EXPECT_LT(out.depth_mm.at(x, y), 1000);
      }
    }
  }
  EXPECT_GT(table, 0);
  EXPECT_GT(object, 0);
  double u, v;
  renderer.camera().project(0.03, -0.02, 0.04, &u, &v);
  EXPECT_EQ(out.depth_mm.at(static_cast<int>(u), static_cast<int>(v)), 960);
  EXPECT_EQ(out.mask.at(static_cast<int>(u), static_cast<int>(v)), 255);
}

TEST_F(Geometry, MaskAreaMatchesProjectedFootprint) {
  struct Case {
    const char* name;
    double footprint_m2;
  };
  const double n = 64;  // the cylinder is a 64-gon of radius 25 mm
  const Case cases[] = {
      {"box", 0.08 * 0.05},
      {"triangle", std::sqrt(3.0) / 4.0 * 0.06 * 0.06},
      {"cylinder", 0.5 * n * 0.025 * 0.025 * std::sin(2 * kPi / n)},
  };
  for (const auto& c : cases) {
    for (double yaw : {0.0, 37.0}) {
      const auto out = renderer.render({make_builtin_object(c.name), {0, 0, yaw}}, 1, 0);
      const double expected = silhouette_px(c.footprint_m2, 0.04);
      const double area = mask_centroid(out.mask).pixels;
      EXPECT_NEAR(area / expected, 1.0, 0.015)
          << c.name << " yaw " << yaw << ": " << area << " px, expected " << expected;
    }
  }
}

TEST_F(Geometry, EmptyTableHasNoMask) {
  const auto out = renderer.render({nullptr, {}}, 1, 0);
  EXPECT_EQ(mask_centroid(out.mask).pixels, 0);
}

TEST(Camera, ProjectionRoundTripAndIntrinsics) {
  RenderOptions o;
  const Camera cam(o);
  EXPECT_DOUBLE_EQ(cam.focal_px, 1000.0);  // 320 px across 0.32 m at 1 m
  double x, y;
  cam.pixel_to_table(159.5, 119.5, &x, &y);  // centroid of a centred region
  EXPECT_NEAR(x, 0.0, 1e-12);
  EXPECT_NEAR(y, 0.0, 1e-12);
  cam.pixel_to_table(0, 0, &x, &y);  // top-left pixel centre: left and up
  EXPECT_NEAR(x, -0.1595, 1e-12);
  EXPECT_NEAR(y, 0.1195, 1e-12);
  // A wider view and a shifted principal point.
  o.view_width_m = 0.64;
  o.principal_dx_px = 10;
  const Camera wide(o);
  double u, v;
  wide.project(0.0, 0.0, 0.0, &u, &v);
  EXPECT_DOUBLE_EQ(u, 170.0);
  wide.project(0.02, 0.0, 0.0, &u, &v);
  EXPECT_DOUBLE_EQ(u, 180.0);  // 0.5 px per mm
}

}  // namespace
}  // namespace graspcue::render
