#pragma once
// Segmenting an object by differencing an image against one of the empty scene: the experiment's
// visual servoing (app/trial/observe.h) and the render tests use the same function.
#include <vector>

#include "core/image.h"

namespace graspcue {

struct Segmentation {
  bool found = false;
  int pixels = 0;
  double centroid_col = 0, centroid_row = 0;  // mean column / row index of the region
};

// The largest 4-connected region where |grey - empty_grey| exceeds
// max(min_diff, relative * (99th percentile of the differences)) (the maximum difference instead
// of the percentile when that is at most min_diff, so that a small object is still found).
// With `region`, it receives that region's pixels as indices row * width + col (empty when none
// was found).
Segmentation segment_by_difference(const ImageF& grey, const ImageF& empty_grey, double relative,
                                   double min_diff, std::vector<int>* region = nullptr);

}  // namespace graspcue
