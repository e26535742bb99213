// Doppler ego-motion: recovery of (vx, vy, w) from synthetic cycles whose
// range rates come from an independent oracle (the numerical derivative of
// the unit-to-target distance while the vehicle moves through a world of
// stationary targets), with noise, outliers, and the refused geometries.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "radar_slam/config.h"
#include "radar_slam/ego/doppler_filter.h"
#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/ego/twist_filter.h"
#include "radar_slam/geometry.h"

using namespace radar_slam;

namespace {

struct Truth {
  double vx, vy, w;
};

std::vector<Mount> tuktukMounts() {
  return EgoMotionEstimator::mountsOf(loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml"));
}

// base_link pose at time s when it starts at the origin with constant body
// velocity (vx, vy) and yaw rate w (exact integration of the unicycle + drift).
Pose2D poseAt(const Truth& tr, double s) {
  if (std::fabs(tr.w) < 1e-12) return {tr.vx * s, tr.vy * s, 0.0};
  const double th = tr.w * s;
  const double x = (tr.vx * std::sin(th) + tr.vy * (std::cos(th) - 1.0)) / tr.w;
  const double y = (tr.vx * (1.0 - std::cos(th)) + tr.vy * std::sin(th)) / tr.w;
  return {x, y, th};
}

// Range rate of the stationary world point P seen by a unit mounted at m, at
// time s: central difference of the distance (positive when it grows).
double oracleRangeRate(const Truth& tr, const Mount& m, const Point2D& P, double s) {
  const double h = 1e-5;
  auto dist = [&](double tt) {
    const Point2D u = transform(poseAt(tr, tt), m.x, m.y);
    return std::hypot(P.x - u.x, P.y - u.y);
  };
  return (dist(s + h) - dist(s - h)) / (2.0 * h);
}

struct Gen {
  std::mt19937 rng{7};
  double noise = 0.0;   // m/s on the range rate
  double fov = deg2rad(75.0);
  double rmin = 1.5, rmax = 25.0;

  // `per_unit` stationary targets per unit in its field of view, measured at
  // time 0 (every unit at the same time; the estimate is instantaneous).
  Cloud cycle(const Truth& tr, const std::vector<Mount>& mounts, int per_unit, const std::vector<int>& units = {0, 1, 2, 3}) {
    std::uniform_real_distribution<double> az(-fov, fov), rg(rmin, rmax);
    std::normal_distribution<double> n01(0.0, 1.0);
    Cloud c;
    c.stamp = 100.0;
    for (int u : units) {
      const Mount& m = mounts[static_cast<size_t>(u)];
      for (int i = 0; i < per_unit; ++i) {
        const double a = m.yaw + az(rng), r = rg(rng);
        const Point2D P{m.x + r * std::cos(a), m.y + r * std::sin(a)};  // world = base_link at time 0
        RadarPoint p;
        p.x = static_cast<float>(P.x);
        p.y = static_cast<float>(P.y);
        p.range_rate = static_cast<float>(oracleRangeRate(tr, m, P, 0.0) + noise * n01(rng));
        p.unit = static_cast<uint8_t>(u);
        c.points.push_back(p);
      }
    }
    return c;
  }
};

void expectNear(const EgoMotion& m, const Truth& tr, double tol_v, double tol_w) {
  EXPECT_NEAR(m.vx, tr.vx, tol_v);
  EXPECT_NEAR(m.vy, tr.vy, tol_v);
  EXPECT_NEAR(m.yaw_rate, tr.w, tol_w);
}

}  // namespace

TEST(EgoMotion, RecoversAnExactCycleExactly) {
  const auto mounts = tuktukMounts();
  ASSERT_EQ(mounts.size(), 4u);
  Gen g;
  for (const Truth tr : {Truth{2.5, 0.0, 0.0}, Truth{2.5, 0.0, 0.5}, Truth{-1.2, 0.3, -0.8}, Truth{8.0, -0.5, 0.2}}) {
    EgoMotionEstimator est(mounts);
    EgoMotion m;
    EgoReject why;
    ASSERT_TRUE(est.estimate(g.cycle(tr, mounts, 20), m, &why)) << egoRejectName(why);
    // float storage of x, y and the range rate limits the agreement.
    expectNear(m, tr, 2e-5, 2e-5);
    EXPECT_EQ(m.inliers, 80);
    EXPECT_DOUBLE_EQ(m.inlier_ratio, 1.0);
    EXPECT_LT(m.residual_rms, 1e-5);
  }
}

TEST(EgoMotion, StationaryVehicleGivesZero) {
  const auto mounts = tuktukMounts();
  Gen g;
  g.noise = 0.05;
  EgoMotionEstimator est(mounts);
  EgoMotion m;
  ASSERT_TRUE(est.estimate(g.cycle({0, 0, 0}, mounts, 30), m));
  expectNear(m, {0, 0, 0}, 0.04, 0.03);
}

TEST(EgoMotion, NoisyCyclesAreWithinTheirCovariance) {
  // Mean NEES of 300 cycles against chi-square(3): the covariance is honest.
  const auto mounts = tuktukMounts();
  Gen g;
  g.noise = 0.08;
  EgoMotionEstimator est(mounts);
  const Truth tr{2.5, 0.0, 0.35};
  const int runs = 300;
  double nees = 0.0, se_v = 0.0, se_w = 0.0;
  for (int r = 0; r < runs; ++r) {
    EgoMotion m;
    ASSERT_TRUE(est.estimate(g.cycle(tr, mounts, 30), m));
    const Eigen::Vector3d e(m.vx - tr.vx, m.vy - tr.vy, m.yaw_rate - tr.w);
    nees += e.dot(m.cov.ldlt().solve(e)) / runs;
    se_v += e(0) * e(0) / runs;
    se_w += e(2) * e(2) / runs;
  }
  const double sd = std::sqrt(2.0 * 3.0 * runs) / runs;  // of the mean of `runs` chi2(3)
  EXPECT_GT(nees, 3.0 - 3.5 * sd);
  EXPECT_LT(nees, 3.0 + 3.5 * sd);
  // 120 detections at 0.08 m/s: forward speed to about 0.01 m/s.
  EXPECT_LT(std::sqrt(se_v), 0.02);
  EXPECT_LT(std::sqrt(se_w), deg2rad(1.0));
}

TEST(EgoMotion, FortyPercentOutliersAreRejected) {
  const auto mounts = tuktukMounts();
  for (double share : {0.2, 0.4}) {
    Gen g;
    g.noise = 0.05;
    EgoMotionEstimator est(mounts);
    const Truth tr{2.5, 0.05, -0.4};
    double worst_v = 0.0, worst_w = 0.0;
    uint64_t flagged = 0, outliers = 0, direct_kept = 0, direct = 0;
    std::uniform_real_distribution<double> u01(0.0, 1.0), wild(-6.0, 6.0);
    for (int r = 0; r < 50; ++r) {
      Cloud c = g.cycle(tr, mounts, 30);
      std::vector<bool> bad(c.points.size(), false);
      for (size_t i = 0; i < c.points.size(); ++i) {
        if (u01(g.rng) >= share) continue;
        bad[i] = true;
        // Half multi-bounce-like (2x or 3x the static range rate), half moving targets.
        if (u01(g.rng) < 0.5)
          c.points[i].range_rate *= (u01(g.rng) < 0.5 ? 2.0f : 3.0f);
        else
          c.points[i].range_rate = static_cast<float>(c.points[i].range_rate + (u01(g.rng) < 0.5 ? -1 : 1) * (1.0 + std::fabs(wild(g.rng))));
      }
      EgoMotion m;
      std::vector<uint8_t> in;
      EgoReject why;
      ASSERT_TRUE(est.estimate(c, m, &why, &in)) << share << " " << egoRejectName(why);
      worst_v = std::max({worst_v, std::fabs(m.vx - tr.vx), std::fabs(m.vy - tr.vy)});
      worst_w = std::max(worst_w, std::fabs(m.yaw_rate - tr.w));
      for (size_t i = 0; i < c.points.size(); ++i) {
        // A multi-bounce return of a target almost abeam has ~0 range rate in
        // every order: it is consistent and is no outlier.
        if (bad[i] && std::fabs(c.points[i].range_rate - est.staticRangeRate(m, c.points[i].unit, c.points[i].x, c.points[i].y)) > 0.3) {
          ++outliers;
          flagged += in[i] == 0;
        }
        if (!bad[i]) {
          ++direct;
          direct_kept += in[i] == 1;
        }
      }
    }
    EXPECT_LT(worst_v, 0.06) << share;
    EXPECT_LT(worst_w, deg2rad(3.0)) << share;
    ASSERT_GT(outliers, 500u);
    EXPECT_EQ(flagged, outliers) << share;
    EXPECT_GT(static_cast<double>(direct_kept) / direct, 0.98) << share;
  }
}

TEST(EgoMotion, TooFewDetectionsAreRefusedAndCounted) {
  const auto mounts = tuktukMounts();
  Gen g;
  EgoMotionEstimator est(mounts);
  EgoMotion m;
  EgoReject why = EgoReject::kCount;
  EXPECT_FALSE(est.estimate(g.cycle({2, 0, 0}, mounts, 2), m, &why));  // 8 < min_detections 10
  EXPECT_EQ(why, EgoReject::kTooFewDetections);
  EXPECT_FALSE(est.estimate(Cloud(), m, &why));
  EXPECT_EQ(why, EgoReject::kTooFewDetections);
  EXPECT_EQ(est.stats().rejected[static_cast<size_t>(EgoReject::kTooFewDetections)], 2u);
  EXPECT_EQ(est.stats().cycles, 2u);
  EXPECT_EQ(est.stats().estimates, 0u);
  EXPECT_TRUE(est.estimate(g.cycle({2, 0, 0}, mounts, 3), m, &why));  // 12 are enough
}

TEST(EgoMotion, DetectionsAllInOneDirectionAreRefused) {
  const auto mounts = tuktukMounts();
  Gen g;
  g.fov = deg2rad(0.01);  // every detection on the boresight, all four units
  EgoMotionEstimator est(mounts);
  EgoMotion m;
  EgoReject why = EgoReject::kCount;
  Cloud one = g.cycle({2, 0, 0.1}, mounts, 30, {0});
  EXPECT_FALSE(est.estimate(one, m, &why));
  EXPECT_EQ(why, EgoReject::kDegenerateGeometry);
  // One unit over its whole field of view: its lever arm makes w a
  // combination of vx and vy, so the three cannot be told apart.
  Gen wide;
  EXPECT_FALSE(est.estimate(wide.cycle({2, 0, 0.1}, mounts, 60, {2}), m, &why));
  EXPECT_EQ(why, EgoReject::kDegenerateGeometry);
  EXPECT_EQ(est.stats().rejected[static_cast<size_t>(EgoReject::kDegenerateGeometry)], 2u);
  // Two units are enough.
  EXPECT_TRUE(est.estimate(wide.cycle({2, 0, 0.1}, mounts, 30, {0, 3}), m, &why));
  expectNear(m, {2, 0, 0.1}, 1e-4, 1e-4);
}

TEST(EgoMotion, TooFewInliersAreRefused) {
  // Range rates with no common motion: no consensus reaches 30 %.
  const auto mounts = tuktukMounts();
  Gen g;
  Cloud c = g.cycle({2, 0, 0}, mounts, 20);
  std::uniform_real_distribution<double> wild(-20.0, 20.0);
  for (auto& p : c.points) p.range_rate = static_cast<float>(wild(g.rng));
  EgoMotionEstimator est(mounts);
  EgoMotion m;
  EgoReject why = EgoReject::kCount;
  EXPECT_FALSE(est.estimate(c, m, &why));
  EXPECT_EQ(why, EgoReject::kTooFewInliers);
  EXPECT_EQ(est.stats().rejected[static_cast<size_t>(EgoReject::kTooFewInliers)], 1u);
}

TEST(EgoMotion, BadPointsAreSkippedByReason) {
  const auto mounts = tuktukMounts();
  Gen g;
  const Truth tr{1.5, 0, 0.2};
  Cloud c = g.cycle(tr, mounts, 10);
  RadarPoint p = c.points[0];
  p.unit = 7;  // not in the configuration
  c.points.push_back(p);
  p = c.points[0];
  p.range_rate = NAN;
  c.points.push_back(p);
  p = c.points[0];
  p.x = static_cast<float>(mounts[0].x + 0.1);
  p.y = static_cast<float>(mounts[0].y);
  c.points.push_back(p);
  p = c.points[0];
  p.range_rate = 100.0f;
  c.points.push_back(p);
  EgoMotionEstimator est(mounts);
  EgoMotion m;
  std::vector<uint8_t> in;
  ASSERT_TRUE(est.estimate(c, m, nullptr, &in));
  expectNear(m, tr, 1e-4, 1e-4);
  EXPECT_EQ(m.detections, 44);
  EXPECT_EQ(m.usable, 40);
  const auto& s = est.stats().skipped;
  EXPECT_EQ(s[static_cast<size_t>(EgoPointSkip::kUnknownUnit)], 1u);
  EXPECT_EQ(s[static_cast<size_t>(EgoPointSkip::kNonFinite)], 1u);
  EXPECT_EQ(s[static_cast<size_t>(EgoPointSkip::kTooClose)], 1u);
  EXPECT_EQ(s[static_cast<size_t>(EgoPointSkip::kImplausibleRate)], 1u);
  ASSERT_EQ(in.size(), 44u);
  for (size_t i = 40; i < 44; ++i) EXPECT_EQ(in[i], 0) << i;
}

TEST(EgoMotion, StampIsTheMeanTimeOfItsInliers) {
  const auto mounts = tuktukMounts();
  Gen g;
  Cloud c = g.cycle({2, 0, 0}, mounts, 10);
  for (auto& p : c.points) p.t = p.unit == 0 ? 0.0f : (p.unit == 1 ? 0.01f : (p.unit == 2 ? 0.02f : 0.05f));
  c.points[0].range_rate += 5.0f;  // an outlier of unit 0 at t = 0
  c.points[0].t = 1.0f;            // its time must not count
  EgoMotionOptions o;
  o.stamp = EgoStamp::kInlierMean;
  EgoMotionEstimator est(mounts, o);
  EgoMotion m;
  ASSERT_TRUE(est.estimate(c, m));
  EXPECT_EQ(m.inliers, 39);
  EXPECT_NEAR(m.stamp, 100.0 + (9 * 0.0 + 10 * 0.01 + 10 * 0.02 + 10 * 0.05) / 39.0, 1e-6);
}

// The units measure at their own times (0 / 18 / 36 / 54 ms) while the yaw
// rate ramps at 1.2 rad/s^2 (a turn's clothoid entry at 2.5 m/s): each unit's
// range rates are the oracle's at its own time. Stamped at the time its yaw
// rate refers to, the estimate equals the true yaw rate at its stamp; at the
// inliers' mean time it is off by the ramp over ~20 ms. Both in the plain fit
// and with the non-holonomic constraint.
TEST(EgoMotion, YawRateStampMatchesARampingYawRate) {
  const auto mounts = tuktukMounts();
  const double w0 = 0.3, alpha = 1.2, v = 2.5;
  const float times[4] = {0.0f, 0.018f, 0.036f, 0.054f};
  auto makeCycle = [&]() {
    Gen g;
    Cloud c;
    c.stamp = 100.0;
    for (int u = 0; u < 4; ++u) {
      const double tu = times[u];
      const Cloud one = g.cycle({v, 0.0, w0 + alpha * tu}, mounts, 25, {u});
      for (RadarPoint p : one.points) {
        p.t = times[u];
        c.points.push_back(p);
      }
    }
    return c;
  };
  for (bool nh : {false, true}) {
    EgoMotionOptions o;
    o.nonholonomic = nh;
    o.min_sigma = 1e-6;
    EgoMotionEstimator at_yaw(mounts, o);
    o.stamp = EgoStamp::kInlierMean;
    EgoMotionEstimator at_mean(mounts, o);
    const Cloud c = makeCycle();
    EgoMotion a, b;
    ASSERT_TRUE(at_yaw.estimate(c, a));
    ASSERT_TRUE(at_mean.estimate(c, b));
    EXPECT_EQ(a.inliers, 100);
    EXPECT_NEAR(b.stamp, 100.027, 1e-6);
    EXPECT_NEAR(a.yaw_rate, b.yaw_rate, 1e-12);  // the same estimate, stamped elsewhere
    const double truth_a = w0 + alpha * (a.stamp - 100.0), truth_b = w0 + alpha * (b.stamp - 100.0);
    EXPECT_NEAR(a.yaw_rate, truth_a, 2e-4) << "nh " << nh << " stamp " << a.stamp;
    EXPECT_GT(std::fabs(b.yaw_rate - truth_b), 0.01) << "nh " << nh;
    EXPECT_GT(a.stamp, b.stamp + 0.01);  // later: the rear units (36, 54 ms) carry the yaw rate
    EXPECT_LE(a.stamp, 100.054 + 1e-9);
  }
}

TEST(EgoMotion, StaticRangeRateAgreesWithTheOracle) {
  const auto mounts = tuktukMounts();
  const Truth tr{2.0, -0.3, 0.6};
  EgoMotion m;
  m.vx = tr.vx;
  m.vy = tr.vy;
  m.yaw_rate = tr.w;
  EgoMotionEstimator est(mounts);
  for (int u = 0; u < 4; ++u) {
    const Point2D P{mounts[u].x + 5.0 * std::cos(mounts[u].yaw + 0.3), mounts[u].y + 5.0 * std::sin(mounts[u].yaw + 0.3)};
    EXPECT_NEAR(est.staticRangeRate(m, u, P.x, P.y), oracleRangeRate(tr, mounts[u], P, 0.0), 1e-6) << u;
  }
  EXPECT_TRUE(std::isnan(est.staticRangeRate(m, 9, 1.0, 1.0)));
}

TEST(EgoMotion, OptionsOutOfRangeAreRefused) {
  const auto mounts = tuktukMounts();
  EgoMotionOptions o;
  o.inlier_threshold = 0.0;
  EXPECT_THROW(EgoMotionEstimator(mounts, o), std::invalid_argument);
  o = EgoMotionOptions();
  o.min_detections = 2;
  EXPECT_THROW(EgoMotionEstimator(mounts, o), std::invalid_argument);
  o = EgoMotionOptions();
  o.min_inlier_ratio = 1.5;
  EXPECT_THROW(EgoMotionEstimator(mounts, o), std::invalid_argument);
  // The estimator checks the table's bounds (one source): NaN is refused, and the message names the key.
  o = EgoMotionOptions();
  o.nonholonomic_x = std::nan("");
  try {
    EgoMotionEstimator e(mounts, o);
    FAIL() << "NaN nonholonomic_x accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ego-motion: nonholonomic_x"), std::string::npos) << e.what();
  }
}

