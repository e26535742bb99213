// candump_to_bag's engine: the aggregator and the odometry EKF run offline,
// without a master, from a candump log into a bag with radar/points,
// radar/detections, vehicle/twist, odometry, /tf (odom -> base_link) and
// /tf_static (base_link -> radar_*). The simulator writes its bags with it.
#pragma once

#include "radar_slam/vehicle_noise.h"
#include <rosbag/bag.h>

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/ego/twist_filter.h"
#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/ekf/velocity_fusion.h"

namespace radar_slam {

struct CandumpToBagOptions {
  std::string config;             // vehicle YAML (config/tuktuk.yaml)
  double speed_sigma = kDefaultSpeedSigma;       // m/s, vehicle/twist covariance
  double yaw_rate_sigma = kDefaultYawRateSigma;  // rad/s
  // --set aggregation.KEY=VALUE, applied over the configuration's `aggregation:` section.
  std::vector<std::pair<std::string, std::string>> aggregation_settings;
  bool write_detections = true;   // radar/detections (the largest topic)
  bool ego_motion = false;        // run the Doppler ego-motion on every cloud, write radar/ego_twist
  EgoMotionOptions ego;           // --set ego.KEY=VALUE
  bool ego_filter = false;        // with ego_motion: also radar/ego_twist_filtered (EgoTwistFilter)
  EgoTwistFilterOptions ego_filter_options;
  // --set odometry.KEY=VALUE. fusion.ekf is the plain EKF's options; with
  // fusion.use_radar_velocity (needs ego_motion) odometry comes from
  // VelocityFusionEkf instead of DeadReckoningEkf.
  VelocityFusionOptions fusion;
  // Called now and then with the fraction of the log read (0..1).
  std::function<void(double)> progress;
};

struct CandumpToBagReport {
  uint64_t frames = 0, bad_lines = 0, clouds = 0, points = 0, cycles = 0, short_cycles = 0, twists = 0;
  uint64_t ego_twists = 0;                   // radar/ego_twist written
  std::map<std::string, uint64_t> ego_refused;  // cycles without an ego-motion, by reason
  VelocityFusionEkf::Counts fusion;             // with fusion.use_radar_velocity
  uint64_t used = 0, padded = 0;              // frames decoded and used (of which padded beyond the DBC length)
  uint64_t ignored = 0;                        // rejected by design: unknown_id, vehicle_copy_ignored
  std::map<std::string, uint64_t> rejected;  // by reason (incl. bad_log_line and the ignored ones)
  std::vector<std::string> first_errors;     // "file:line: reason", at most 20
  // Log time gaps longer than the EKF's max_gap and jumps back (the first 20 as "file:line: ...").
  uint64_t odometry_gaps = 0, odometry_resets = 0;
  std::vector<std::string> warnings;
  double start = 0.0, end = 0.0;             // log time span, s
};

// Throws std::runtime_error (config, DBC, unreadable log) with a one-line reason.
CandumpToBagReport candumpToBag(const std::string& candump_path, rosbag::Bag& bag, const CandumpToBagOptions& o);

}  // namespace radar_slam
