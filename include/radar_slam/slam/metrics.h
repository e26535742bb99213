// Trajectory error (Sturm et al. 2012): ATE = RMSE of the translation over
// time-matched poses, raw and after the rigid SE(2) alignment that minimises
// it (Umeyama without scale).
#pragma once

#include <vector>

#include "radar_slam/geometry.h"

namespace radar_slam {
namespace slam {

struct AteResult {
  double unaligned = 0.0;  // m
  double aligned = 0.0;    // m
  size_t matched = 0;
};

// Each estimated pose is matched to the ground truth interpolated at its time
// (no match outside the ground truth's span).
AteResult computeAte(const std::vector<StampedPose>& estimate, const std::vector<StampedPose>& ground_truth);

}  // namespace slam
}  // namespace radar_slam
