#pragma once
// The vision module in one include: options, kernels and steering, per-image planes, features.
#include "vision/features.h"
#include "vision/filters.h"
#include "vision/options.h"
#include "vision/planes.h"
