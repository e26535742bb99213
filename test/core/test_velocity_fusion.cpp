// Velocity fusion EKF: the plain EKF without radar, the same result for late
// (out-of-order) radar measurements as for ordered ones, the wheel scale and
// gyro errors learnt from the radar, radar-only odometry, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/ekf/velocity_fusion.h"

using namespace radar_slam;

namespace {

// A drive: straight, a left turn, straight, a right turn (true speed, yaw rate).
void truthAt(double s, double& v, double& w) {
  v = 2.5;
  const double p = std::fmod(s, 40.0);
  w = p < 10.0 ? 0.0 : p < 20.0 ? 0.5 : p < 30.0 ? 0.0 : -0.3;
}

struct Meas {
  double t;
  bool radar;
  double v, w;
};

// Vehicle messages at 50 Hz with a wheel scale error, a gyro bias and scale
// error and noise; radar estimates at 20 Hz with their noise, each `delay`
// seconds after its stamp (the order in which a node receives them).
std::vector<Meas> drive(double duration, double delay, uint32_t seed, double ks = 0.02, double bg = 0.002,
                        double kg = 0.01) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<std::pair<double, Meas>> arrivals;
  for (int k = 0; k * 0.02 <= duration; ++k) {
    const double t = 100.0 + k * 0.02;
    double v, w;
    truthAt(t - 100.0, v, w);
    arrivals.push_back({t, {t, false, v * (1 + ks) + 0.02 * n01(rng), w * (1 + kg) + bg + 0.004 * n01(rng)}});
  }
  for (int k = 0; k * 0.05 <= duration; ++k) {
    const double t = 100.0 + k * 0.05 + 0.013;
    double v, w;
    truthAt(t - 100.0, v, w);
    arrivals.push_back({t + delay, {t, true, v + 0.015 * n01(rng), w + 0.013 * n01(rng)}});
  }
  std::stable_sort(arrivals.begin(), arrivals.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Meas> out;
  for (const auto& a : arrivals) out.push_back(a.second);
  return out;
}

Eigen::Matrix2d radarCov() {
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = 0.015 * 0.015;
  R(1, 1) = 0.013 * 0.013;
  return R;
}

void feed(VelocityFusionEkf& f, const std::vector<Meas>& ms) {
  for (const Meas& m : ms) {
    if (m.radar)
      f.addRadar(m.t, m.v, m.w, radarCov());
    else
      f.addVehicle(m.t, m.v, m.w, 0.05 * 0.05, 0.005 * 0.005);
  }
}

// The true pose at time s of the drive (fine Euler integration).
Pose2D truePose(double s) {
  Pose2D p{0, 0, 0};
  const double h = 1e-4;
  for (double t = 0; t < s - 1e-12; t += h) {
    double v, w;
    truthAt(t + 0.5 * h, v, w);
    const double dt = std::min(h, s - t);
    p.x += v * std::cos(p.yaw + 0.5 * w * dt) * dt;
    p.y += v * std::sin(p.yaw + 0.5 * w * dt) * dt;
    p.yaw += w * dt;
  }
  return p;
}

}  // namespace

TEST(VelocityFusion, WithoutRadarItIsThePlainEkf) {
  const auto ms = drive(60.0, 0.0, 3);
  DeadReckoningEkf plain;
  VelocityFusionOptions o;  // use_radar_velocity false
  VelocityFusionEkf fused(o);
  EXPECT_FALSE(fused.errorsEstimated());
  for (const Meas& m : ms) {
    if (m.radar) {
      EXPECT_EQ(fused.addRadar(m.t, m.v, m.w, radarCov()), VelocityFusionEkf::Result::kUnused);
      continue;
    }
    plain.update(m.t, m.v, m.w, 0.05 * 0.05, 0.005 * 0.005);
    fused.addVehicle(m.t, m.v, m.w, 0.05 * 0.05, 0.005 * 0.005);
    const EkfState s = fused.state();
    ASSERT_NEAR((s.x - plain.state().x).cwiseAbs().maxCoeff(), 0.0, 1e-9) << m.t;
    ASSERT_NEAR((s.P - plain.state().P).cwiseAbs().maxCoeff(), 0.0, 1e-12) << m.t;
  }
  EXPECT_EQ(fused.counts().radar, 0u);
}

