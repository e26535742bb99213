// Test helper: the SLAM pipeline over a synthetic garage drive.
#pragma once

#include <memory>

#include "radar_slam/slam/metrics.h"
#include "radar_slam/slam/pipeline.h"
#include "radar_slam/slam/synthetic_garage.h"

namespace radar_slam {
namespace slam {

inline std::unique_ptr<SlamPipeline> runGarage(const SlamOptions& opt, const GarageData& d) {
  std::unique_ptr<SlamPipeline> p(new SlamPipeline(opt));
  size_t oi = 0;
  for (const Scan& s : d.scans) {
    Time first, last;
    beamTimeSpan(s, &first, &last);
    while (oi < d.odometry.size() && d.odometry[oi].t <= last + 0.02) {
      p->addOdometry(d.odometry[oi].t, d.odometry[oi].pose);
      ++oi;
    }
    p->addScan(s, Pose2D{}, s.stamp);
    p->process(s.stamp);
  }
  p->finish();
  return p;
}

inline std::vector<StampedPose> odometryOver(const GarageData& d, const std::vector<StampedPose>& traj) {
  std::vector<StampedPose> o;
  for (const auto& q : d.odometry)
    if (!traj.empty() && q.t >= traj.front().t && q.t <= traj.back().t) o.push_back(q);
  return o;
}

inline SlamOptions defaultOptions() {
  SlamOptions o;
  o.engine.ini_file = CONFIG_DIR "/graphslam.ini";
  return o;
}

}  // namespace slam
}  // namespace radar_slam
