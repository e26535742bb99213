#include "radar_slam/ekf/velocity_fusion.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace radar_slam {

const OptionTable<VelocityFusionOptions>& VelocityFusionOptions::table() {
  using O = VelocityFusionOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    const bool open = true;  // the lower bound itself excluded
    t.include(EkfOptions::table(), [](O& o) -> EkfOptions& { return o.ekf; });
    t.flag("use_radar_velocity", [](O& o) -> bool& { return o.use_radar_velocity; },
           "fuse radar/ego_twist (Doppler ego-motion)");
    t.flag("use_wheel_speed", [](O& o) -> bool& { return o.use_wheel_speed; },
           "fuse the speed of vehicle/twist (false: the radar instead)");
    t.flag("use_gyro", [](O& o) -> bool& { return o.use_gyro; }, "fuse the yaw rate of vehicle/twist");
    t.flag("estimate_sensor_errors", [](O& o) -> bool& { return o.estimate_sensor_errors; },
           "with radar: estimate wheel scale, gyro bias and gyro scale");
    t.real("wheel_scale_sigma", [](O& o) -> double& { return o.wheel_scale_sigma; }, 0.0, 1.0, "",
           "prior sigma of the wheel-speed scale error (relative)", false, open);
    t.real("gyro_bias_sigma", [](O& o) -> double& { return o.gyro_bias_sigma; }, 0.0, 10.0, "rad/s",
           "prior sigma of the gyro bias", false, open);
    t.real("gyro_bias_walk", [](O& o) -> double& { return o.gyro_bias_walk; }, 0.0, 10.0, "rad/s/sqrts",
           "random walk of the gyro bias");
    t.real("gyro_scale_sigma", [](O& o) -> double& { return o.gyro_scale_sigma; }, 0.0, 1.0, "",
           "prior sigma of the gyro scale error (relative)", false, open);
    t.real("radar_gate", [](O& o) -> double& { return o.radar_gate; }, 0.0, 1e6, "",
           "chi-square(2) gate on a radar innovation (0: none)");
    t.real("reorder_window", [](O& o) -> double& { return o.reorder_window; }, 0.0, 60.0, "s",
           "a measurement this late is put in time order");
    return t;
  }();
  return t;
}

void VelocityFusionOptions::validate() const {
  table().checkBounds(*this);
  ekf.validate();
  if (!use_radar_velocity && (!use_wheel_speed || !use_gyro))
    throw OptionError("parameters 'use_wheel_speed' and 'use_gyro' can be false only with use_radar_velocity");
}

VelocityFusionEkf::VelocityFusionEkf(const VelocityFusionOptions& o)
    : o_(o), errors_(o.use_radar_velocity && o.estimate_sensor_errors) {
  DeadReckoningEkf check(o_.ekf);  // validates the shared options
  if (!(o_.wheel_scale_sigma > 0 && o_.gyro_bias_sigma > 0 && o_.gyro_bias_walk >= 0 && o_.gyro_scale_sigma > 0))
    throw std::invalid_argument("fusion options: the sensor-error sigmas must be > 0 (the bias walk >= 0)");
  if (!(o_.reorder_window >= 0.0)) throw std::invalid_argument("fusion options: reorder_window must be >= 0");
  if (!std::isfinite(o_.radar_gate)) throw std::invalid_argument("fusion options: radar_gate must be finite");
  reset();
  n_.resets = 0;
}

void VelocityFusionEkf::reset() {
  x_.setZero();
  P_.setZero();
  const double p2 = o_.ekf.initial_pose_sigma * o_.ekf.initial_pose_sigma;
  const double v2 = o_.ekf.initial_velocity_sigma * o_.ekf.initial_velocity_sigma;
  P_.diagonal().head<5>() << p2, p2, p2, v2, v2;
  if (errors_) {
    P_(5, 5) = o_.wheel_scale_sigma * o_.wheel_scale_sigma;
    P_(6, 6) = o_.gyro_bias_sigma * o_.gyro_bias_sigma;
    P_(7, 7) = o_.gyro_scale_sigma * o_.gyro_scale_sigma;
  }
  stamp_ = 0.0;
  initialised_ = false;
  history_.clear();
  ++n_.resets;
}

