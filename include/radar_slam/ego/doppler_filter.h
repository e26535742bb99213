// Doppler-consistency ghost rejection, a stage before the converters (DDAF or
// closest), free of ROS. Per cloud, the ego-motion is estimated from the
// cloud itself (EgoMotionEstimator); a detection whose range rate disagrees
// with the range rate a stationary target at its position would show,
// |range_rate - predicted| > max_residual, is dropped: multi-bounce returns
// (n times the range rate of the surface they bounce off) and moving
// objects. Mirror images of static objects behind a metal wall are
// consistent with a static world and are not caught here.
//
// Every point is counted by what happened to it: kept, dropped as
// inconsistent, or kept unjudged because its cycle gave no ego-motion (the
// refusal reason counted by the estimator) or its unit has no mount.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

struct DopplerFilterOptions {
  bool enabled = false;        // the stage runs at all
  double max_residual = 0.3;   // m/s, |measured - static-world range rate| of a kept detection
  EgoMotionOptions ego;        // the per-cloud ego-motion

  // The keys of `radar_slam_offline --set doppler.KEY` (src/ego/doppler_filter.cpp).
  static const OptionTable<DopplerFilterOptions>& table();
};

struct DopplerFilterStats {
  uint64_t clouds = 0, clouds_unjudged = 0;  // clouds, and those without an ego-motion
  uint64_t kept = 0, dropped_inconsistent = 0, kept_unjudged = 0;
};

class DopplerFilter {
 public:
  // Throws std::invalid_argument on options out of range.
  DopplerFilter(const std::vector<Mount>& mounts, const DopplerFilterOptions& o);

  // Removes the inconsistent points from `c` (order kept). `kept` (optional)
  // gets one flag per input point: 1 when it stays.
  void apply(Cloud& c, std::vector<uint8_t>* kept = nullptr);

  const DopplerFilterStats& stats() const { return stats_; }
  const EgoMotionStats& egoStats() const { return est_.stats(); }
  const DopplerFilterOptions& options() const { return o_; }

 private:
  DopplerFilterOptions o_;
  EgoMotionEstimator est_;
  DopplerFilterStats stats_;
};

}  // namespace radar_slam
