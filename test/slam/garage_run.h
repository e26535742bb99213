// Test helper: the SLAM pipeline over a synthetic garage drive.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "radar_slam/slam/metrics.h"
#include "radar_slam/slam/slam_pipeline.h"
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

// config/graphslam.ini with the node decider's yaw noise set to the synthetic
// garage's odometry (a random walk of odom_yaw_walk per sqrt(m), no gyro scale
// error) instead of the simulated vehicle's far better gyro the shipped file
// describes: the noise model has to match the sensor.
inline std::string syntheticGarageIni() {
  static const std::string path = [] {
    std::ifstream in(CONFIG_DIR "/graphslam.ini");
    std::stringstream out;
    const GarageOptions g;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("odom_sigma_yaw_deg_per_sqrt_m", 0) == 0)
        line = "odom_sigma_yaw_deg_per_sqrt_m = " + std::to_string(g.odom_yaw_walk * 180.0 / M_PI);
      else if (line.rfind("odom_sigma_yaw_min_deg", 0) == 0)
        line = "odom_sigma_yaw_min_deg = 0.1";
      else if (line.rfind("odom_sigma_yaw_per_rad", 0) == 0)
        line = "odom_sigma_yaw_per_rad = 0";
      out << line << "\n";
    }
    const std::string p = std::string(::testing::TempDir()) + "graphslam_synthetic_garage.ini";
    std::ofstream(p) << out.str();
    return p;
  }();
  return path;
}

inline SlamOptions defaultOptions() {
  SlamOptions o;
  o.engine.ini_file = syntheticGarageIni();
  return o;
}

}  // namespace slam
}  // namespace radar_slam
