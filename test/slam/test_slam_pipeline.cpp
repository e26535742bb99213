// The front end: waiting for odometry, drops by reason, time going backwards.
#include <gtest/gtest.h>

#include <limits>

#include "garage_run.h"

using namespace radar_slam;
using namespace radar_slam::slam;

namespace {
Scan smallScan(Time stamp) {
  Scan s;
  s.stamp = stamp;
  s.angle_min = -1;
  s.angle_increment = 0.1;
  s.angle_max = -1 + 0.1 * 20;
  s.time_increment = 0.001;
  s.range_min = 0.1;
  s.range_max = 10;
  s.ranges.assign(21, 5.f);
  return s;
}
}  // namespace

TEST(SlamPipeline, WaitsForOdometryThenDropsWithAReason) {
  SlamOptions o = defaultOptions();
  o.pipeline.odom_wait_tolerance = 0.5;
  SlamPipeline p(o);
  p.addOdometry(0.0, Pose2D{});
  p.addOdometry(0.01, Pose2D{});
  p.addScan(smallScan(0.005), Pose2D{}, 0.005);  // last beam at 0.025: not covered yet
  EXPECT_EQ(p.process(0.1), 0u);
  EXPECT_EQ(p.counters().dropped.count("odometry_timeout"), 0u);
  p.addOdometry(0.03, Pose2D{});
  EXPECT_EQ(p.process(0.2), 1u);  // covered now
  p.addScan(smallScan(0.5), Pose2D{}, 0.5);
  EXPECT_EQ(p.process(0.9), 0u);
  EXPECT_EQ(p.process(1.1), 0u);  // waited 0.6 s > 0.5 s
  EXPECT_EQ(p.counters().dropped.at("odometry_timeout"), 1u);
  EXPECT_EQ(p.counters().scans_used, 1u);
}

TEST(SlamPipeline, RefusesScansOlderThanTheOdometry) {
  SlamPipeline p(defaultOptions());
  p.addOdometry(1.0, Pose2D{});
  p.addOdometry(2.0, Pose2D{});
  p.addScan(smallScan(0.5), Pose2D{}, 2.0);
  EXPECT_EQ(p.process(2.0), 0u);
  EXPECT_EQ(p.counters().dropped.at("odometry_too_old"), 1u);
}

TEST(SlamPipeline, TimeGoingBackwardsResetsTheEngine) {
  SlamOptions o = defaultOptions();
  GarageOptions g;
  g.laps = 0.1;
  const GarageData d = simulateGarage(g);
  auto p = runGarage(o, d);
  ASSERT_GT(p->engine().stats().nodes, 2u);
  EXPECT_TRUE(p->addOdometry(0.0, Pose2D{}));  // a looping rosbag play
  EXPECT_EQ(p->counters().resets, 1u);
  EXPECT_NE(p->lastReset().find("backwards"), std::string::npos);
  EXPECT_EQ(p->engine().stats().nodes, 0u);
  EXPECT_EQ(p->engine().stats().scans, 0u);
}