TEST(EgoMotion, NonholonomicConstraintSharpensTheYawRate) {
  // The truth has no lateral velocity at base_link (x0 = 0), where the
  // detections determine it worst: with the constraint the yaw rate is
  // better, and the covariance stays honest.
  const auto mounts = tuktukMounts();
  EgoMotionOptions o;
  o.nonholonomic = true;
  o.nonholonomic_x = 0.0;
  const Truth tr{2.5, 0.0, 0.3};
  EgoMotionEstimator free_est(mounts), nh_est(mounts, o);
  Gen g;
  g.noise = 0.08;
  const int runs = 300;
  double se_free = 0.0, se_nh = 0.0, nees = 0.0;
  for (int r = 0; r < runs; ++r) {
    const Cloud c = g.cycle(tr, mounts, 25);
    EgoMotion a, b;
    ASSERT_TRUE(free_est.estimate(c, a));
    ASSERT_TRUE(nh_est.estimate(c, b));
    se_free += (a.yaw_rate - tr.w) * (a.yaw_rate - tr.w) / runs;
    se_nh += (b.yaw_rate - tr.w) * (b.yaw_rate - tr.w) / runs;
    const Eigen::Vector3d e(b.vx - tr.vx, b.vy - tr.vy, b.yaw_rate - tr.w);
    nees += e.dot(b.cov.ldlt().solve(e)) / runs;
    EXPECT_NEAR(b.vy + b.yaw_rate * o.nonholonomic_x, 0.0, 4.0 * o.nonholonomic_sigma);
  }
  std::printf("yaw-rate RMSE free %.5f, constrained %.5f rad/s\n", std::sqrt(se_free), std::sqrt(se_nh));
  EXPECT_LT(std::sqrt(se_nh), 0.85 * std::sqrt(se_free));
  const double sd = std::sqrt(2.0 * 3.0 * runs) / runs;
  EXPECT_GT(nees, 3.0 - 3.5 * sd);
  EXPECT_LT(nees, 3.0 + 3.5 * sd);
  // A constraint the truth breaks (x0 = -2 m: vy = 2 w = 0.6) pulls the estimate away.
  o.nonholonomic_x = -2.0;
  EgoMotionEstimator wrong(mounts, o);
  EgoMotion m;
  ASSERT_TRUE(wrong.estimate(g.cycle(tr, mounts, 25), m));
  const Eigen::Vector3d e(m.vx - tr.vx, m.vy - tr.vy, m.yaw_rate - tr.w);
  std::printf("wrong constraint: error %.4f %.4f %.5f, NEES %.1f\n", e(0), e(1), e(2), e.dot(m.cov.ldlt().solve(e)));
  EXPECT_GT(e.dot(m.cov.ldlt().solve(e)), 30.0);
}

