#include "radar_slam/ekf/dead_reckoning_ekf.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace radar_slam {

const OptionTable<EkfOptions>& EkfOptions::table() {
  using O = EkfOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    const bool open = true;  // the lower bound itself excluded
    t.real("accel_sigma", [](O& o) -> double& { return o.accel_sigma; }, 0.0, 1000.0, "m/s^2/sqrtHz",
           "white acceleration noise", false, open);
    t.real("yaw_accel_sigma", [](O& o) -> double& { return o.yaw_accel_sigma; }, 0.0, 1000.0, "rad/s^2/sqrtHz",
           "white yaw acceleration noise", false, open);
    t.real("speed_sigma", [](O& o) -> double& { return o.speed_sigma; }, 0.0, 100.0, "m/s",
           "used when a measurement has no variance", false, open);
    t.real("yaw_rate_sigma", [](O& o) -> double& { return o.yaw_rate_sigma; }, 0.0, 100.0, "rad/s",
           "used when a measurement has no variance", false, open);
    t.real("max_dt", [](O& o) -> double& { return o.max_dt; }, 0.0, 3600.0, "s",
           "a longer gap between measurements is counted", false, open);
    t.real("max_gap", [](O& o) -> double& { return o.max_gap; }, 0.0, 1e6, "s",
           "across a longer gap the pose is held, not extrapolated (warned)", false, open);
    return t;
  }();
  return t;
}

void EkfOptions::validate() const {
  table().checkBounds(*this);
  if (!(max_gap >= max_dt)) throw OptionError("parameter 'max_gap' must not be below max_dt");
}

DeadReckoningEkf::DeadReckoningEkf(const EkfOptions& o) : o_(o) {
  if (!(o_.accel_sigma > 0 && o_.yaw_accel_sigma > 0 && o_.speed_sigma > 0 && o_.yaw_rate_sigma > 0 &&
        o_.initial_pose_sigma > 0 && o_.initial_velocity_sigma > 0 && o_.max_dt > 0 && o_.max_gap >= o_.max_dt &&
        std::isfinite(o_.accel_sigma) && std::isfinite(o_.yaw_accel_sigma) && std::isfinite(o_.speed_sigma) &&
        std::isfinite(o_.yaw_rate_sigma) && std::isfinite(o_.initial_pose_sigma) &&
        std::isfinite(o_.initial_velocity_sigma) && std::isfinite(o_.max_gap)))
    throw std::invalid_argument("EKF options: every sigma and max_dt must be finite and > 0, max_gap >= max_dt");
  reset();
  resets_ = 0;
}

void DeadReckoningEkf::reset() {
  s_ = EkfState();
  s_.P.setZero();
  const double p2 = o_.initial_pose_sigma * o_.initial_pose_sigma;
  const double v2 = o_.initial_velocity_sigma * o_.initial_velocity_sigma;
  s_.P.diagonal() << p2, p2, p2, v2, v2;
  initialised_ = false;
  ++resets_;
}

void DeadReckoningEkf::predict(EkfState& s, double dt, const EkfOptions& o) {
  if (dt <= 0.0) return;
  const double th = s.x(2), v = s.x(3), w = s.x(4);
  const double thm = th + 0.5 * w * dt;
  const double c = std::cos(thm), sn = std::sin(thm);
  s.x(0) += v * c * dt;
  s.x(1) += v * sn * dt;
  s.x(2) = wrapAngle(th + w * dt);
  Eigen::Matrix<double, 5, 5> F = Eigen::Matrix<double, 5, 5>::Identity();
  F(0, 2) = -v * sn * dt;
  F(0, 3) = c * dt;
  F(0, 4) = -v * sn * 0.5 * dt * dt;
  F(1, 2) = v * c * dt;
  F(1, 3) = sn * dt;
  F(1, 4) = v * c * 0.5 * dt * dt;
  F(2, 4) = dt;
  // White acceleration noise enters v and w (and, integrated, the pose).
  Eigen::Matrix<double, 5, 2> G = Eigen::Matrix<double, 5, 2>::Zero();
  G(0, 0) = 0.5 * dt * dt * c;
  G(1, 0) = 0.5 * dt * dt * sn;
  G(2, 1) = 0.5 * dt * dt;
  G(3, 0) = dt;
  G(4, 1) = dt;
  Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
  Q(0, 0) = o.accel_sigma * o.accel_sigma / dt;  // spectral density over dt
  Q(1, 1) = o.yaw_accel_sigma * o.yaw_accel_sigma / dt;
  s.P = F * s.P * F.transpose() + G * Q * G.transpose();
  s.stamp += dt;
}

DeadReckoningEkf::Result DeadReckoningEkf::update(Time t, double speed, double yaw_rate, double speed_var,
                                                  double yaw_rate_var) {
  if (!std::isfinite(t) || !std::isfinite(speed) || !std::isfinite(yaw_rate)) {
    ++invalid_;
    return Result::kInvalid;
  }
  Result result = Result::kOk;
  if (!initialised_) {
    s_.stamp = t;
    initialised_ = true;
    result = Result::kInitialised;
  } else if (t < s_.stamp) {
    reset();
    s_.stamp = t;
    initialised_ = true;
    result = Result::kTimeBackwards;
  } else {
    const double dt = t - s_.stamp;
    if (dt > o_.max_dt) {
      ++gaps_;
      result = Result::kGap;
    }
    if (dt > o_.max_gap) {
      // Not extrapolated: hold the pose, forget the velocity (and its
      // correlation with the pose); the measurement below sets it again.
      ++gap_resets_;
      result = Result::kGapReset;
      const double v2 = o_.initial_velocity_sigma * o_.initial_velocity_sigma;
      s_.x(3) = s_.x(4) = 0.0;
      s_.P.block<2, 5>(3, 0).setZero();
      s_.P.block<5, 2>(0, 3).setZero();
      s_.P(3, 3) = s_.P(4, 4) = v2;
    } else {
      predict(s_, dt, o_);
    }
    s_.stamp = t;
  }
  const double rv = speed_var > 0.0 ? speed_var : o_.speed_sigma * o_.speed_sigma;
  const double rw = yaw_rate_var > 0.0 ? yaw_rate_var : o_.yaw_rate_sigma * o_.yaw_rate_sigma;
  Eigen::Matrix<double, 2, 5> H = Eigen::Matrix<double, 2, 5>::Zero();
  H(0, 3) = 1.0;
  H(1, 4) = 1.0;
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = rv;
  R(1, 1) = rw;
  const Eigen::Vector2d innov(speed - s_.x(3), yaw_rate - s_.x(4));
  const Eigen::Matrix2d S = H * s_.P * H.transpose() + R;
  const Eigen::Matrix<double, 5, 2> K = s_.P * H.transpose() * S.inverse();
  s_.x += K * innov;
  s_.x(2) = wrapAngle(s_.x(2));
  // Joseph form keeps P symmetric and positive.
  const Eigen::Matrix<double, 5, 5> IKH = Eigen::Matrix<double, 5, 5>::Identity() - K * H;
  s_.P = IKH * s_.P * IKH.transpose() + K * R * K.transpose();
  return result;
}

}  // namespace radar_slam