EkfState VelocityFusionEkf::state() const {
  EkfState s;
  s.stamp = stamp_;
  s.x = x_.head<5>();
  s.P = P_.topLeftCorner<5, 5>();
  return s;
}

// The prediction of DeadReckoningEkf::predict on the first five states; the
// sensor errors are constant but for the gyro bias's random walk.
void VelocityFusionEkf::predict(double dt) {
  if (dt <= 0.0) return;
  const double th = x_(2), v = x_(3), w = x_(4);
  const double thm = th + 0.5 * w * dt;
  const double c = std::cos(thm), sn = std::sin(thm);
  x_(0) += v * c * dt;
  x_(1) += v * sn * dt;
  x_(2) = wrapAngle(th + w * dt);
  Mat F = Mat::Identity();
  F(0, 2) = -v * sn * dt;
  F(0, 3) = c * dt;
  F(0, 4) = -v * sn * 0.5 * dt * dt;
  F(1, 2) = v * c * dt;
  F(1, 3) = sn * dt;
  F(1, 4) = v * c * 0.5 * dt * dt;
  F(2, 4) = dt;
  Eigen::Matrix<double, 8, 3> G = Eigen::Matrix<double, 8, 3>::Zero();
  G(0, 0) = 0.5 * dt * dt * c;
  G(1, 0) = 0.5 * dt * dt * sn;
  G(2, 1) = 0.5 * dt * dt;
  G(3, 0) = dt;
  G(4, 1) = dt;
  G(6, 2) = 1.0;
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Q(0, 0) = o_.ekf.accel_sigma * o_.ekf.accel_sigma / dt;
  Q(1, 1) = o_.ekf.yaw_accel_sigma * o_.ekf.yaw_accel_sigma / dt;
  Q(2, 2) = errors_ ? o_.gyro_bias_walk * o_.gyro_bias_walk * dt : 0.0;
  P_ = F * P_ * F.transpose() + G * Q * G.transpose();
}

VelocityFusionEkf::Result VelocityFusionEkf::apply(const Meas& m, bool count) {
  Result r = Result::kOk;
  if (!initialised_) {
    stamp_ = m.t;
    initialised_ = true;
    r = Result::kInitialised;
  } else {
    const double dt = m.t - stamp_;
    if (dt > o_.ekf.max_dt) {
      if (count) ++n_.gaps;
      r = Result::kGap;
    }
    predict(dt);
    stamp_ = std::max(stamp_, m.t);
  }
  // Rows of the measurement model: h(x), its Jacobian H and the variance R.
  Eigen::Matrix<double, 2, 8> H = Eigen::Matrix<double, 2, 8>::Zero();
  Eigen::Vector2d innov = Eigen::Vector2d::Zero();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  int rows = 0;
  if (m.radar) {
    H(0, 3) = 1.0;
    H(1, 4) = 1.0;
    innov << m.z0 - x_(3), m.z1 - x_(4);
    R = m.R;
    rows = 2;
  } else {
    if (o_.use_wheel_speed) {
      H(rows, 3) = 1.0 + x_(5);
      H(rows, 5) = x_(3);
      innov(rows) = m.z0 - (1.0 + x_(5)) * x_(3);
      R(rows, rows) = m.R(0, 0);
      ++rows;
    }
    if (o_.use_gyro) {
      H(rows, 4) = 1.0 + x_(7);
      H(rows, 6) = 1.0;
      H(rows, 7) = x_(4);
      innov(rows) = m.z1 - ((1.0 + x_(7)) * x_(4) + x_(6));
      R(rows, rows) = m.R(1, 1);
      ++rows;
    }
  }
  if (rows == 0) return r;  // prediction only (the vehicle's signals are not fused)
  const auto Hr = H.topRows(rows);
  const Eigen::MatrixXd S = Hr * P_ * Hr.transpose() + R.topLeftCorner(rows, rows);
  const Eigen::VectorXd y = innov.head(rows);
  const Eigen::LDLT<Eigen::MatrixXd> Sd(S);
  if (m.radar && o_.radar_gate > 0.0 && y.dot(Sd.solve(y)) > o_.radar_gate) {
    if (count) ++n_.gated;
    return Result::kGated;
  }
  Eigen::MatrixXd K = P_ * Hr.transpose() * Sd.solve(Eigen::MatrixXd::Identity(rows, rows));
  // With the radar, the pose is only ever integrated from the filtered velocity,
  // never corrected: a late radar estimate that refines the wheel scale or the
  // gyro bias would otherwise move the pose by distance x correction, a jump
  // in odom (REP-105 wants it continuous). The Joseph form below keeps P
  // right for this (sub-optimal) gain.
  if (o_.use_radar_velocity) K.topRows<3>().setZero();
  x_ += K * y;
  x_(2) = wrapAngle(x_(2));
  const Mat IKH = Mat::Identity() - K * Hr;
  P_ = IKH * P_ * IKH.transpose() + K * R.topLeftCorner(rows, rows) * K.transpose();
  return r;
}

