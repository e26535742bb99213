// rostest: the ddaf node without ~scan_time takes its publish period from the
// vehicle configuration's aggregation cycle (test/data/tuktuk_10hz.yaml:
// 10 Hz), so scan_time is 0.1 s and, with sweep timing, time_increment 0.1 / 180.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/transform_broadcaster.h>

#include <mutex>

#include "radar_slam/ros/conversions.h"

using namespace radar_slam;

TEST(DdafScanTime, ScanTimeIsTheConfiguredCycle) {
  ros::NodeHandle nh;
  std::mutex mx;
  sensor_msgs::LaserScan last;
  int scans = 0;
  auto sub = nh.subscribe<sensor_msgs::LaserScan>("scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mx);
    last = *m;
    ++scans;
  });
  auto pub = nh.advertise<sensor_msgs::PointCloud2>("radar/points", 10);
  tf2_ros::TransformBroadcaster tf;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> l(mx);
      if (scans >= 2) break;
    }
    const Time now = ros::Time::now().toSec();
    tf.sendTransform(ros_conv::toTransform({0.0, 0.0, 0.0}, now - 1.0, "odom", "base_link"));
    tf.sendTransform(ros_conv::toTransform({0.0, 0.0, 0.0}, now + 0.5, "odom", "base_link"));
    Cloud c;
    c.stamp = now - 0.2;
    for (int i = 0; i < 30; ++i) {
      RadarPoint p;
      p.x = 2.0f + 0.2f * static_cast<float>(i);
      p.y = -3.0f + 0.2f * static_cast<float>(i);
      p.rcs = 5.0f;
      c.points.push_back(p);
    }
    pub.publish(ros_conv::toPointCloud2(c, "base_link"));
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> l(mx);
  ASSERT_GE(scans, 2) << "no scans from ddaf";
  EXPECT_FLOAT_EQ(last.scan_time, 0.1f);
  EXPECT_FLOAT_EQ(last.time_increment, 0.1f / 180.0f);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ddaf_scan_time");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
