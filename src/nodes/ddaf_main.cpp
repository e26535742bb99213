// ddaf: radar/points -> scan (DDAF or closest) as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/ddaf_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout << "usage: rosrun radar_slam ddaf [_converter:=ddaf|closest] [_scan_timing:=sweep|instant] ...\n"
                   "  Converts radar/points (20 Hz, base_link, per-point t) into scan (sensor_msgs/LaserScan\n"
                   "  with a truthful time_increment) and ddaf/points (each beam's point in odom).\n"
                   "  Needs tf odom->base_link. See the README's ddaf table.\n";
      radar_slam::printParams(std::cout, radar_slam::DdafRosOptions::docs());
      return 0;
    }
  }
  ros::init(argc, argv, "ddaf");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::DdafRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("ddaf: %s", e.what());
    return 1;
  }
  return 0;
}
