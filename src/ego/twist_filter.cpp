#include "radar_slam/ego/twist_filter.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace radar_slam {

void EgoTwistFilterOptions::validate() const {
  if (!(jerk_linear > 0.0 && std::isfinite(jerk_linear)))
    throw std::invalid_argument("ego_filter.jerk_linear must be > 0 m/s^3");
  if (!(jerk_yaw > 0.0 && std::isfinite(jerk_yaw))) throw std::invalid_argument("ego_filter.jerk_yaw must be > 0 rad/s^3");
  if (!(max_gap > 0.0 && std::isfinite(max_gap))) throw std::invalid_argument("ego_filter.max_gap must be > 0 s");
}

EgoTwistFilter::EgoTwistFilter(const EgoTwistFilterOptions& o) : o_(o) {
  o_.validate();
  x_.setZero();
  P_.setZero();
}

EgoMotion EgoTwistFilter::update(const EgoMotion& m) {
  const Eigen::Vector3d z(m.vx, m.vy, m.yaw_rate);
  const double dt = m.stamp - t_;
  if (!init_ || !(dt >= 0.0) || dt > o_.max_gap) {
    if (init_) ++restarts_;
    init_ = true;
    x_.setZero();
    x_.head<3>() = z;
    P_.setZero();
    P_.topLeftCorner<3, 3>() = m.cov;
    // Rates unknown: about what the vehicle does in a turn's transition.
    P_.bottomRightCorner<3, 3>() = Eigen::Vector3d(1.0, 1.0, 1.5).asDiagonal();
    t_ = m.stamp;
    return m;
  }
  // Predict: constant rates, white jerk (per axis [[dt^3/3, dt^2/2], [dt^2/2, dt]] q).
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d q(o_.jerk_linear * o_.jerk_linear, o_.jerk_linear * o_.jerk_linear, o_.jerk_yaw * o_.jerk_yaw);
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = q(i) * dt * dt * dt / 3.0;
    Q(i, i + 3) = Q(i + 3, i) = q(i) * dt * dt / 2.0;
    Q(i + 3, i + 3) = q(i) * dt;
  }
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  // Update with the cycle's estimate (H = [I 0]).
  const Eigen::Matrix3d S = P_.topLeftCorner<3, 3>() + m.cov;
  const Eigen::Matrix<double, 6, 3> K = P_.leftCols<3>() * S.inverse();
  x_ += K * (z - x_.head<3>());
  P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * (Eigen::Matrix<double, 6, 6>::Identity().topRows<3>())) * P_;
  P_ = 0.5 * (P_ + P_.transpose());
  t_ = m.stamp;
  EgoMotion out = m;
  out.vx = x_(0);
  out.vy = x_(1);
  out.yaw_rate = x_(2);
  out.cov = P_.topLeftCorner<3, 3>();
  return out;
}

}  // namespace radar_slam
