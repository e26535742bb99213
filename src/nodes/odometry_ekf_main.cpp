// odometry_ekf: the dead-reckoning EKF as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/ekf_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout << "usage: rosrun radar_slam odometry_ekf [_publish_tf:=true] [_accel_sigma:=1.0] ...\n"
                   "  Fuses vehicle/twist into odometry (nav_msgs/Odometry with covariance) and tf\n"
                   "  odom->base_link. See the README's odometry_ekf table.\n";
      radar_slam::printParams(std::cout, radar_slam::EkfRosOptions::docs());
      return 0;
    }
  }
  ros::init(argc, argv, "odometry_ekf");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::EkfRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("odometry_ekf: %s", e.what());
    return 1;
  }
  return 0;
}
