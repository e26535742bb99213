// A temporal filter over the per-cycle Doppler ego-motion, free of ROS: a
// Kalman filter with state (vx, vy, w) and their rates of change, a
// constant-acceleration model driven by white jerk, and each cycle's estimate
// (EgoMotion, with its 3x3 covariance) as the measurement. The per-cycle
// estimate stays what it is (radar/ego_twist); this is a separate output
// (radar/ego_twist_filtered), the kind of figure radar-inertial odometry
// papers report when they filter over time. It is causal (no look-ahead):
// every output is the filtered state at that cycle's stamp.
//
// A gap longer than max_gap, or time going backwards, restarts it from the
// cycle at hand (counted).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "radar_slam/ego/ego_motion.h"

namespace radar_slam {

struct EgoTwistFilterOptions {
  double jerk_linear = 1.0;   // m/s^3, white-jerk density (sqrt) of vx and vy
  double jerk_yaw = 0.55;     // rad/s^3, of the yaw rate
  double max_gap = 0.5;       // s between cycles, longer restarts the filter
  void validate() const;      // throws std::invalid_argument naming the option
};

class EgoTwistFilter {
 public:
  explicit EgoTwistFilter(const EgoTwistFilterOptions& o = EgoTwistFilterOptions());

  // Adds one cycle's estimate and returns the filtered twist at its stamp
  // (the same fields; cov the filter's 3x3 velocity covariance).
  EgoMotion update(const EgoMotion& m);

  uint64_t restarts() const { return restarts_; }

 private:
  EgoTwistFilterOptions o_;
  bool init_ = false;
  double t_ = 0.0;
  Eigen::Matrix<double, 6, 1> x_;  // vx, vy, w, then their rates
  Eigen::Matrix<double, 6, 6> P_;
  uint64_t restarts_ = 0;
};

}  // namespace radar_slam
