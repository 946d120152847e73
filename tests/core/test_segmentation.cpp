// Segmentation by differencing with several regions (core/segmentation.h): known answers on
// noise-free synthetic images, where the threshold separates object from table exactly.
#include <gtest/gtest.h>

#include "core/image.h"
#include "core/segmentation.h"

namespace graspcue {
namespace {

// A w x h table of grey 100 with filled rectangles of grey 200 (x0, y0 inclusive, x1, y1
// exclusive).
struct Rect {
  int x0, y0, x1, y1;
};
ImageF scene(int w, int h, const std::vector<Rect>& rects) {
  ImageF img(w, h, 1, 100.f);
  for (const Rect& r : rects) {
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) img.data[static_cast<size_t>(y) * w + x] = 200.f;
    }
  }
  return img;
}

TEST(Segmentation, EveryRegionLargestFirstWithItsExactPixelsAndCentroid) {
  const ImageF empty(80, 60, 1, 100.f);
  // 10 x 8 = 80 pixels centred on (14.5, 13.5); 6 x 6 = 36 centred on (62.5, 42.5); a 3 x 3 speck
  // below min_pixels.
  const ImageF img = scene(80, 60, {{60, 40, 66, 46}, {10, 10, 20, 18}, {2, 50, 5, 53}});
  SegmentationRule rule;
  rule.min_pixels = 20;
  const SegmentedImage seg = segment_regions(img, empty, rule);
  ASSERT_EQ(seg.regions.size(), 2u);
  EXPECT_EQ(seg.regions[0].stats.pixels, 80);
  EXPECT_DOUBLE_EQ(seg.regions[0].stats.centroid_col, 14.5);
  EXPECT_DOUBLE_EQ(seg.regions[0].stats.centroid_row, 13.5);
  EXPECT_EQ(seg.regions[0].pixels.size(), 80u);
  EXPECT_EQ(seg.regions[1].stats.pixels, 36);
  EXPECT_DOUBLE_EQ(seg.regions[1].stats.centroid_col, 62.5);
  EXPECT_DOUBLE_EQ(seg.regions[1].stats.centroid_row, 42.5);
  for (const int p : seg.regions[1].pixels) {
    EXPECT_GE(p % 80, 60);
    EXPECT_LT(p % 80, 66);
  }
  // The largest region is what segment_by_difference returns.
  std::vector<int> largest;
  const Segmentation one = segment_by_difference(img, empty, rule, &largest);
  EXPECT_TRUE(one.found);
  EXPECT_EQ(one.pixels, 80);
  EXPECT_EQ(largest, seg.regions[0].pixels);
}

TEST(Segmentation, EqualRegionsKeepRowMajorOrderAndAnEmptyTableHasNone) {
  const ImageF empty(40, 40, 1, 100.f);
  const SegmentedImage seg =
      segment_regions(scene(40, 40, {{25, 5, 31, 11}, {3, 20, 9, 26}}), empty, SegmentationRule{});
  ASSERT_EQ(seg.regions.size(), 2u);
  EXPECT_DOUBLE_EQ(seg.regions[0].stats.centroid_row, 7.5);  // the upper one starts first
  EXPECT_DOUBLE_EQ(seg.regions[1].stats.centroid_row, 22.5);
  const SegmentedImage none = segment_regions(empty, empty, SegmentationRule{});
  EXPECT_TRUE(none.regions.empty());
  EXPECT_FALSE(none.none.found);
  EXPECT_FALSE(segment_by_difference(empty, empty, SegmentationRule{}).found);
}

}  // namespace
}  // namespace graspcue