TEST(VelocityFusion, LateRadarGivesTheSameStateAsOrderedRadar) {
  VelocityFusionOptions o;
  o.use_radar_velocity = true;
  VelocityFusionEkf ordered(o), late(o);
  feed(ordered, drive(30.0, 0.0, 5));
  feed(late, drive(30.0, 0.12, 5));  // every radar estimate 0.12 s late: 6 vehicle messages after it
  EXPECT_GT(late.counts().reordered, 500u);
  EXPECT_EQ(ordered.counts().reordered, 0u);
  EXPECT_EQ(late.counts().too_late, 0u);
  // The late run has had its last radar estimates; the ordered one too.
  EXPECT_NEAR((late.x() - ordered.x()).cwiseAbs().maxCoeff(), 0.0, 1e-9);
  EXPECT_NEAR((late.P() - ordered.P()).cwiseAbs().maxCoeff(), 0.0, 1e-9);
}

TEST(VelocityFusion, RadarLearnsTheWheelScaleAndGyroErrorsAndBoundsTheDrift) {
  const double ks = 0.02, bg = 0.002, kg = 0.01;
  const auto ms = drive(160.0, 0.08, 11, ks, bg, kg);
  VelocityFusionOptions o;
  VelocityFusionEkf wheel(o);
  o.use_radar_velocity = true;
  VelocityFusionEkf fused(o);
  EXPECT_TRUE(fused.errorsEstimated());
  feed(wheel, ms);
  feed(fused, ms);
  EXPECT_NEAR(fused.x()(5), ks, 0.002);
  EXPECT_NEAR(fused.x()(6), bg, 3e-4);
  EXPECT_NEAR(fused.x()(7), kg, 0.006);
  const Pose2D truth = truePose(fused.stamp() - 100.0);
  const double e_fused = std::hypot(fused.x()(0) - truth.x, fused.x()(1) - truth.y);
  const double e_wheel = std::hypot(wheel.x()(0) - truth.x, wheel.x()(1) - truth.y);
  EXPECT_GT(e_wheel, 5.0);  // 2 % of 400 m and 0.3 rad of heading
  EXPECT_LT(e_fused, 0.2 * e_wheel);
  // The heading error is what is left from before the errors were learnt.
  const double yaw_fused = std::fabs(wrapAngle(fused.x()(2) - truth.yaw));
  const double yaw_wheel = std::fabs(wrapAngle(wheel.x()(2) - truth.yaw));
  EXPECT_GT(yaw_wheel, 0.3);  // 0.002 rad/s over 160 s, and 1 % of the turns
  EXPECT_LT(yaw_fused, 0.15 * yaw_wheel);
}

TEST(VelocityFusion, RadarAloneTracksTheMotion) {
  // Neither wheel nor gyro: the vehicle messages only carry the state forward.
  const auto ms = drive(60.0, 0.08, 13);
  VelocityFusionOptions o;
  o.use_radar_velocity = true;
  o.use_wheel_speed = false;
  o.use_gyro = false;
  VelocityFusionEkf f(o);
  double se_w = 0.0;
  int n = 0;
  for (const Meas& m : ms) {
    if (m.radar)
      f.addRadar(m.t, m.v, m.w, radarCov());
    else
      f.addVehicle(m.t, 99.0, -99.0);  // values that must not be used
    if (!m.radar && m.t > 101.0) {
      double v, w;
      truthAt(f.stamp() - 100.0, v, w);
      // Away from the steps of the yaw rate.
      const double p = std::fmod(f.stamp() - 100.0, 10.0);
      if (p > 1.0 && p < 9.5) {
        se_w += (f.x()(4) - w) * (f.x()(4) - w);
        ++n;
      }
    }
  }
  ASSERT_GT(n, 1000);
  // Smoother than one radar estimate (0.013 rad/s).
  EXPECT_LT(std::sqrt(se_w / n), 0.013);
  EXPECT_NEAR(f.x()(3), 2.5, 0.05);
  const Pose2D truth = truePose(f.stamp() - 100.0);
  EXPECT_LT(std::hypot(f.x()(0) - truth.x, f.x()(1) - truth.y), 1.0);
  EXPECT_GE(f.counts().radar, 1200u);
}

