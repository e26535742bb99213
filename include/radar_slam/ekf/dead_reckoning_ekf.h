// Dead-reckoning EKF (thesis §3.2.4, §4.3.2), free of ROS.
//
// State x = [px, py, yaw, v, w] in odom (m, m, rad, m/s, rad/s). Prediction
// integrates a constant speed and turn rate over dt (midpoint heading) with
// white acceleration noise on v and w; the update fuses a velocity
// measurement z = [v, w] (vehicle/twist, or any other velocity source with
// its own covariance). The result drifts like any dead reckoning: it is the
// odom -> base_link of REP-105, which SLAM later corrects with map -> odom.
#pragma once

#include "radar_slam/vehicle_noise.h"
#include <Eigen/Core>
#include <string>

#include "radar_slam/conventions.h"
#include "radar_slam/geometry.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

struct EkfOptions {
  double accel_sigma = 1.0;        // m/s^2, white acceleration noise (process)
  double yaw_accel_sigma = 1.0;    // rad/s^2, white yaw acceleration noise (process)
  double speed_sigma = kDefaultSpeedSigma;       // m/s, used when a measurement brings no variance
  double yaw_rate_sigma = kDefaultYawRateSigma;  // rad/s, likewise
  double initial_pose_sigma = 1e-3;  // m and rad: the odom origin is the start pose
  double initial_velocity_sigma = 1.0;
  double max_dt = 0.5;             // s; a longer gap is counted (and still predicted)
  // s; across a longer gap nothing is extrapolated: the pose stays where the
  // last measurement left it and the velocity restarts from the next one
  // (a +1000 s log gap once drove x to 2377 m).
  double max_gap = 5.0;

  // The settable keys with bounds, unit and meaning (src/ekf/dead_reckoning_ekf.cpp);
  // the defaults are the initialisers above. initial_*_sigma are not keys.
  static const OptionTable<EkfOptions>& table();
  // Throws OptionError naming the first option out of bounds, or max_gap below max_dt.
  void validate() const;
};

struct EkfState {
  Time stamp = 0.0;
  Eigen::Matrix<double, 5, 1> x = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 5, 5> P = Eigen::Matrix<double, 5, 5>::Identity();
  Pose2D pose() const { return {x(0), x(1), x(2)}; }
};

class DeadReckoningEkf {
 public:
  enum class Result { kOk, kInitialised, kTimeBackwards, kGap, kGapReset, kInvalid };

  explicit DeadReckoningEkf(const EkfOptions& o = EkfOptions());

  // Fuses one velocity measurement at time t. Variances <= 0 fall back to the
  // options. kTimeBackwards resets the filter to the origin at t.
  Result update(Time t, double speed, double yaw_rate, double speed_var = 0.0, double yaw_rate_var = 0.0);

  bool initialised() const { return initialised_; }
  const EkfState& state() const { return s_; }
  void reset();
  uint64_t gaps() const { return gaps_; }  // longer than max_dt (kGap and kGapReset)
  uint64_t gapResets() const { return gap_resets_; }  // longer than max_gap
  uint64_t resets() const { return resets_; }
  uint64_t invalid() const { return invalid_; }
  const EkfOptions& options() const { return o_; }

  static void predict(EkfState& s, double dt, const EkfOptions& o);

 private:
  EkfOptions o_;
  EkfState s_;
  bool initialised_ = false;
  uint64_t gaps_ = 0, gap_resets_ = 0, resets_ = 0, invalid_ = 0;
};

}  // namespace radar_slam