TEST(DopplerFilter, DropsMultibounceAndMovingTargetsKeepsTheStaticWorld) {
  const auto mounts = tuktukMounts();
  Gen g;
  g.noise = 0.05;
  const Truth tr{2.5, 0.0, 0.4};
  DopplerFilterOptions o;
  o.enabled = true;
  DopplerFilter f(mounts, o);
  uint64_t direct = 0, direct_kept = 0, ghosts = 0, ghosts_dropped = 0;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int r = 0; r < 40; ++r) {
    Cloud c = g.cycle(tr, mounts, 25);
    std::vector<int> ghost(c.points.size(), 0);
    for (size_t i = 0; i < c.points.size(); ++i) {
      if (u01(g.rng) >= 0.25) continue;
      // A second-order bounce (2x the range rate) or a target moving at 1-3 m/s along the line of sight.
      const float rr = c.points[i].range_rate;
      const float moved = u01(g.rng) < 0.5 ? rr : static_cast<float>(rr + (u01(g.rng) < 0.5 ? -1 : 1) * (1.0 + 2.0 * u01(g.rng)));
      c.points[i].range_rate = moved == rr ? 2.0f * rr : moved;
      // A bounce whose doubled range rate stays within the residual is not a detectable ghost.
      ghost[i] = std::fabs(c.points[i].range_rate - rr) > 2.0 * o.max_residual ? 1 : 2;
    }
    const Cloud before = c;
    std::vector<uint8_t> kept;
    f.apply(c, &kept);
    ASSERT_EQ(kept.size(), before.points.size());
    size_t n_kept = 0;
    for (size_t i = 0; i < kept.size(); ++i) {
      n_kept += kept[i];
      if (ghost[i] == 0) {
        ++direct;
        direct_kept += kept[i];
      } else if (ghost[i] == 1) {
        ++ghosts;
        ghosts_dropped += !kept[i];
      }
    }
    ASSERT_EQ(c.points.size(), n_kept);
    // The survivors keep their order and values.
    size_t w = 0;
    for (size_t i = 0; i < kept.size(); ++i)
      if (kept[i]) EXPECT_EQ(c.points[w++].range_rate, before.points[i].range_rate);
  }
  ASSERT_GT(ghosts, 300u);
  EXPECT_EQ(ghosts_dropped, ghosts);
  EXPECT_GT(static_cast<double>(direct_kept) / direct, 0.99);
  const auto& s = f.stats();
  EXPECT_EQ(s.clouds, 40u);
  EXPECT_EQ(s.kept + s.dropped_inconsistent + s.kept_unjudged, 40u * 100u);
  EXPECT_EQ(s.clouds_unjudged, 0u);
}