TEST(VelocityFusion, TooLateRadarIsDroppedAndAJumpBackResets) {
  VelocityFusionOptions o;
  o.use_radar_velocity = true;
  VelocityFusionEkf f(o);
  for (int k = 0; k <= 100; ++k) f.addVehicle(10.0 + 0.02 * k, 1.0, 0.0);
  EXPECT_EQ(f.addRadar(10.0, 1.0, 0.0, radarCov()), VelocityFusionEkf::Result::kTooLate);  // 2 s late
  EXPECT_EQ(f.counts().too_late, 1u);
  EXPECT_EQ(f.addRadar(11.9, 1.0, 0.0, radarCov()), VelocityFusionEkf::Result::kReordered);
  EXPECT_EQ(f.addVehicle(5.0, 1.0, 0.0), VelocityFusionEkf::Result::kTimeBackwards);  // a bag started again
  EXPECT_EQ(f.counts().resets, 1u);
  EXPECT_DOUBLE_EQ(f.stamp(), 5.0);
  EXPECT_EQ(f.x()(0), 0.0);
}

TEST(VelocityFusion, OutlyingRadarIsGatedAndBadInputRefused) {
  VelocityFusionOptions o;
  o.use_radar_velocity = true;
  VelocityFusionEkf f(o);
  for (int k = 0; k <= 100; ++k) {
    f.addVehicle(10.0 + 0.02 * k, 2.0, 0.1);
    if (k % 3 == 0) f.addRadar(10.0 + 0.02 * k, 2.0, 0.1, radarCov());
  }
  const double v = f.x()(3);
  EXPECT_EQ(f.addRadar(12.01, 7.0, 0.1, radarCov()), VelocityFusionEkf::Result::kGated);
  EXPECT_EQ(f.counts().gated, 1u);
  EXPECT_NEAR(f.x()(3), v, 1e-3);
  EXPECT_EQ(f.addRadar(12.02, NAN, 0.1, radarCov()), VelocityFusionEkf::Result::kInvalid);
  EXPECT_EQ(f.addRadar(12.02, 2.0, 0.1, Eigen::Matrix2d::Zero()), VelocityFusionEkf::Result::kInvalid);
  EXPECT_EQ(f.addVehicle(12.03, 2.0, INFINITY), VelocityFusionEkf::Result::kInvalid);
  EXPECT_EQ(f.counts().invalid, 3u);
  VelocityFusionOptions bad = o;
  bad.reorder_window = -1.0;
  EXPECT_THROW(VelocityFusionEkf{bad}, std::invalid_argument);
  bad = o;
  bad.gyro_bias_sigma = 0.0;
  EXPECT_THROW(VelocityFusionEkf{bad}, std::invalid_argument);
}

TEST(VelocityFusion, LateRadarMovesThePublishedPoseSmoothly) {
  // What a node publishes after each vehicle message: consecutive poses must
  // not jump when a late radar estimate revises the recent past.
  const auto ms = drive(120.0, 0.08, 17);
  VelocityFusionOptions o;
  o.use_radar_velocity = true;
  VelocityFusionEkf f(o);
  double worst = 0.0, worst_t = 0.0;
  bool have = false;
  double px = 0, py = 0, pt = 0;
  for (const Meas& m : ms) {
    if (m.radar) {
      f.addRadar(m.t, m.v, m.w, radarCov());
      continue;
    }
    f.addVehicle(m.t, m.v, m.w, 0.05 * 0.05, 0.005 * 0.005);
    const double x = f.x()(0), y = f.x()(1);
    if (have) {
      const double step = std::hypot(x - px, y - py), expect = 2.5 * (f.stamp() - pt);
      if (std::fabs(step - expect) > worst) {
        worst = std::fabs(step - expect);
        worst_t = f.stamp();
      }
    }
    have = true;
    px = x;
    py = y;
    pt = f.stamp();
  }
  EXPECT_LT(worst, 0.01) << "at t = " << worst_t;
}

