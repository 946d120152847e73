// Realism cues: a textured table, a soft shadow next to the object, differently shaded faces, clear
// contrast of the objects' tops against the table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/image.h"
#include "core/object.h"
#include "render/renderer.h"
#include "tests/render/render_util.h"

namespace graspcue::render {
namespace {

RenderOptions clean(int spp = 8) {
  RenderOptions o = testing::fast_options(spp);
  o.noise = 0.0;
  return o;
}

// Mean over the image of the grey standard deviation in 7 x 7 windows.
double local_std(const ImageF& g) {
  double sum = 0;
  int n = 0;
  for (int y = 3; y + 3 < g.height; y += 4) {
    for (int x = 3; x + 3 < g.width; x += 4) {
      double s = 0, s2 = 0;
      for (int dy = -3; dy <= 3; ++dy) {
        for (int dx = -3; dx <= 3; ++dx) {
          const double v = g.at(x + dx, y + dy);
          s += v;
          s2 += v * v;
        }
      }
      sum += std::sqrt(std::max(0.0, s2 / 49 - (s / 49) * (s / 49)));
      ++n;
    }
  }
  return sum / n;
}

TEST(Realism, TableIsTextured) {
  RenderOptions o = clean();
  for (const char* texture : {"wood", "cloth"}) {
    o.table_texture = texture;
    const double textured = local_std(to_grey(Renderer(o).render({nullptr, {}}, 1, 0).rgb));
    EXPECT_GT(textured, 2.5) << texture;
    std::printf("%s table: local grey std %.2f\n", texture, textured);
  }
  // The measurement's control: a flat table has only sampling noise and the light's falloff.
  o.table_texture = "flat";
  const double flat = local_std(to_grey(Renderer(o).render({nullptr, {}}, 1, 0).rgb));
  EXPECT_LT(flat, 0.8);
}

TEST(Realism, ObjectCastsASoftShadow) {
  const Renderer r(clean(16));
  const auto box = make_builtin_object("box");
  const ImageF img = to_grey(r.render({box, {0, 0, 0}}, 1, 0).rgb);
  const ImageF empty = to_grey(r.render({nullptr, {0, 0, 0}}, 1, 0).rgb);
  // Below the box (the light is slightly up-left, the shadow falls down-right): the ratio of the
  // scene to the empty table along columns under the box, from its lower edge outwards. The box's
  // top face spans rows 94 to 145 (25 mm / 0.96 = 26 px either side of the centre row).
  double ratio[30];
  for (int d = 0; d < 30; ++d) {
    double a = 0, b = 0;
    for (int x = 140; x <= 180; ++x) {
      a += img.at(x, 147 + d);
      b += empty.at(x, 147 + d);
    }
    ratio[d] = a / b;
  }
  std::printf("shadow profile (ratio to empty table, rows 147..):");
  for (int d = 0; d < 30; d += 2) std::printf(" %.3f", ratio[d]);
  std::printf("\n");
  EXPECT_LT(ratio[0], 0.85);   // visible next to the object
  EXPECT_GT(ratio[29], 0.97);  // gone 3 cm away
  // Soft: a gradual penumbra, not a step: intermediate values over several pixels, increasing.
  int intermediate = 0;
  for (int d = 0; d < 30; ++d) intermediate += ratio[d] > ratio[0] + 0.02 && ratio[d] < 0.96;
  EXPECT_GE(intermediate, 4);
  EXPECT_LT(ratio[0], ratio[6]);
  EXPECT_LT(ratio[6], ratio[14]);
}

TEST(Realism, FacesAreShadedDifferently) {
  // At x = 0.12 m the box's -x face (towards the camera axis) is visible as a strip of
  // 0.04 * 0.08 / 0.96 = 3.3 px: its pixels are on the object with a depth between the top's 960 mm
  // and the table's 1000 mm. It faces sideways, so it sees less of the light above than the top.
  const Renderer r(clean(16));
  const auto out = r.render({make_builtin_object("box"), {0.12, 0, 0}}, 1, 0);
  const ImageF g = to_grey(out.rgb);
  double top = 0, side = 0;
  int n_top = 0, n_side = 0;
  for (int y = 100; y < 140; ++y) {  // away from the top and bottom edges
    for (int x = 0; x < g.width; ++x) {
      if (out.mask.at(x, y) == 0) continue;
      const int depth = out.depth_mm.at(x, y);
      if (depth == 960) {
        top += g.at(x, y);
        ++n_top;
      } else if (depth > 962 && depth < 998) {
        side += g.at(x, y);
        ++n_side;
      }
    }
  }
  ASSERT_GT(n_top, 1000);
  ASSERT_GT(n_side, 40);
  top /= n_top;
  side /= n_side;
  std::printf("box at x = 0.12: top %.1f, side face %.1f grey levels\n", top, side);
  EXPECT_GT(top - side, 10.0);
}

TEST(Realism, ObjectTopsContrastWithTheTable) {
  const Renderer r(clean(8));
  for (const char* name : {"box", "cube", "triangle", "cylinder"}) {
    const auto out = r.render({make_builtin_object(name), {0, 0, 0}}, 1, 0);
    const ImageF g = to_grey(out.rgb);
    double obj = 0, table = 0;
    int no = 0, nt = 0;
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        if (out.mask.at(x, y)) {
          obj += g.at(x, y);
          ++no;
        } else if (std::abs(x - 160) > 60 || std::abs(y - 120) > 60) {
          table += g.at(x, y);
          ++nt;
        }
      }
    }
    obj /= no;
    table /= nt;
    std::printf("%s: top %.1f, table %.1f grey levels\n", name, obj, table);
    EXPECT_GT(obj - table, 40.0) << name;
  }
}

}  // namespace
}  // namespace graspcue::render
