// The deskew conversion (src/slam/deskew.cpp) against analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "radar_slam/slam/deskew.h"

using namespace radar_slam;
using namespace radar_slam::slam;

namespace {

// Constant twist from the origin: v m/s forward, w rad/s.
Pose2D arcPose(double v, double w, double t) {
  return {v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t)), w * t};
}

PoseHistory arcOdometry(double v, double w, double t0, double t1, double rate = 200.0) {
  PoseHistory h(100.0);
  for (double t = t0; t <= t1 + 1e-9; t += 1.0 / rate) h.add(t, arcPose(v, w, t));
  return h;
}

// A sweep of `n` beams over 360° (angle_min -pi) in base_link, beam i cast at
// its own time from the arc pose, against the wall x = wall_x (odom), |y| <= 20.
Scan sweepAgainstWall(double v, double w, double scan_time, double wall_x, int n = 180) {
  Scan s;
  s.stamp = 0.0;
  s.angle_min = -kPi;
  s.angle_increment = 2.0 * kPi / n;
  s.angle_max = s.angle_min + (n - 1) * s.angle_increment;
  s.time_increment = scan_time / n;
  s.scan_time = scan_time;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges.assign(size_t(n), std::numeric_limits<float>::infinity());
  for (int i = 0; i < n; ++i) {
    const Pose2D p = arcPose(v, w, s.beamTime(size_t(i)));
    const double d = p.yaw + s.angle(size_t(i));
    if (std::cos(d) <= 1e-6) continue;
    const double r = (wall_x - p.x) / std::cos(d);
    const double y = p.y + r * std::sin(d);
    if (r > 0 && r <= s.range_max && std::fabs(y) <= 20.0) s.ranges[size_t(i)] = float(r);
  }
  return s;
}

// Largest orthogonal distance of the points from their total-least-squares line.
double lineFitMaxResidual(const std::vector<Point2D>& pts) {
  double mx = 0, my = 0;
  for (const auto& p : pts) mx += p.x, my += p.y;
  mx /= pts.size(), my /= pts.size();
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : pts) sxx += (p.x - mx) * (p.x - mx), sxy += (p.x - mx) * (p.y - my), syy += (p.y - my) * (p.y - my);
  const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double nx = -std::sin(th), ny = std::cos(th);
  double worst = 0;
  for (const auto& p : pts) worst = std::max(worst, std::fabs(nx * (p.x - mx) + ny * (p.y - my)));
  return worst;
}

std::vector<Point2D> inOdom(const UniformScan& u, const Pose2D& base_at_stamp) {
  std::vector<Point2D> out;
  for (const Point2D& p : pointsInBase(u)) out.push_back(transform(base_at_stamp, p.x, p.y));
  return out;
}

}  // namespace

// 10 m/s and 1 rad/s with the DDAF's 0.05 s sweep: the wall comes out straight
// only when every beam is moved from its own time to the stamp.
TEST(Deskew, StraightWallAtTenMetresPerSecond) {
  const PoseHistory odom = arcOdometry(10.0, 1.0, -0.1, 0.2);
  const Scan s = sweepAgainstWall(10.0, 1.0, 0.05, 4.0);
  DeskewOptions on, off;
  off.deskew = false;
  UniformScan a, b;
  ASSERT_EQ(convertScan(s, odom, Pose2D{}, on, &a), DeskewResult::kOk);
  ASSERT_EQ(convertScan(s, odom, Pose2D{}, off, &b), DeskewResult::kOk);
  const auto pa = inOdom(a, arcPose(10.0, 1.0, 0.0)), pb = inOdom(b, arcPose(10.0, 1.0, 0.0));
  ASSERT_GT(pa.size(), 50u);
  ASSERT_GT(pb.size(), 50u);
  EXPECT_LT(lineFitMaxResidual(pa), 0.005);
  EXPECT_GT(lineFitMaxResidual(pb), 0.10);
  // and the deskewed wall is where it is: x = 4 in odom
  for (const auto& p : pa) EXPECT_NEAR(p.x, 4.0, 0.005);
}

