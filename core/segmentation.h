#pragma once
// Segmenting an object by differencing an image against a second exposure of the empty scene: the
// experiment's visual servoing (app/trial/observe.h) and the render tests use the same function.
// The two exposures carry independent sensor noise, so the difference is noisy everywhere; the
// rule below is docs/physics.md, "Segmentation by differencing".
#include <vector>

#include "core/image.h"

namespace graspcue {

struct Segmentation {
  bool found = false;
  int pixels = 0;
  double centroid_col = 0, centroid_row = 0;  // mean column / row index of the region
  double noise = 0;      // robust std of the grey difference (1.4826 x its median |value|)
  int smoothing_px = 1;  // side of the box window the difference was averaged over (1 = none)
  double threshold = 0;  // the threshold applied to the (averaged) |difference|
};

struct SegmentationRule {
  double relative = 0.35;     // share of the 99th-percentile |difference|
  double min_diff = 6.0;      // smallest grey difference that can count as object
  double noise_sigmas = 4.0;  // the threshold is at least this many noise stds of the difference
  int min_pixels = 30;        // a region is the object only with at least this many pixels
};

// The largest 4-connected region where |grey - empty_grey| (averaged over a box window when the
// noise demands it) exceeds max(min_diff, relative * (99th percentile of the differences),
// noise_sigmas * noise) (the maximum difference instead of the percentile when that is at most
// min_diff, so that a small object is still found), and only if it has at least min_pixels
// pixels. The window is the smallest odd side (1, 3, ..., 9) whose averaged noise lets the object
// through: noise_sigmas x (noise / side) at most max(min_diff, relative x percentile).
// With `region`, it receives that region's pixels as indices row * width + col (empty when none
// was found).
Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey,
                                   const SegmentationRule& rule,
                                   std::vector<int>* region = nullptr);

// One region of a difference image: its statistics (found = true) and its pixels (indices
// row * width + col, ascending).
struct SegmentedRegion {
  Segmentation stats;
  std::vector<int> pixels;
};
// Every region of a difference image, for scenes with several objects (docs/physics.md,
// "Grasping in clutter").
struct SegmentedImage {
  Segmentation none;  // found = false, with the image's noise, smoothing and threshold
  std::vector<SegmentedRegion> regions;  // largest first; a tie keeps row-major order
};
// Every 4-connected region that segment_by_difference's rule accepts (at least min_pixels
// pixels), not only the largest: regions.front() is the one segment_by_difference returns.
SegmentedImage segment_regions(const ImageF& grey, const ImageF& empty_grey,
                               const SegmentationRule& rule);
// The same with the default noise_sigmas and min_pixels.
Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey, double relative,
                                   double min_diff);

}  // namespace graspcue
