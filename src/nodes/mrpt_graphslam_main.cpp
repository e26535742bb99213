// mrpt_graphslam: the patched MRPT graph SLAM as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/slam_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout
          << "usage: rosrun radar_slam mrpt_graphslam [input/laser_scan:=scan] [input/odom:=odometry] [_param:=value ...]\n"
             "  MRPT graph SLAM (2D, headless) with per-beam deskew of every scan.\n"
             "  in:  input/laser_scan (sensor_msgs/LaserScan), input/odom (nav_msgs/Odometry) or tf odom->base_link\n"
             "  out: map (nav_msgs/OccupancyGrid, latched), robot_trajectory (nav_msgs/Path), tf map->odom,\n"
             "       ~save (std_srvs/Trigger), /diagnostics\n";
      radar_slam::printParams(std::cout, radar_slam::SlamRosOptions::docs());
      return 0;
    }
  }
  ros::init(argc, argv, "mrpt_graphslam");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::SlamRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("mrpt_graphslam: %s", e.what());
    return 1;
  }
  return 0;
}
