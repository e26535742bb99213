// "Say why" and the odometry noise from the data (src/slam/decisions.h):
// the decision counts, and the online noise estimate against samples drawn
// from a known noise model, with and without the odometry prior's pull, with
// the match's own noise, at the bounds, and with an unconstrained match.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "decisions.h"

using namespace radar_slam::slam;

namespace {

const double kDeg = M_PI / 180.0;

// A match of odometry increment error `odo_err` (what the scans say the
// odometry got wrong), with data information H and prior P: the correction
// the prior-weighted Gauss-Newton optimum makes, (H + P)^-1 H odo_err.
Eigen::Vector3d shrunk(const Eigen::Matrix3d& H, const Eigen::Matrix3d& P, const Eigen::Vector3d& odo_err) {
  return (H + P).ldlt().solve(H * odo_err);
}

OdometryNoiseEstimator::Options opts() {
  OdometryNoiseEstimator::Options o;
  o.window = 400;
  o.min_samples = 10;
  o.yaw_prior = 0.05 * kDeg;
  o.yaw_max = 3.0 * kDeg;
  o.xy_prior = 0.005;
  o.xy_max = 0.1;
  return o;
}

// Feeds n samples of a 1 deg/sqrt(m) yaw walk and 3 % xy error per metre (per axis) over
// increments of 0.5..1.5 m; returns the estimator.
OdometryNoiseEstimator feed(const Eigen::Matrix3d& H, double prior_yaw_sd, double match_scale, int n, unsigned seed,
                            const OdometryNoiseEstimator::Options& o = opts()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ud(0.5, 1.5);
  std::normal_distribution<double> nd(0.0, 1.0);
  OdometryNoiseEstimator e(o);
  for (int i = 0; i < n; ++i) {
    const double d = ud(rng);
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    P(0, 0) = P(1, 1) = 1.0 / std::pow(0.02 * d, 2);
    P(2, 2) = 1.0 / std::pow(prior_yaw_sd * std::sqrt(d), 2);
    Eigen::Vector3d err(0.03 * d * nd(rng), 0.03 * d * nd(rng),  // per axis, as OdometryNoise::xy_rel
                         1.0 * kDeg * std::sqrt(d) * nd(rng));
    // the match's own noise, of covariance match_scale * H^-1
    if (match_scale > 0) {
      Eigen::LLT<Eigen::Matrix3d> l((match_scale * H.inverse()).eval());
      err += l.matrixL() * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
    }
    e.add(H, P, shrunk(H, P, err), d, match_scale);
  }
  return e;
}

Eigen::Matrix3d strongScans() {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  H(0, 0) = H(1, 1) = 1e7;
  H(2, 2) = 1e9;
  return H;
}

}  // namespace

TEST(DecisionLog, CountsAndLines) {
  DecisionLog l;
  l.tried();
  l.accepted("a");
  l.tried();
  l.rejected("gate_yaw", "b");
  l.tried();
  l.rejected("gate_yaw", "c");
  EXPECT_EQ(l.counts().at("tried"), 3u);
  EXPECT_EQ(l.counts().at("accepted"), 1u);
  EXPECT_EQ(l.counts().at("rejected_by_gate_yaw"), 2u);
  const auto lines = l.take();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "a: accepted");
  EXPECT_EQ(lines[2], "c: rejected by gate_yaw");
  EXPECT_TRUE(l.take().empty());
  EXPECT_EQ(l.counts().at("tried"), 3u);  // counts stay
}

TEST(OdometryNoise, EstimatesTheTrueNoiseWhenTheScansDominate) {
  const auto e = feed(strongScans(), 0.05 * kDeg, 0.0, 400, 1);
  EXPECT_NEAR(e.yawPerSqrtM() / kDeg, 1.0, 0.12);
  EXPECT_NEAR(e.xyPerM(), 0.03, 0.004);
  EXPECT_EQ(e.samples(), 400u);
}