// Standing still, the conversion is an exact re-indexing onto MRPT's grid.
TEST(Deskew, StandingStillKeepsEveryBeam) {
  PoseHistory odom(10.0);
  odom.add(-1.0, Pose2D{});
  odom.add(1.0, Pose2D{});
  Scan s;
  s.angle_min = -0.5;
  s.angle_increment = 0.01;
  s.angle_max = -0.5 + 0.01 * 99;
  s.time_increment = 0.001;
  s.range_min = 0.1;
  s.range_max = 20;
  for (int i = 0; i < 100; ++i) s.ranges.push_back(float(5.0 + 0.01 * i));
  UniformScan u;
  ASSERT_EQ(convertScan(s, odom, Pose2D{1.0, 0.5, 0.3}, DeskewOptions{}, &u), DeskewResult::kOk);
  ASSERT_EQ(u.size(), 100u);
  for (size_t k = 0; k < 100; ++k) {
    ASSERT_TRUE(u.valid[k]) << k;
    EXPECT_NEAR(u.ranges[k], s.ranges[k], 1e-4) << k;
    EXPECT_NEAR(wrapAngle(u.sensor_pose.yaw + u.angle(k) - 0.3), s.angle(k), 1e-9);
  }
  EXPECT_NEAR(u.sensor_pose.x, 1.0, 1e-12);
  EXPECT_NEAR(u.sensor_pose.y, 0.5, 1e-12);
}

// A negative increment gives the same points as the same scan in increasing order.
TEST(Deskew, NegativeIncrementMatchesReversedScan) {
  const PoseHistory odom = arcOdometry(5.0, 0.8, -0.1, 0.2);
  Scan s = sweepAgainstWall(5.0, 0.8, 0.05, 6.0);
  Scan r = s;  // same beams, listed from the last angle down, same beam times per beam
  r.angle_min = s.angle_max;
  r.angle_max = s.angle_min;
  r.angle_increment = -s.angle_increment;
  r.stamp = s.beamTime(s.size() - 1);
  r.time_increment = -s.time_increment;
  std::reverse(r.ranges.begin(), r.ranges.end());
  UniformScan a, b;
  ASSERT_EQ(convertScan(s, odom, Pose2D{}, DeskewOptions{}, &a), DeskewResult::kOk);
  ASSERT_EQ(convertScan(r, odom, Pose2D{}, DeskewOptions{}, &b), DeskewResult::kOk);
  Pose2D pa, pb;
  odom.at(s.stamp, pa);
  odom.at(r.stamp, pb);
  const auto qa = inOdom(a, pa), qb = inOdom(b, pb);
  ASSERT_GT(qa.size(), 50u);
  EXPECT_LT(lineFitMaxResidual(qb), 0.005);
  for (const auto& p : qb) EXPECT_NEAR(p.x, 6.0, 0.005);
}

// +Inf (no return), NaN (invalid) and out-of-limits ranges never become points;
// the full circle's first and last beams are neighbours.
TEST(Deskew, InvalidRangesAndFullCircle) {
  PoseHistory odom(10.0);
  odom.add(-1.0, Pose2D{});
  odom.add(1.0, Pose2D{});
  Scan s;
  s.angle_min = -kPi;
  s.angle_increment = 2 * kPi / 8;
  s.angle_max = s.angle_min + 7 * s.angle_increment;
  s.range_min = 0.5;
  s.range_max = 10;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  s.ranges = {3.f, inf, nan, 0.2f, 11.f, -inf, 4.f, 3.f};
  UniformScan u;
  ASSERT_EQ(convertScan(s, odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kOk);
  ASSERT_EQ(u.size(), 8u);
  const std::vector<char> expect = {1, 0, 0, 0, 0, 0, 1, 1};
  for (size_t k = 0; k < 8; ++k) EXPECT_EQ(u.valid[k], expect[k]) << k;
  EXPECT_EQ(pointsInBase(u).size(), 3u);
}

// A scan whose beam times odometry does not cover yet waits; one older than
// the odometry history is refused; neither gets a guessed pose.
TEST(Deskew, RefusesUncoveredBeamTimes) {
  PoseHistory odom(10.0);
  odom.add(0.0, Pose2D{});
  odom.add(0.04, Pose2D{0.1, 0, 0});
  Scan s = sweepAgainstWall(2.5, 0.5, 0.05, 6.0);  // beams from 0 to 0.0497 s
  UniformScan u;
  EXPECT_EQ(convertScan(s, odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kOdometryNotYet);
  odom.add(0.06, Pose2D{0.15, 0, 0});
  EXPECT_EQ(convertScan(s, odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kOk);
  s.stamp = -0.5;
  EXPECT_EQ(convertScan(s, odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kOdometryTooOld);
  Scan one = s;
  one.ranges.resize(1);
  EXPECT_EQ(convertScan(one, odom, Pose2D{}, DeskewOptions{}, &u), DeskewResult::kTooFewBeams);
}
