// COCO RLE and bounding boxes of masks (app/lib/dataset.h): hand-computed answers.
#include <gtest/gtest.h>

#include <algorithm>

#include "app/lib/dataset.h"

namespace graspcue::app {
namespace {

TEST(DatasetRle, EmptyMaskIsOneBackgroundRun) {
  Image8 m(4, 3);
  EXPECT_EQ(mask_to_rle_counts(m), (std::vector<uint32_t>{12}));
  int bbox[4] = {-1, -1, -1, -1};
  int64_t area = -1;
  EXPECT_FALSE(mask_bbox(m, bbox, &area));
  EXPECT_EQ(bbox[0], -1);
  EXPECT_EQ(area, -1);
}

TEST(DatasetRle, FullMaskStartsWithEmptyBackgroundRun) {
  Image8 m(4, 3, 1, 255);
  EXPECT_EQ(mask_to_rle_counts(m), (std::vector<uint32_t>{0, 12}));
  int bbox[4];
  int64_t area = 0;
  ASSERT_TRUE(mask_bbox(m, bbox, &area));
  EXPECT_EQ(bbox[0], 0);
  EXPECT_EQ(bbox[1], 0);
  EXPECT_EQ(bbox[2], 4);
  EXPECT_EQ(bbox[3], 3);
  EXPECT_EQ(area, 12);
}

TEST(DatasetRle, RunsAreColumnMajor) {
  // 3 columns x 2 rows:      column-major sequence (x=0: rows 0,1; x=1: ...):
  //   row 0:  0 1 1          0 1 | 1 0 | 1 1   -> runs 1 (bg), 2 (fg), 1 (bg), 2 (fg)
  //   row 1:  1 0 1
  Image8 m(3, 2);
  m.at(1, 0) = 255;
  m.at(2, 0) = 255;
  m.at(0, 1) = 255;
  m.at(2, 1) = 255;
  EXPECT_EQ(mask_to_rle_counts(m), (std::vector<uint32_t>{1, 2, 1, 2}));
  int bbox[4];
  int64_t area = 0;
  ASSERT_TRUE(mask_bbox(m, bbox, &area));
  EXPECT_EQ(bbox[0], 0);
  EXPECT_EQ(bbox[1], 0);
  EXPECT_EQ(bbox[2], 3);
  EXPECT_EQ(bbox[3], 2);
  EXPECT_EQ(area, 4);
  // Row-major order would give 1, 3, 1, 1: the transposed image's runs.
}

TEST(DatasetRle, SinglePixelBoxAndRuns) {
  Image8 m(5, 4);
  m.at(3, 2) = 1;  // any non-zero value is foreground
  // Column-major position of (x=3, y=2): 3 * 4 + 2 = 14; then 20 - 15 = 5 background pixels.
  EXPECT_EQ(mask_to_rle_counts(m), (std::vector<uint32_t>{14, 1, 5}));
  int bbox[4];
  int64_t area = 0;
  ASSERT_TRUE(mask_bbox(m, bbox, &area));
  EXPECT_EQ(bbox[0], 3);
  EXPECT_EQ(bbox[1], 2);
  EXPECT_EQ(bbox[2], 1);
  EXPECT_EQ(bbox[3], 1);
  EXPECT_EQ(area, 1);
}

TEST(DatasetRle, CountsSumToPixelsAndAlternate) {
  // A disc: runs sum to w*h, foreground runs (odd positions) sum to the area.
  Image8 m(17, 11);
  int64_t expected_area = 0;
  for (int y = 0; y < 11; ++y) {
    for (int x = 0; x < 17; ++x) {
      if ((x - 8) * (x - 8) + (y - 5) * (y - 5) <= 16) {
        m.at(x, y) = 255;
        ++expected_area;
      }
    }
  }
  const auto counts = mask_to_rle_counts(m);
  uint64_t total = 0, fg = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    total += counts[i];
    if (i % 2 == 1) fg += counts[i];
    if (i > 0) {
      EXPECT_GT(counts[i], 0u) << "only the first run may be empty";
    }
  }
  EXPECT_EQ(total, 17u * 11u);
  EXPECT_EQ(static_cast<int64_t>(fg), expected_area);
  int bbox[4];
  int64_t area = 0;
  ASSERT_TRUE(mask_bbox(m, bbox, &area));
  EXPECT_EQ(bbox[0], 4);
  EXPECT_EQ(bbox[1], 1);
  EXPECT_EQ(bbox[2], 9);
  EXPECT_EQ(bbox[3], 9);
  EXPECT_EQ(area, expected_area);
}

TEST(DatasetLabels, StemsAndContractColumns) {
  EXPECT_EQ(dataset_image_stem(0), "000000");
  EXPECT_EQ(dataset_image_stem(42), "000042");
  EXPECT_EQ(dataset_image_stem(1234567), "1234567");
  const auto& cols = dataset_label_columns();
  for (const char* c : {"object", "pose_x_m", "pose_y_m", "pose_yaw_deg", "fingers", "theta_H_deg",
                        "mu0", "probes", "noise", "seed"}) {
    EXPECT_NE(std::find(cols.begin(), cols.end(), c), cols.end()) << c;
  }
}

// The runs straight from their definition: every pixel in column-major order.
std::vector<uint32_t> runs_by_definition(const Image8& m) {
  std::vector<uint32_t> counts = {0};
  bool current = false;
  for (int x = 0; x < m.width; ++x) {
    for (int y = 0; y < m.height; ++y) {
      const bool on = m.at(x, y) != 0;
      if (on != current) {
        counts.push_back(0);
        current = on;
      }
      ++counts.back();
    }
  }
  return counts;
}

// mask_to_rle_counts walks only the columns of the mask's box: the same runs for rectangles and
// scattered pixels anywhere, touching the first or the last column or both, and ending on the
// object in the last column.
TEST(DatasetRle, TheBoxedWalkGivesTheRunsOfTheDefinition) {
  uint32_t state = 12345;
  auto next = [&state] { return state = state * 1664525u + 1013904223u; };
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + static_cast<int>(next() % 13), h = 1 + static_cast<int>(next() % 9);
    Image8 m(w, h);
    const int x0 = static_cast<int>(next() % w), x1 = x0 + static_cast<int>(next() % (w - x0));
    const int y0 = static_cast<int>(next() % h), y1 = y0 + static_cast<int>(next() % (h - y0));
    const int kind = trial % 3;  // a filled box, scattered pixels inside it, or nothing
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (kind == 0 || (kind == 1 && next() % 3 == 0)) m.at(x, y) = 255;
      }
    }
    EXPECT_EQ(mask_to_rle_counts(m), runs_by_definition(m)) << "trial " << trial;
  }
  Image8 last(4, 3);
  last.at(3, 2) = 255;  // the image's last pixel
  EXPECT_EQ(mask_to_rle_counts(last), (std::vector<uint32_t>{11, 1}));
}

}  // namespace
}  // namespace graspcue::app
