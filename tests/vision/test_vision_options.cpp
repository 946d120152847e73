// VisionOptions::IsValid (ranges from visit(), cross-field rules) and the vision entry points
// refusing invalid options.
#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"
#include "core/rng.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace graspcue::vision {
namespace {

std::string error_of(const VisionOptions& o) {
  std::string error;
  if (o.IsValid(&error)) return "";
  return error;
}

TEST(VisionOptions, DefaultsAreValid) { EXPECT_EQ(error_of(VisionOptions{}), ""); }

TEST(VisionOptions, RangesComeFromVisit) {
  VisionOptions o;
  o.max_order = 9;
  EXPECT_EQ(error_of(o), "vision.max_order: 9 is above 8");
  o = {};
  o.salient_floor = -1;
  EXPECT_EQ(error_of(o), "vision.salient_floor: -1 is below 0");
  o = {};
  o.compound_rule = "max";
  EXPECT_EQ(error_of(o), "vision.compound_rule: \"max\" is not one of: min, product");
}

TEST(VisionOptions, CrossFieldRules) {
  VisionOptions o;
  o.expand_min_radius_px = 40;  // in range, above expand_radius_px = 30
  EXPECT_EQ(error_of(o), "vision.expand_min_radius_px: 40 is above vision.expand_radius_px = 30");
  o.expand_radius_px = 40;
  EXPECT_EQ(error_of(o), "");
  o = {};
  o.sigma_fine_px = 5;
  EXPECT_EQ(error_of(o), "vision.sigma_fine_px: 5 is above vision.sigma_coarse_px = 4");
}

TEST(VisionOptions, EntryPointsRefuseInvalidOptions) {
  const ImageF grey = testing::rendered_like(64, 48, 1);
  VisionOptions bad;
  bad.expand_min_radius_px = 40;
  EXPECT_THROW(compute_planes(grey, bad), BadInput);
  const VisionOptions ok;
  const ImagePlanes p = compute_planes(grey, ok);
  Rng rng(1, 2, Purpose::kTest, 0);
  const Feature f = sample_primitive(p, PrimitiveKind::kTexel, rng, ok);
  const Match m = evaluate(f, p, ok);
  try {
    expand(f, m, p, rng, bad);
    FAIL() << "expanded";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()),
              "vision.expand_min_radius_px: 40 is above vision.expand_radius_px = 30");
  }
}

}  // namespace
}  // namespace graspcue::vision
