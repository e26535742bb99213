// Odometry EKF fusing the vehicle's wheel speed and gyro with the radars'
// Doppler ego-motion (radar/ego_twist), free of ROS.
//
// State x = [px, py, yaw, v, w, ks, bg, kg]: the dead-reckoning state of
// DeadReckoningEkf (same prediction) plus the vehicle sensors' errors that
// the radar makes observable: the wheel-speed scale error ks, the gyro bias
// bg (a random walk) and the gyro scale error kg. Measurements:
//
//     wheel speed  z = (1 + ks) v
//     gyro         z = (1 + kg) w + bg
//     radar        z = [v, w]          (covariance from the ego-motion fit)
//
// Without radar the error states are unobservable; they are then held at
// zero with zero variance and the filter is DeadReckoningEkf exactly. With
// radar the measurement updates leave the pose alone (its gain rows are
// zero): the pose is integrated from the filtered velocity only, so that a
// refined wheel scale or gyro bias never makes odom jump.
//
// Radar estimates arrive late (a cycle is published after its last unit, and
// is stamped at the mean measurement time). A measurement older than the
// newest one, but within `reorder_window`, is put in its place in time: the
// filter goes back to the state before it and re-applies the later ones.
#pragma once

#include <Eigen/Core>
#include <deque>

#include "radar_slam/ekf/dead_reckoning_ekf.h"

namespace radar_slam {

struct VelocityFusionOptions {
  EkfOptions ekf;                   // process noise, fallback sigmas, max_dt (shared with the plain EKF)
  bool use_wheel_speed = true;      // fuse the wheel speed of vehicle/twist
  bool use_gyro = true;             // fuse the yaw rate of vehicle/twist
  bool use_radar_velocity = false;  // fuse radar/ego_twist
  bool estimate_sensor_errors = true;  // with radar: estimate ks, bg, kg
  double wheel_scale_sigma = 0.03;  // prior of ks (relative)
  double gyro_bias_sigma = 0.005;   // rad/s, prior of bg
  double gyro_bias_walk = 1e-4;     // rad/s/sqrt(s), random walk of bg
  double gyro_scale_sigma = 0.03;   // prior of kg (relative)
  double radar_gate = 16.0;         // chi-square(2) gate on a radar innovation (0: none)
  double reorder_window = 0.5;      // s, how late a measurement may come and still be put in order

  // EkfOptions' keys (the member `ekf`) and the fusion's own, with bounds
  // (src/ekf/velocity_fusion.cpp); the defaults are the initialisers above.
  static const OptionTable<VelocityFusionOptions>& table();
  // Throws OptionError naming the first option out of bounds, max_gap below
  // max_dt, or use_wheel_speed / use_gyro false without use_radar_velocity.
  void validate() const;
};

class VelocityFusionEkf {
 public:
  enum class Result { kOk, kInitialised, kReordered, kTimeBackwards, kGap, kInvalid, kTooLate, kGated, kUnused };
  using Vec = Eigen::Matrix<double, 8, 1>;
  using Mat = Eigen::Matrix<double, 8, 8>;

  explicit VelocityFusionEkf(const VelocityFusionOptions& o = VelocityFusionOptions());

  // vehicle/twist: wheel speed and gyro yaw rate (variances <= 0: the options' sigmas).
  Result addVehicle(Time t, double speed, double yaw_rate, double speed_var = 0.0, double yaw_rate_var = 0.0);
  // radar/ego_twist: forward speed and yaw rate with their 2x2 covariance.
  Result addRadar(Time t, double speed, double yaw_rate, const Eigen::Matrix2d& cov);

  bool initialised() const { return initialised_; }
  Time stamp() const { return stamp_; }
  const Vec& x() const { return x_; }
  const Mat& P() const { return P_; }
  // The dead-reckoning part (pose, speed, yaw rate) for odometry messages.
  EkfState state() const;
  const VelocityFusionOptions& options() const { return o_; }
  bool errorsEstimated() const { return errors_; }

  struct Counts {
    uint64_t vehicle = 0, radar = 0, reordered = 0, too_late = 0, gated = 0, gaps = 0, resets = 0, invalid = 0;
  };
  const Counts& counts() const { return n_; }

 private:
  struct Meas {
    Time t = 0.0;
    bool radar = false;
    double z0 = 0.0, z1 = 0.0;
    Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
    Vec x_before = Vec::Zero();  // state before this measurement
    Mat P_before = Mat::Zero();
    Time stamp_before = 0.0;
    bool init_before = false;
  };
  Result add(Meas m);
  Result apply(const Meas& m, bool count = true);  // predict to m.t and update
  void predict(double dt);
  void reset();

  VelocityFusionOptions o_;
  bool errors_;
  Vec x_;
  Mat P_;
  Time stamp_ = 0.0;
  bool initialised_ = false;
  std::deque<Meas> history_;
  Counts n_;
};

}  // namespace radar_slam
