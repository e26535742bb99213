// rostest: mrpt_graphslam on a synthetic garage drive. map and
// robot_trajectory appear, the trajectory stays near the ground truth, tf
// map->odom is broadcast, a scan in a frame without tf is refused by name, and
// /diagnostics says why: per decider, candidates tried, accepted, rejected by gate.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/transform_listener.h>

#include <map>

#include "radar_slam/ros/conversions.h"
#include "radar_slam/slam/synthetic_garage.h"

using namespace radar_slam;

namespace {
template <class Pred>
bool waitFor(Pred pred, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (pred()) return true;
    ros::WallDuration(0.02).sleep();
  }
  return pred();
}
}  // namespace

TEST(SlamNode, MapAndTrajectoryFromAGarageDrive) {
  ros::NodeHandle nh;
  nav_msgs::OccupancyGrid::ConstPtr map;
  nav_msgs::Path::ConstPtr path;
  bool refused_by_name = false;
  std::map<std::string, double> decisions;  // "say why" on /diagnostics
  auto s1 = nh.subscribe<nav_msgs::OccupancyGrid>("map", 1, [&](const nav_msgs::OccupancyGrid::ConstPtr& m) { map = m; });
  auto s2 = nh.subscribe<nav_msgs::Path>("robot_trajectory", 1, [&](const nav_msgs::Path::ConstPtr& p) { path = p; });
  auto s3 = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& d) {
    for (const auto& st : d->status)
      for (const auto& kv : st.values)
        if (kv.key == "last event" && kv.value.find("radar_nowhere") != std::string::npos) refused_by_name = true;
        else if (kv.key.rfind("CRadarNRD candidates ", 0) == 0 || kv.key.rfind("CRadarERD candidates ", 0) == 0 ||
                 kv.key.rfind("odometry ", 0) == 0)
          decisions[kv.key] = std::stod(kv.value);
  });
  auto odom_pub = nh.advertise<nav_msgs::Odometry>("odometry", 1000);
  auto scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
  ASSERT_TRUE(waitFor([&] { return odom_pub.getNumSubscribers() > 0 && scan_pub.getNumSubscribers() > 0; }, 30));

  slam::GarageOptions g;
  g.laps = 0.3;
  // The node runs the shipped config/graphslam.ini, whose odometry noise
  // model is the simulated vehicle's gyro (0.05 deg/sqrt(m)); the synthetic
  // garage's default odometry is ten times noisier in yaw.
  g.odom_yaw_walk = 0.05 * M_PI / 180.0;
  const slam::GarageData d = slam::simulateGarage(g);
  const double t0 = ros::Time::now().toSec();
  sensor_msgs::LaserScan bad = ros_conv::toLaserScan(d.scans.front(), "radar_nowhere");
  bad.header.stamp.fromSec(t0 - 1.0);
  scan_pub.publish(bad);
  size_t oi = 0;
  for (const Scan& s : d.scans) {
    while (oi < d.odometry.size() && d.odometry[oi].t <= s.beamTime(s.size() - 1) + 0.02) {
      EkfState st;
      st.x(0) = d.odometry[oi].pose.x;
      st.x(1) = d.odometry[oi].pose.y;
      st.x(2) = d.odometry[oi].pose.yaw;
      st.stamp = t0 + d.odometry[oi].t;
      odom_pub.publish(ros_conv::toOdometry(st, "odom", "base_link"));
      ++oi;
    }
    Scan shifted = s;
    shifted.stamp += t0;
    scan_pub.publish(ros_conv::toLaserScan(shifted, "base_link"));
    ros::WallDuration(0.004).sleep();
    ros::spinOnce();
  }
  ASSERT_TRUE(waitFor([&] { return map && path && path->poses.size() > d.scans.size() / 2; }, 30));
  EXPECT_EQ(map->header.frame_id, "map");
  EXPECT_GT(map->info.width * map->info.height, 1000u);
  size_t occupied = 0;
  for (int8_t v : map->data) occupied += v >= 65;
  EXPECT_GT(occupied, 100u);

  // the trajectory stays within 0.5 m of the ground truth over this short drive
  PoseHistory gt(1e9);
  for (const auto& q : d.ground_truth) gt.add(t0 + q.t, q.pose);
  double worst = 0;
  for (const auto& ps : path->poses) {
    Pose2D q;
    ASSERT_TRUE(gt.at(ps.header.stamp.toSec(), q));
    worst = std::max(worst, std::hypot(ps.pose.position.x - q.x, ps.pose.position.y - q.y));
  }
  EXPECT_LT(worst, 0.5);

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  EXPECT_TRUE(buffer.canTransform("map", "odom", ros::Time(0), ros::Duration(5.0)));
  EXPECT_TRUE(waitFor([&] { return refused_by_name; }, 10));
  // Say why: per decider, candidates tried = accepted + rejected by gate; the odometry noise in use.
  ASSERT_TRUE(waitFor([&] { return decisions.count("CRadarNRD candidates tried") && decisions["CRadarNRD candidates tried"] > 10; }, 10));
  for (const char* d : {"CRadarNRD", "CRadarERD"}) {
    const std::string p = std::string(d) + " candidates ";
    ASSERT_TRUE(decisions.count(p + "tried")) << p;
    double sum = 0;
    for (const auto& kv : decisions)
      if (kv.first.rfind(p + "accepted", 0) == 0 || kv.first.rfind(p + "rejected by ", 0) == 0) sum += kv.second;
    EXPECT_EQ(sum, decisions[p + "tried"]) << p;
  }
  EXPECT_GT(decisions["CRadarNRD candidates accepted"], 0.0);
  EXPECT_GT(decisions["odometry yaw noise in use (deg/sqrt(m))"], 0.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_slam_node");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
