// Round trips of every two-way conversion between core types and ROS messages.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "radar_slam/ros/conversions.h"

using namespace radar_slam;

TEST(Conversions, CloudRoundTrip) {
  Cloud c;
  c.stamp = 1700000000.123456;
  for (int i = 0; i < 10; ++i) {
    RadarPoint p;
    p.x = 0.5f * i;
    p.y = -0.25f * i;
    p.z = 0.64f;
    p.rcs = -10.0f + i;
    p.range_rate = 0.1f * i;
    p.t = 0.0125f * (i % 4);
    p.unit = static_cast<uint8_t>(i % 4);
    c.points.push_back(p);
  }
  const auto msg = ros_conv::toPointCloud2(c, "base_link");
  EXPECT_EQ(msg.header.frame_id, "base_link");
  EXPECT_EQ(msg.width, 10u);
  Cloud back;
  ros_conv::CloudReadStats st;
  std::string err;
  ASSERT_TRUE(ros_conv::fromPointCloud2(msg, back, st, &err)) << err;
  EXPECT_TRUE(st.has_t && st.has_rcs && st.has_unit);
  EXPECT_NEAR(back.stamp, c.stamp, 1e-6);
  ASSERT_EQ(back.points.size(), c.points.size());
  for (size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(back.points[i].x, c.points[i].x);
    EXPECT_EQ(back.points[i].y, c.points[i].y);
    EXPECT_EQ(back.points[i].rcs, c.points[i].rcs);
    EXPECT_EQ(back.points[i].range_rate, c.points[i].range_rate);
    EXPECT_EQ(back.points[i].t, c.points[i].t);
    EXPECT_EQ(back.points[i].unit, c.points[i].unit);
  }
}

TEST(Conversions, CloudReaderDropsNonFiniteAndToleratesMissingT) {
  Cloud c;
  c.stamp = 5.0;
  c.points.resize(3);
  c.points[1].x = std::numeric_limits<float>::quiet_NaN();
  auto msg = ros_conv::toPointCloud2(c, "base_link");
  msg.fields.erase(msg.fields.begin() + 5);  // no 't' field any more
  Cloud back;
  ros_conv::CloudReadStats st;
  ASSERT_TRUE(ros_conv::fromPointCloud2(msg, back, st, nullptr));
  EXPECT_FALSE(st.has_t);
  EXPECT_EQ(st.non_finite, 1u);
  EXPECT_EQ(back.points.size(), 2u);
  msg.fields.erase(msg.fields.begin());  // no 'x'
  std::string err;
  EXPECT_FALSE(ros_conv::fromPointCloud2(msg, back, st, &err));
  EXPECT_NE(err.find("'x'"), std::string::npos);
}

TEST(Conversions, ScanRoundTrip) {
  Scan s;
  s.stamp = 42.5;
  s.angle_min = -kPi + 0.5 * deg2rad(2);
  s.angle_increment = deg2rad(2);
  s.angle_max = s.angle_min + 179 * s.angle_increment;
  s.time_increment = 0.05 / 180;
  s.scan_time = 0.05;
  s.range_min = 0.1;
  s.range_max = 12;
  s.ranges.assign(180, std::numeric_limits<float>::infinity());
  s.ranges[7] = 3.25f;
  s.intensities.assign(180, 0.0f);
  s.intensities[7] = 11.5f;
  const Scan b = ros_conv::fromLaserScan(ros_conv::toLaserScan(s, "base_link"));
  EXPECT_NEAR(b.stamp, s.stamp, 1e-9);
  EXPECT_NEAR(b.angle_min, s.angle_min, 1e-6);
  EXPECT_NEAR(b.angle_increment, s.angle_increment, 1e-7);
  EXPECT_NEAR(b.time_increment, s.time_increment, 1e-10);
  EXPECT_EQ(b.ranges, s.ranges);
  EXPECT_EQ(b.intensities, s.intensities);
}

