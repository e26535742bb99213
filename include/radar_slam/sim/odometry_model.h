// The vehicle's motion sensors as a real car has them: wheel speed with a
// scale error (tyre radius) and noise, and a yaw-rate gyro with a scale
// error, a turn-on bias, a bias that drifts (random walk) and white noise.
// At standstill the wheel speed reads exactly zero. Values go on the bus in
// the DBC's quantisation (0.02 m/s, 0.01 deg/s).
#pragma once

#include <algorithm>
#include <cmath>

#include "radar_slam/sim/rng.h"

namespace radar_slam {
namespace sim {

struct OdometryModelOptions {
  double rate = 50.0;               // Hz of the speed and yaw-rate frames
  double phase = 0.003;             // s, offset of the frames inside their period
  double speed_scale_error = 0.015; // relative
  double speed_noise_sigma = 0.02;  // m/s
  double gyro_scale_error = 0.01;   // relative
  double gyro_bias = 0.0008;        // rad/s at the start
  double gyro_bias_walk = 2e-5;     // rad/s per sqrt(s)
  double gyro_noise_sigma = 0.004;  // rad/s
};

class OdometryModel {
 public:
  OdometryModel(const OdometryModelOptions& o, uint64_t seed) : o_(o), rng_(seed, 7), bias_(o.gyro_bias) {}

  // Measurement at time t of the true speed and yaw rate.
  void measure(double t, double speed, double yaw_rate, double& speed_meas, double& yaw_rate_meas) {
    if (last_t_ >= 0.0 && t > last_t_) bias_ += o_.gyro_bias_walk * std::sqrt(t - last_t_) * rng_.normal();
    last_t_ = t;
    speed_meas = speed == 0.0 ? 0.0 : std::max(0.0, speed * (1.0 + o_.speed_scale_error) + rng_.normal(0.0, o_.speed_noise_sigma));
    yaw_rate_meas = yaw_rate * (1.0 + o_.gyro_scale_error) + bias_ + rng_.normal(0.0, o_.gyro_noise_sigma);
  }
  double bias() const { return bias_; }
  const OdometryModelOptions& options() const { return o_; }

 private:
  OdometryModelOptions o_;
  Rng rng_;
  double bias_;
  double last_t_ = -1.0;
};

}  // namespace sim
}  // namespace radar_slam
