// The noise of the vehicle's own motion signals (wheel speed, yaw rate from
// the gyro) as the package assumes it by default: the covariance that
// vehicle/twist carries and what the EKF uses for a measurement that carries
// none. One place for the figures; each node can override them (~speed_sigma,
// ~yaw_rate_sigma).
#pragma once

namespace radar_slam {

inline constexpr double kDefaultSpeedSigma = 0.05;     // m/s
inline constexpr double kDefaultYawRateSigma = 0.005;  // rad/s

}  // namespace radar_slam