TEST(DopplerFilter, ACloudWithoutEgoMotionIsKeptAndCounted) {
  const auto mounts = tuktukMounts();
  Gen g;
  DopplerFilterOptions o;
  o.enabled = true;
  DopplerFilter f(mounts, o);
  Cloud c = g.cycle({2, 0, 0}, mounts, 2);  // 8 detections: too few for an estimate
  std::vector<uint8_t> kept;
  f.apply(c, &kept);
  EXPECT_EQ(c.points.size(), 8u);
  EXPECT_EQ(f.stats().clouds_unjudged, 1u);
  EXPECT_EQ(f.stats().kept_unjudged, 8u);
  EXPECT_EQ(f.egoStats().rejected[static_cast<size_t>(EgoReject::kTooFewDetections)], 1u);
  for (uint8_t k : kept) EXPECT_EQ(k, 1);
  o.max_residual = 0.0;
  EXPECT_THROW(DopplerFilter(mounts, o), std::invalid_argument);
}

// radar_ego_motion's ~params and candump_to_bag's --set ego.* read one table,
// whose bounds are the estimator's own checks.
TEST(EgoMotion, KeyTableHoldsTheEstimatorsBounds) {
  const auto& t = EgoMotionOptions::table();
  EXPECT_EQ(t.names(),
            "min_detections, min_inliers, min_inlier_ratio, inlier_threshold, ransac_iterations, min_range, "
            "max_abs_range_rate, min_geometry, min_sigma, nonholonomic, nonholonomic_x, nonholonomic_sigma, stamp");
  EgoMotionOptions o;
  EXPECT_EQ(o.stamp, EgoStamp::kYawRate);
  t.set(o, "stamp", "inliers");
  EXPECT_EQ(o.stamp, EgoStamp::kInlierMean);
  EXPECT_THROW(t.set(o, "stamp", "median"), OptionError);
  EXPECT_EQ(o.stamp, EgoStamp::kInlierMean);
  t.set(o, "min_detections", "12");
  t.set(o, "nonholonomic", "true");
  t.set(o, "nonholonomic_x", "-1.2");
  EXPECT_EQ(o.min_detections, 12);
  EXPECT_TRUE(o.nonholonomic);
  EXPECT_EQ(o.nonholonomic_x, -1.2);
  EXPECT_NO_THROW(EgoMotionEstimator(tuktukMounts(), o));
  // A value the table accepts at its bound, the estimator accepts too; one beyond, neither.
  for (const char* k : {"min_detections", "min_inliers", "ransac_iterations"}) {
    const auto* key = t.find(k);
    ASSERT_NE(key, nullptr);
    EgoMotionOptions m;
    key->integer(m) = static_cast<int>(key->min);
    EXPECT_NO_THROW(t.checkBounds(m)) << k;
    EXPECT_NO_THROW(EgoMotionEstimator(tuktukMounts(), m)) << k;
    key->integer(m) = static_cast<int>(key->min) - 1;
    EXPECT_THROW(t.checkBounds(m), OptionError) << k;
    EXPECT_THROW(EgoMotionEstimator(tuktukMounts(), m), std::invalid_argument) << k;
  }
  for (const char* k : {"inlier_threshold", "max_abs_range_rate", "min_geometry", "min_sigma", "nonholonomic_sigma"}) {
    const auto* key = t.find(k);
    ASSERT_NE(key, nullptr);
    EXPECT_TRUE(key->min_open) << k;
    EgoMotionOptions m;
    key->real(m) = 0.0;
    EXPECT_THROW(t.checkBounds(m), OptionError) << k;
    EXPECT_THROW(EgoMotionEstimator(tuktukMounts(), m), std::invalid_argument) << k;
  }
  try {
    t.set(o, "min_inlier_ratio", "1.5", "--set ego.");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "--set ego.min_inlier_ratio: 1.5 is outside [0, 1]");
  }
}

