// candump_to_bag's engine: the aggregator and the odometry EKF run offline,
// without a master, from a candump log into a bag with radar/points,
// radar/detections, vehicle/twist, odometry, /tf (odom -> base_link) and
// /tf_static (base_link -> radar_*). The simulator writes its bags with it.
#pragma once

#include <rosbag/bag.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "radar_slam/ekf/dead_reckoning_ekf.h"

namespace radar_slam {

struct CandumpToBagOptions {
  std::string config;             // vehicle YAML (config/tuktuk.yaml)
  double speed_sigma = 0.05;      // m/s, vehicle/twist covariance
  double yaw_rate_sigma = 0.005;  // rad/s
  EkfOptions ekf;
  bool write_detections = true;   // radar/detections (the largest topic)
  // Called now and then with the fraction of the log read (0..1).
  std::function<void(double)> progress;
};

struct CandumpToBagReport {
  uint64_t frames = 0, bad_lines = 0, clouds = 0, points = 0, cycles = 0, short_cycles = 0, twists = 0;
  std::map<std::string, uint64_t> rejected;  // by reason
  std::vector<std::string> first_errors;     // "file:line: reason", at most 20
  // Log time gaps longer than the EKF's max_gap and jumps back (the first 20 as "file:line: ...").
  uint64_t odometry_gaps = 0, odometry_resets = 0;
  std::vector<std::string> warnings;
  double start = 0.0, end = 0.0;             // log time span, s
};

// Throws std::runtime_error (config, DBC, unreadable log) with a one-line reason.
CandumpToBagReport candumpToBag(const std::string& candump_path, rosbag::Bag& bag, const CandumpToBagOptions& o);

}  // namespace radar_slam