namespace {
// A parameter server stand-in for OptionTable::read: the given names only.
struct MapReader {
  std::map<std::string, double> reals;
  std::map<std::string, bool> flags;
  void operator()(const std::string& n, double& v) const {
    if (reals.count(n)) v = reals.at(n);
  }
  void operator()(const std::string& n, int& v) const {
    if (reals.count(n)) v = static_cast<int>(reals.at(n));
  }
  void operator()(const std::string& n, bool& v) const {
    if (flags.count(n)) v = flags.at(n);
  }
  void operator()(const std::string&, std::string&) const {}
};
}  // namespace

// odometry_ekf's ~params and candump_to_bag's --set odometry.* read one table:
// the plain EKF's keys land in fusion.ekf, used by both filters.
TEST(VelocityFusion, KeyTableReadsIntoTheOneStruct) {
  const auto& t = VelocityFusionOptions::table();
  EXPECT_EQ(t.names(),
            "accel_sigma, yaw_accel_sigma, speed_sigma, yaw_rate_sigma, max_dt, max_gap, use_radar_velocity, "
            "use_wheel_speed, use_gyro, estimate_sensor_errors, wheel_scale_sigma, gyro_bias_sigma, gyro_bias_walk, "
            "gyro_scale_sigma, radar_gate, reorder_window");
  VelocityFusionOptions o;
  MapReader r;
  r.reals = {{"max_gap", 7.5}, {"accel_sigma", 0.4}, {"radar_gate", 9.0}};
  r.flags = {{"use_radar_velocity", true}, {"use_gyro", false}};
  t.read(o, r);
  EXPECT_EQ(o.ekf.max_gap, 7.5);
  EXPECT_EQ(o.ekf.accel_sigma, 0.4);
  EXPECT_EQ(o.radar_gate, 9.0);
  EXPECT_TRUE(o.use_radar_velocity);
  EXPECT_FALSE(o.use_gyro);
  EXPECT_EQ(o.ekf.max_dt, EkfOptions().max_dt);  // not given: the struct's default
  EXPECT_NO_THROW(o.validate());

  // The defaults shown by --help are the struct's.
  for (const auto& d : t.docs(false))
    if (d.name == "gyro_bias_walk") EXPECT_EQ(d.value, "0.0001");
  t.set(o, "max_dt", "2", "--set odometry.");
  EXPECT_EQ(o.ekf.max_dt, 2.0);
}

TEST(VelocityFusion, KeyTableRefusesByName) {
  VelocityFusionOptions o;
  const auto& t = VelocityFusionOptions::table();
  auto refusal = [&](const std::string& k, const std::string& v) -> std::string {
    VelocityFusionOptions m;
    try {
      t.set(m, k, v, "--set odometry.");
    } catch (const OptionError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal("accel_sigma", "0"), "--set odometry.accel_sigma: 0 is outside (0, 1000] m/s^2/sqrtHz");
  EXPECT_EQ(refusal("radar_gate", "-1"), "--set odometry.radar_gate: -1 is outside [0, 1000000]");
  EXPECT_EQ(refusal("use_gyro", "yes"), "--set odometry.use_gyro: 'yes' is not true or false");
  EXPECT_EQ(refusal("max_gap", "inf"), "--set odometry.max_gap: inf is outside (0, 1000000] s");
  EXPECT_NE(refusal("initial_pose_sigma", "1").find("unknown key"), std::string::npos);
  // Across keys: max_gap below max_dt, and wheels or gyro off without the radar.
  o.ekf.max_gap = 0.1;
  EXPECT_THROW(o.validate(), OptionError);
  o = VelocityFusionOptions();
  o.use_wheel_speed = false;
  EXPECT_THROW(o.validate(), OptionError);
  o.use_radar_velocity = true;
  EXPECT_NO_THROW(o.validate());
  o.ekf.speed_sigma = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}
