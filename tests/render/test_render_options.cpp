// RenderOptions::IsValid: the range check generated from visit() and the sample budget; the
// Renderer refuses invalid options.
#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"
#include "render/renderer.h"

namespace graspcue::render {
namespace {

std::string error_of(const RenderOptions& o, const std::string& prefix = "render.") {
  std::string error;
  if (o.IsValid(&error, prefix)) return "";
  return error;
}

TEST(RenderOptions, DefaultsAreValid) { EXPECT_EQ(error_of(RenderOptions{}), ""); }

TEST(RenderOptions, RangesComeFromVisit) {
  RenderOptions o;
  o.spp = 0;
  EXPECT_EQ(error_of(o), "render.spp: 0 is below 1");
  o.spp = 4097;
  EXPECT_EQ(error_of(o), "render.spp: 4097 is above 4096");
  o = {};
  o.light_x_m = -5.5;
  EXPECT_EQ(error_of(o), "render.light_x_m: -5.5 is below -5");
  o = {};
  o.exposure = 200;
  EXPECT_EQ(error_of(o), "render.exposure: 200 is above 100");
  o = {};
  o.table_texture = "marble";
  EXPECT_EQ(error_of(o), "render.table_texture: \"marble\" is not one of: wood, cloth, flat");
  o = {};
  o.width = 4;
  EXPECT_EQ(error_of(o, "--"), "--width: 4 is below 8");
}

TEST(RenderOptions, SampleBudget) {
  RenderOptions o;
  o.width = 4096;
  o.height = 4096;
  o.spp = 119;  // 1.997e9 samples: allowed
  EXPECT_EQ(error_of(o), "");
  o.spp = 120;  // 2.013e9
  EXPECT_EQ(error_of(o),
            "render.spp: render.width x render.height x render.spp = 2013265920 is above 2e9 "
            "samples (hours of work)");
}

TEST(RenderOptions, RendererRefusesInvalidOptions) {
  RenderOptions o;
  o.max_bounces = 0;
  try {
    Renderer r(o);
    FAIL() << "constructed";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "render.max_bounces: 0 is below 1");
  }
}

}  // namespace
}  // namespace graspcue::render
