// rostest: radar_ego_motion (node or nodelet) and odometry_ekf with
// ~use_radar_velocity. We publish clouds whose range rates are those of
// stationary targets under a known motion, and a vehicle/twist whose wheel
// speed is wrong; radar/ego_twist must give the motion, odometry the radar's
// speed (the wheels are not used), and /diagnostics the inlier ratio.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/package.h>
#include <ros/ros.h>

#include <cmath>
#include <mutex>

#include "radar_slam/config.h"
#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/ros/conversions.h"

#include "wait_for.h"

using namespace radar_slam;

namespace {
// Targets on a 5-20 m ring around each unit's boresight, with their static range rate.
Cloud cycleFor(const std::vector<Mount>& mounts, double vx, double w, Time stamp) {
  Cloud c;
  c.stamp = stamp;
  for (size_t u = 0; u < mounts.size(); ++u) {
    const Mount& m = mounts[u];
    for (int i = 0; i < 15; ++i) {
      const double a = m.yaw + deg2rad(-70.0 + 10.0 * i), r = 5.0 + i;
      RadarPoint p;
      p.x = static_cast<float>(m.x + r * std::cos(a));
      p.y = static_cast<float>(m.y + r * std::sin(a));
      const double ux = std::cos(a), uy = std::sin(a);
      // The unit's velocity is (vx - w m.y, w m.x); a stationary target recedes at -u . v_unit.
      p.range_rate = static_cast<float>(-(ux * (vx - w * m.y) + uy * (w * m.x)));
      p.t = 0.01f * static_cast<float>(u);
      p.unit = static_cast<uint8_t>(u);
      c.points.push_back(p);
    }
  }
  return c;
}
}  // namespace

TEST(EgoMotionNode, EstimatesTheMotionAndTheEkfFusesIt) {
  ros::NodeHandle nh;
  const VehicleConfig cfg = loadVehicleConfig(ros::package::getPath("radar_slam") + "/config/tuktuk.yaml");
  const auto mounts = EgoMotionEstimator::mountsOf(cfg);
  std::mutex mx;
  std::vector<geometry_msgs::TwistWithCovarianceStamped> ego;
  std::vector<nav_msgs::Odometry> odom;
  bool diag_seen = false;
  double diag_ratio = -1.0;
  auto s1 = nh.subscribe<geometry_msgs::TwistWithCovarianceStamped>(
      "radar/ego_twist", 100, [&](const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mx);
        ego.push_back(*m);
      });
  // The temporal filter's output: published only with ~publish_filtered (the node launch sets it).
  const bool expect_filtered = ros::NodeHandle("~").param("expect_filtered", false);
  std::vector<geometry_msgs::TwistWithCovarianceStamped> filtered;
  auto s4 = nh.subscribe<geometry_msgs::TwistWithCovarianceStamped>(
      "radar/ego_twist_filtered", 100, [&](const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mx);
        filtered.push_back(*m);
      });
  auto s2 = nh.subscribe<nav_msgs::Odometry>("odometry", 500, [&](const nav_msgs::Odometry::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mx);
    odom.push_back(*m);
  });
  auto s3 = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 50, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mx);
    for (const auto& st : m->status)
      if (st.name.find("Radar ego-motion") != std::string::npos)
        for (const auto& kv : st.values)
          if (kv.key == "inlier ratio") {
            diag_seen = true;
            diag_ratio = std::stod(kv.value);
          }
  });
  auto pts = nh.advertise<sensor_msgs::PointCloud2>("radar/points", 10);
  auto tw = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("vehicle/twist", 50);
  ASSERT_TRUE(waitFor([&] { return pts.getNumSubscribers() > 0 && tw.getNumSubscribers() > 0; }, 20.0));

  const double vx = 2.0, w = 0.3;
  const Time t0 = 1000.0;
  ros::Rate rate(100.0);
  for (int k = 0; k < 200; ++k) {  // 2 s of data: twists at 100 Hz, clouds at 20 Hz
    const Time t = t0 + 0.01 * k;
    VehicleTwist v;
    v.stamp = t;
    v.speed = 3.5;  // a wrong wheel speed: ~use_wheel_speed is false
    v.yaw_rate = w;
    tw.publish(ros_conv::toTwist(v, "base_link", 0.05, 0.005));
    if (k % 5 == 2) pts.publish(ros_conv::toPointCloud2(cycleFor(mounts, vx, w, t - 0.02), "base_link"));
    rate.sleep();
  }
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> l(mx); return ego.size() >= 35 && diag_seen; }, 10.0));
  std::lock_guard<std::mutex> l(mx);
  for (const auto& e : ego) {
    EXPECT_EQ(e.header.frame_id, "base_link");
    EXPECT_NEAR(e.twist.twist.linear.x, vx, 1e-3);
    EXPECT_NEAR(e.twist.twist.linear.y, 0.0, 1e-3);
    EXPECT_NEAR(e.twist.twist.angular.z, w, 1e-3);
    EXPECT_GT(e.twist.covariance[0], 0.0);
    EXPECT_GT(e.twist.covariance[35], 0.0);
  }
  // Stamped at the mean unit time (~stamp: inliers, set by the launch file): cloud stamp + 0.015 s.
  EXPECT_NEAR(std::fmod(ego.front().header.stamp.toSec() - t0, 0.05), 0.015, 1e-4);
  EXPECT_DOUBLE_EQ(diag_ratio, 1.0);
  if (expect_filtered) {
    ASSERT_GE(filtered.size(), 30u);
    for (const auto& f : filtered) {  // a constant, exactly measured twist stays itself
      EXPECT_NEAR(f.twist.twist.linear.x, vx, 1e-3);
      EXPECT_NEAR(f.twist.twist.angular.z, w, 1e-3);
    }
    EXPECT_EQ(filtered.front().header.stamp, ego.front().header.stamp);
    EXPECT_LT(filtered.back().twist.covariance[35], ego.back().twist.covariance[35]);
  } else {
    EXPECT_TRUE(filtered.empty());
  }
  ASSERT_GT(odom.size(), 100u);
  EXPECT_NEAR(odom.back().twist.twist.linear.x, vx, 0.05);  // the radar's speed, not the wheels' 3.5
  EXPECT_NEAR(odom.back().twist.twist.angular.z, w, 0.01);
  for (size_t i = 1; i < odom.size(); ++i) ASSERT_GT(odom[i].header.stamp, odom[i - 1].header.stamp);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ego_motion_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