TEST(Conversions, TransformRoundTripAndYaw) {
  for (double yaw : {-3.1, -1.0, 0.0, 0.5, 3.1}) {
    const Pose2D p{1.5, -2.25, yaw};
    const auto t = ros_conv::toTransform(p, 3.0, "odom", "base_link", 0.64);
    EXPECT_EQ(t.header.frame_id, "odom");
    EXPECT_EQ(t.child_frame_id, "base_link");
    const Pose2D b = ros_conv::fromTransform(t.transform);
    EXPECT_NEAR(b.x, p.x, 1e-12);
    EXPECT_NEAR(b.y, p.y, 1e-12);
    EXPECT_NEAR(b.yaw, yaw, 1e-12);
  }
}

TEST(Conversions, OdometryCarriesPoseTwistAndCovariance) {
  EkfState s;
  s.stamp = 12.0;
  s.x << 1, 2, 0.3, 2.5, 0.1;
  s.P.setIdentity();
  s.P(0, 1) = s.P(1, 0) = 0.2;
  s.P(2, 2) = 0.05;
  const auto o = ros_conv::toOdometry(s, "odom", "base_link");
  EXPECT_EQ(o.child_frame_id, "base_link");
  EXPECT_NEAR(ros_conv::yawOf(o.pose.pose.orientation), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(o.pose.covariance[1], 0.2);   // x-y
  EXPECT_DOUBLE_EQ(o.pose.covariance[35], 0.05);  // yaw-yaw
  EXPECT_DOUBLE_EQ(o.twist.twist.linear.x, 2.5);
  EXPECT_DOUBLE_EQ(o.twist.twist.angular.z, 0.1);
}

// The layout was never checked against the data; a 't' at offset
// 100000 made radar_slam_offline die with SIGSEGV in readAt<float>.
namespace {
sensor_msgs::PointCloud2 threePoints() {
  Cloud c;
  c.stamp = 1700000000.0;
  c.points.resize(3);
  for (int i = 0; i < 3; ++i) {
    c.points[i].x = 1.0f + i;
    c.points[i].t = 0.01f * i;
  }
  return ros_conv::toPointCloud2(c, "base_link");
}
}  // namespace

TEST(Conversions, CloudLayoutOutsideTheDataIsRefusedWithAReason) {
  struct Case {
    const char* what;
    std::function<void(sensor_msgs::PointCloud2&)> spoil;
  };
  const Case cases[] = {
      {"t offset 100000", [](sensor_msgs::PointCloud2& m) { m.fields[5].offset = 100000; }},
      {"x offset at the end of the point", [](sensor_msgs::PointCloud2& m) { m.fields[0].offset = 22; }},
      {"unit offset past point_step", [](sensor_msgs::PointCloud2& m) { m.fields[6].offset = 25; }},
      {"offset near 2^32", [](sensor_msgs::PointCloud2& m) { m.fields[1].offset = 0xFFFFFFFEu; }},
      {"row_step shorter than a row", [](sensor_msgs::PointCloud2& m) { m.row_step = 50; }},
      {"data shorter than the rows", [](sensor_msgs::PointCloud2& m) { m.data.resize(60); }},
      {"height 2 with data for one row", [](sensor_msgs::PointCloud2& m) { m.height = 2; }},
      {"width near 2^32", [](sensor_msgs::PointCloud2& m) { m.width = 0xFFFFFFFFu; }},
      {"row_step at 2^32 - 1, two rows", [](sensor_msgs::PointCloud2& m) { m.height = 2; m.row_step = 0xFFFFFFFFu; }},
      {"count 0", [](sensor_msgs::PointCloud2& m) { m.fields[0].count = 0; }},
  };
  for (const Case& c : cases) {
    auto m = threePoints();
    c.spoil(m);
    Cloud back;
    ros_conv::CloudReadStats st;
    std::string err;
    EXPECT_FALSE(ros_conv::fromPointCloud2(m, back, st, &err)) << c.what;
    EXPECT_EQ(st.reject_reason, "bad_layout") << c.what;
    EXPECT_FALSE(err.empty()) << c.what;
    EXPECT_TRUE(back.points.empty()) << c.what;
  }
  // A row_step longer than a row (padding) is a valid layout.
  auto m = threePoints();
  m.row_step = 100;
  m.data.resize(100);
  Cloud back;
  ros_conv::CloudReadStats st;
  std::string err;
  ASSERT_TRUE(ros_conv::fromPointCloud2(m, back, st, &err)) << err;
  EXPECT_EQ(back.points.size(), 3u);
}

// t = 1e30 gave 0 scans with no drop counted; t = 5 s halved DDAF's beams.
TEST(Conversions, PointTimesOutsideTheCycleAreDroppedAndCounted) {
  for (float bad : {1e30f, 5.0f, -0.001f, 1.0001f}) {
    Cloud c;
    c.stamp = 1700000000.0;
    c.points.resize(4);
    c.points[2].t = bad;
    c.points[3].t = 1.0f;  // the bound itself is accepted
    const auto m = ros_conv::toPointCloud2(c, "base_link");
    Cloud back;
    ros_conv::CloudReadStats st;
    ASSERT_TRUE(ros_conv::fromPointCloud2(m, back, st, nullptr));
    EXPECT_EQ(st.t_out_of_range, 1u) << bad;
    EXPECT_EQ(back.points.size(), 3u) << bad;
  }
}

TEST(Conversions, LaserScanLayoutIsChecked) {
  Scan s;
  s.stamp = 42.5;
  s.angle_min = -kPi + 0.5 * deg2rad(2);
  s.angle_increment = deg2rad(2);
  s.angle_max = s.angle_min + 179 * s.angle_increment;
  s.time_increment = 0.05 / 180;
  s.scan_time = 0.05;
  s.range_max = 12;
  s.ranges.assign(180, 3.0f);
  s.intensities.assign(180, 1.0f);
  const auto good = ros_conv::toLaserScan(s, "base_link");
  std::string err;
  EXPECT_TRUE(ros_conv::checkLaserScan(good, &err)) << err;
  std::vector<std::function<void(sensor_msgs::LaserScan&)>> spoil = {
      [](sensor_msgs::LaserScan& m) { m.angle_increment = 0; },
      [](sensor_msgs::LaserScan& m) { m.angle_increment = std::nanf(""); },
      [](sensor_msgs::LaserScan& m) { m.ranges.resize(90); },
      [](sensor_msgs::LaserScan& m) { m.ranges.clear(); },
      [](sensor_msgs::LaserScan& m) { m.intensities.resize(3); },
      [](sensor_msgs::LaserScan& m) { m.time_increment = INFINITY; },
      [](sensor_msgs::LaserScan& m) { m.range_min = 20; },
      [](sensor_msgs::LaserScan& m) { m.range_max = std::nanf(""); },
  };
  for (size_t i = 0; i < spoil.size(); ++i) {
    auto m = good;
    spoil[i](m);
    err.clear();
    EXPECT_FALSE(ros_conv::checkLaserScan(m, &err)) << i;
    EXPECT_FALSE(err.empty()) << i;
  }
}

// The SLAM map as OccupancyGrid: the cell at column c, row r of the grid
// (row 0 at origin_y) is the message's cell index r * width + c, whose centre
// is origin + (c + 0.5, r + 0.5) * resolution (the message's definition).
TEST(Conversions, OccupancyGridRoundTripAndGeometry) {
  slam::GridMap g;
  g.resolution = 0.05;
  g.origin_x = -3.2;
  g.origin_y = 1.5;
  g.width = 7;
  g.height = 4;
  g.data.assign(size_t(g.width * g.height), -1);
  g.data[size_t(1 * g.width + 3)] = 100;  // a wall cell at column 3, row 1
  g.data[0] = 0;                          // free at the lower-left corner
  const ros::Time stamp(1700000000, 5000);
  const nav_msgs::OccupancyGrid m = ros_conv::toOccupancyGrid(g, "map", stamp);
  EXPECT_EQ(m.header.frame_id, "map");
  EXPECT_EQ(m.header.stamp, stamp);
  EXPECT_EQ(m.info.width, 7u);
  EXPECT_EQ(m.info.height, 4u);
  EXPECT_FLOAT_EQ(m.info.resolution, 0.05f);
  EXPECT_EQ(m.info.origin.orientation.w, 1.0);
  // Where the occupied cell lies in the map frame, from the message alone.
  size_t occupied = 0, index = 0;
  for (size_t i = 0; i < m.data.size(); ++i)
    if (m.data[i] == 100) ++occupied, index = i;
  ASSERT_EQ(occupied, 1u);
  const double cx = m.info.origin.position.x + (double(index % m.info.width) + 0.5) * m.info.resolution;
  const double cy = m.info.origin.position.y + (double(index / m.info.width) + 0.5) * m.info.resolution;
  EXPECT_NEAR(cx, -3.2 + 3.5 * 0.05, 1e-6);
  EXPECT_NEAR(cy, 1.5 + 1.5 * 0.05, 1e-6);
  EXPECT_EQ(m.data[0], 0);

  slam::GridMap back;
  std::string err;
  ASSERT_TRUE(ros_conv::fromOccupancyGrid(m, back, &err)) << err;
  EXPECT_EQ(back.width, g.width);
  EXPECT_EQ(back.height, g.height);
  EXPECT_EQ(back.origin_x, g.origin_x);
  EXPECT_EQ(back.origin_y, g.origin_y);
  EXPECT_EQ(back.resolution, double(float(g.resolution)));  // float32 in the message
  EXPECT_EQ(back.data, g.data);

  nav_msgs::OccupancyGrid bad = m;
  bad.data.pop_back();
  EXPECT_FALSE(ros_conv::fromOccupancyGrid(bad, back, &err));
  EXPECT_NE(err.find("27 cells"), std::string::npos) << err;
  bad = m;
  bad.info.origin.orientation = ros_conv::toQuaternion(0.3);
  EXPECT_FALSE(ros_conv::fromOccupancyGrid(bad, back, &err));
  EXPECT_NE(err.find("rotated"), std::string::npos) << err;
}

TEST(Conversions, PathCarriesEveryPoseWithItsOwnStamp) {
  const std::vector<StampedPose> poses = {{10.0, {1.0, 2.0, 0.5}}, {10.25, {1.5, 2.5, -3.0}}, {10.5, {2.0, 2.0, 3.1}}};
  const ros::Time now(20.0);
  const nav_msgs::Path p = ros_conv::toPath(poses, "map", now);
  EXPECT_EQ(p.header.frame_id, "map");
  EXPECT_EQ(p.header.stamp, now);
  ASSERT_EQ(p.poses.size(), 3u);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(p.poses[i].header.frame_id, "map");
    EXPECT_NEAR(p.poses[i].header.stamp.toSec(), poses[i].t, 1e-9);
    EXPECT_EQ(p.poses[i].pose.position.x, poses[i].pose.x);
    EXPECT_EQ(p.poses[i].pose.position.y, poses[i].pose.y);
    EXPECT_NEAR(ros_conv::yawOf(p.poses[i].pose.orientation), poses[i].pose.yaw, 1e-12);
    // A unit quaternion about z, the same as the one toTransform writes.
    const auto& q = p.poses[i].pose.orientation;
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
    EXPECT_EQ(q.z, ros_conv::toTransform(poses[i].pose, poses[i].t, "a", "b").transform.rotation.z);
  }
}

TEST(Conversions, PoseRoundTripThroughOdometryAndTransform) {
  EkfState s;
  s.stamp = 12.5;
  s.x << 3.25, -1.5, -2.9, 1.0, 0.1;
  const auto o = ros_conv::toOdometry(s, "odom", "base_link");
  const Pose2D p = ros_conv::fromPose(o.pose.pose);
  EXPECT_EQ(p.x, 3.25);
  EXPECT_EQ(p.y, -1.5);
  EXPECT_NEAR(p.yaw, -2.9, 1e-12);
  const Pose2D q = ros_conv::fromTransform(ros_conv::toTransform(p, s.stamp, "odom", "base_link").transform);
  EXPECT_EQ(q.x, p.x);
  EXPECT_EQ(q.y, p.y);
  EXPECT_NEAR(q.yaw, p.yaw, 1e-12);
}