// The temporal filter over cycles (radar/ego_twist_filtered): on a constant
// twist it averages the noise down and stays within its covariance; it
// follows a yaw-rate ramp (a turn's clothoid entry) without lag once
// converged; a gap or time going back restarts it; bad options are refused.
TEST(EgoTwistFilter, AveragesNoiseFollowsARampAndRestartsOnGaps) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sv = 0.012, sw = deg2rad(0.75), dt = 0.072;
  auto cycle = [&](double t, double vx, double w, bool noisy) {
    EgoMotion m;
    m.stamp = t;
    m.vx = vx + (noisy ? sv * n01(rng) : 0.0);
    m.vy = noisy ? sv * n01(rng) : 0.0;
    m.yaw_rate = w + (noisy ? sw * n01(rng) : 0.0);
    m.cov = Eigen::Vector3d(sv * sv, sv * sv, sw * sw).asDiagonal();
    return m;
  };
  // The defaults (tuned to the garage's turns) take off about a fifth; a
  // smaller jerk density smooths harder.
  EgoTwistFilter f;
  EgoTwistFilterOptions smooth_o;
  smooth_o.jerk_yaw = 0.05;
  EgoTwistFilter smooth(smooth_o);
  double se_raw = 0.0, se_f = 0.0, se_s = 0.0, nees = 0.0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const EgoMotion m = cycle(10.0 + i * dt, 2.5, 0.1, true);
    const EgoMotion o = f.update(m), s = smooth.update(m);
    EXPECT_EQ(o.stamp, m.stamp);
    if (i < 50) continue;
    se_raw += (m.yaw_rate - 0.1) * (m.yaw_rate - 0.1);
    se_f += (o.yaw_rate - 0.1) * (o.yaw_rate - 0.1);
    se_s += (s.yaw_rate - 0.1) * (s.yaw_rate - 0.1);
    nees += (o.yaw_rate - 0.1) * (o.yaw_rate - 0.1) / o.cov(2, 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(se_f / n), 0.85 * std::sqrt(se_raw / n));
  EXPECT_LT(std::sqrt(se_s / n), 0.5 * std::sqrt(se_raw / n));
  EXPECT_GT(nees / n, 0.3);  // consistent: the filter's variance is about its error's
  EXPECT_LT(nees / n, 3.0);
  EXPECT_EQ(f.restarts(), 0u);

  // A ramp of 1.2 rad/s^2 for 1 s, noise free: no lag once converged.
  EgoTwistFilter r;
  double worst = 0.0;
  for (int i = 0; i < 14; ++i) {
    const double t = i * dt, w = 0.2 + 1.2 * t;
    const EgoMotion o = r.update(cycle(t, 2.5, w, false));
    if (i >= 8) worst = std::max(worst, std::fabs(o.yaw_rate - w));
  }
  EXPECT_LT(worst, 0.01);

  // A gap of 1 s (> max_gap 0.5 s) and time going back restart it at the cycle given.
  const EgoMotion late = cycle(10.0 + 400 * dt + 1.0, 1.0, -0.4, false);
  const EgoMotion o = f.update(late);
  EXPECT_EQ(f.restarts(), 1u);
  EXPECT_EQ(o.yaw_rate, -0.4);
  EXPECT_EQ(o.vx, 1.0);
  f.update(cycle(late.stamp - 2.0, 1.0, -0.4, false));
  EXPECT_EQ(f.restarts(), 2u);

  EgoTwistFilterOptions bad;
  bad.jerk_yaw = 0.0;
  EXPECT_THROW(EgoTwistFilter{bad}, std::invalid_argument);
  bad = EgoTwistFilterOptions();
  bad.max_gap = std::nan("");
  EXPECT_THROW(EgoTwistFilter{bad}, std::invalid_argument);
}