TEST(OdometryNoise, UndoesThePriorsPull) {
  // Scan information comparable to a stiff prior (the .ini's 0.05 deg/sqrt(m)):
  // the corrections the matches make are about a quarter of the odometry's
  // error, the estimate must still find the whole.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  H(0, 0) = H(1, 1) = 1e4;
  H(2, 2) = 4e5;
  H(0, 2) = H(2, 0) = 2e3;
  const auto e = feed(H, 0.05 * kDeg, 0.0, 400, 2);
  EXPECT_NEAR(e.yawPerSqrtM() / kDeg, 1.0, 0.12);
  EXPECT_NEAR(e.xyPerM(), 0.03, 0.004);
}

TEST(OdometryNoise, TakesOffTheMatchsOwnNoise) {
  // Match noise as large as the odometry's: without subtracting it the
  // estimate would be about sqrt(2) too high.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  H(0, 0) = H(1, 1) = 1.0 / std::pow(0.03, 2);
  H(2, 2) = 1.0 / std::pow(1.0 * kDeg, 2);
  const auto e = feed(H, 0.05 * kDeg, 1.0, 2000, 3, [] { auto o = opts(); o.window = 2000; return o; }());
  EXPECT_NEAR(e.yawPerSqrtM() / kDeg, 1.0, 0.15);
}

TEST(OdometryNoise, PriorUntilEnoughSamplesAndWithinTheBounds) {
  auto o = opts();
  o.min_samples = 50;
  const auto few = feed(strongScans(), 0.05 * kDeg, 0.0, 49, 4, o);
  EXPECT_EQ(few.yawPerSqrtM(), o.yaw_prior);
  EXPECT_EQ(few.xyPerM(), o.xy_prior);
  o.yaw_max = 0.5 * kDeg;
  o.xy_max = 0.01;
  const auto capped = feed(strongScans(), 0.05 * kDeg, 0.0, 200, 4, o);
  EXPECT_DOUBLE_EQ(capped.yawPerSqrtM(), o.yaw_max);
  EXPECT_DOUBLE_EQ(capped.xyPerM(), o.xy_max);
  EXPECT_GT(capped.yawEstimate(), o.yaw_max);
  o = opts();
  o.yaw_prior = 2.0 * kDeg;  // odometry better than its prior: the prior stays (floor)
  const auto floor = feed(strongScans(), 0.05 * kDeg, 0.0, 200, 4, o);
  EXPECT_DOUBLE_EQ(floor.yawPerSqrtM(), o.yaw_prior);
  EXPECT_LT(floor.yawEstimate(), o.yaw_prior);
  o = opts();
  o.yaw_prior = 0.5 * kDeg;  // an estimate (1 deg) below min_ratio x prior: the prior stays
  const auto near = feed(strongScans(), 0.05 * kDeg, 0.0, 200, 4, o);
  EXPECT_DOUBLE_EQ(near.yawPerSqrtM(), o.yaw_prior);
  EXPECT_NEAR(near.yawEstimate() / kDeg, 1.0, 0.15);
  o.min_ratio = 1.5;
  EXPECT_NEAR(feed(strongScans(), 0.05 * kDeg, 0.0, 200, 4, o).yawPerSqrtM() / kDeg, 1.0, 0.15);
  o = opts();
  o.enabled = false;
  const auto off = feed(strongScans(), 0.05 * kDeg, 0.0, 200, 4, o);
  EXPECT_EQ(off.samples(), 0u);
  EXPECT_EQ(off.yawPerSqrtM(), o.yaw_prior);
}

TEST(OdometryNoise, RefusesUnconstrainedMatchesAndShortIncrements) {
  OdometryNoiseEstimator e(opts());
  Eigen::Matrix3d H = strongScans();
  H(0, 0) = 0.0;  // a corridor: nothing along x
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() * 1e4;
  EXPECT_FALSE(e.add(H, P, Eigen::Vector3d(0.1, 0, 0.01), 1.0, 0.0));
  EXPECT_FALSE(e.add(strongScans(), P, Eigen::Vector3d(0.1, 0, 0.01), 0.05, 0.0));  // < min_distance
  EXPECT_TRUE(e.add(strongScans(), P, Eigen::Vector3d(0.1, 0, 0.01), 1.0, 0.0));
  EXPECT_EQ(e.samples(), 1u);
}