VelocityFusionEkf::Result VelocityFusionEkf::add(Meas m) {
  if (!std::isfinite(m.t) || !std::isfinite(m.z0) || !std::isfinite(m.z1) || !m.R.allFinite()) {
    ++n_.invalid;
    return Result::kInvalid;
  }
  auto saveBefore = [this](Meas& q) {
    q.x_before = x_;
    q.P_before = P_;
    q.stamp_before = stamp_;
    q.init_before = initialised_;
  };
  Result r;
  if (!initialised_ || m.t >= stamp_) {
    saveBefore(m);
    r = apply(m);
    history_.push_back(m);
  } else if (m.t >= stamp_ - o_.reorder_window && !history_.empty() && m.t >= history_.front().t) {
    size_t k = 0;
    while (k < history_.size() && history_[k].t <= m.t) ++k;
    x_ = history_[k].x_before;
    P_ = history_[k].P_before;
    stamp_ = history_[k].stamp_before;
    initialised_ = history_[k].init_before;
    history_.insert(history_.begin() + static_cast<long>(k), m);
    Result rk = Result::kOk;
    for (size_t i = k; i < history_.size(); ++i) {
      saveBefore(history_[i]);
      // Only the new measurement counts; the later ones were counted the first time.
      const Result ri = apply(history_[i], i == k);
      if (i == k) rk = ri;
    }
    ++n_.reordered;
    if (rk == Result::kGated) return rk;
    r = Result::kReordered;
  } else if (m.radar) {
    ++n_.too_late;
    return Result::kTooLate;
  } else {
    reset();
    saveBefore(m);
    apply(m);
    history_.push_back(m);
    r = Result::kTimeBackwards;
  }
  while (!history_.empty() && history_.front().t < stamp_ - o_.reorder_window) history_.pop_front();
  return r;
}

VelocityFusionEkf::Result VelocityFusionEkf::addVehicle(Time t, double speed, double yaw_rate, double speed_var,
                                                        double yaw_rate_var) {
  Meas m;
  m.t = t;
  m.radar = false;
  m.z0 = speed;
  m.z1 = yaw_rate;
  m.R.setZero();
  m.R(0, 0) = speed_var > 0.0 ? speed_var : o_.ekf.speed_sigma * o_.ekf.speed_sigma;
  m.R(1, 1) = yaw_rate_var > 0.0 ? yaw_rate_var : o_.ekf.yaw_rate_sigma * o_.ekf.yaw_rate_sigma;
  const Result r = add(m);
  if (r != Result::kInvalid) ++n_.vehicle;
  return r;
}

VelocityFusionEkf::Result VelocityFusionEkf::addRadar(Time t, double speed, double yaw_rate, const Eigen::Matrix2d& cov) {
  if (!o_.use_radar_velocity) return Result::kUnused;
  Meas m;
  m.t = t;
  m.radar = true;
  m.z0 = speed;
  m.z1 = yaw_rate;
  m.R = 0.5 * (cov + cov.transpose());
  if (!(m.R(0, 0) > 0.0 && m.R(1, 1) > 0.0 && m.R.determinant() > 0.0)) {
    ++n_.invalid;
    return Result::kInvalid;
  }
  const Result r = add(m);
  if (r != Result::kInvalid) ++n_.radar;
  return r;
}

}  // namespace radar_slam
