// Dead-reckoning EKF: consistency (NEES inside its chi-square bounds) on data
// drawn from the filter's own model, dead-reckoning accuracy on a known arc,
// and the handling of bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "radar_slam/ekf/dead_reckoning_ekf.h"

using namespace radar_slam;

TEST(Ekf, NeesIsInsideItsChiSquareBounds) {
  EkfOptions o;
  o.accel_sigma = 0.5;
  o.yaw_accel_sigma = 0.3;
  o.speed_sigma = 0.05;
  o.yaw_rate_sigma = 0.01;
  const int runs = 200, steps = 500;
  const double dt = 0.02;
  std::mt19937 rng(2024);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> nees_sum(steps, 0.0);
  for (int r = 0; r < runs; ++r) {
    DeadReckoningEkf ekf(o);
    // Truth drawn from the filter's prior and process model.
    EkfState truth;
    truth.x << 0, 0, 0, o.initial_velocity_sigma * n01(rng), o.initial_velocity_sigma * n01(rng);
    double t = 100.0;
    for (int k = 0; k < steps; ++k) {
      if (k > 0) {
        const double a = o.accel_sigma / std::sqrt(dt) * n01(rng);
        const double al = o.yaw_accel_sigma / std::sqrt(dt) * n01(rng);
        const double th = truth.x(2), v = truth.x(3), w = truth.x(4);
        const double thm = th + 0.5 * w * dt;
        truth.x(0) += v * std::cos(thm) * dt + 0.5 * dt * dt * std::cos(thm) * a;
        truth.x(1) += v * std::sin(thm) * dt + 0.5 * dt * dt * std::sin(thm) * a;
        truth.x(2) = wrapAngle(th + w * dt + 0.5 * dt * dt * al);
        truth.x(3) += dt * a;
        truth.x(4) += dt * al;
        t += dt;
      }
      ekf.update(t, truth.x(3) + o.speed_sigma * n01(rng), truth.x(4) + o.yaw_rate_sigma * n01(rng));
      Eigen::Matrix<double, 5, 1> e = truth.x - ekf.state().x;
      e(2) = wrapAngle(e(2));
      nees_sum[static_cast<size_t>(k)] += e.dot(ekf.state().P.ldlt().solve(e));
    }
  }
  // 95% two-sided bounds of the mean of `runs` chi-square(5) variables: chi2(5 runs) / runs.
  const double dof = 5.0 * runs, sd = std::sqrt(2.0 * dof);
  const double lo = (dof - 1.96 * sd) / runs, hi = (dof + 1.96 * sd) / runs;
  int inside = 0;
  double mean = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double m = nees_sum[static_cast<size_t>(k)] / runs;
    mean += m / steps;
    if (m >= lo && m <= hi) ++inside;
  }
  // Steps are correlated in time (the same runs), so the share inside the
  // per-step 95% bounds scatters below 95%; the time-averaged NEES must sit
  // inside them too. A filter with twice or half the right process noise fails both.
  EXPECT_GE(inside, static_cast<int>(0.80 * steps)) << "mean NEES " << mean << ", bounds [" << lo << ", " << hi << "]";
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
}

TEST(Ekf, DeadReckonsAnArcFromExactVelocities) {
  DeadReckoningEkf ekf;
  const double v = 2.5, w = 0.25, dt = 0.02;
  for (int k = 0; k <= 1000; ++k) ekf.update(10.0 + k * dt, v, w, 1e-8, 1e-10);
  const double T = 1000 * dt;  // 20 s on a circle of radius 10 m
  EXPECT_NEAR(ekf.state().x(0), v / w * std::sin(w * T), 0.02);
  EXPECT_NEAR(ekf.state().x(1), v / w * (1 - std::cos(w * T)), 0.02);
  EXPECT_NEAR(ekf.state().x(2), wrapAngle(w * T), 1e-6);
  // Uncertainty grows with distance driven.
  EXPECT_GT(ekf.state().P(0, 0) + ekf.state().P(1, 1), 1e-4);
}

TEST(Ekf, BadInputIsCountedAndTimeBackwardsResets) {
  DeadReckoningEkf ekf;
  EXPECT_EQ(ekf.update(1.0, 1.0, 0.0), DeadReckoningEkf::Result::kInitialised);
  EXPECT_EQ(ekf.update(2.0, NAN, 0.0), DeadReckoningEkf::Result::kInvalid);
  EXPECT_EQ(ekf.invalid(), 1u);
  EXPECT_EQ(ekf.update(1.2, 1.0, 0.0), DeadReckoningEkf::Result::kOk);
  EXPECT_GT(ekf.state().x(0), 0.1);
  EXPECT_EQ(ekf.update(5.0, 1.0, 0.0), DeadReckoningEkf::Result::kGap);
  EXPECT_EQ(ekf.gaps(), 1u);
  EXPECT_EQ(ekf.update(0.5, 1.0, 0.0), DeadReckoningEkf::Result::kTimeBackwards);
  EXPECT_EQ(ekf.resets(), 1u);
  EXPECT_DOUBLE_EQ(ekf.state().x(0), 0.0);
  EXPECT_THROW(DeadReckoningEkf(EkfOptions{0.0}), std::invalid_argument);
}
