// radar_ego_motion: radar/points -> radar/ego_twist (Doppler ego-motion) as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/ego_motion_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout << "usage: rosrun radar_slam radar_ego_motion [_config:=FILE] [_inlier_threshold:=0.25] ...\n"
                   "  Estimates the vehicle's forward and lateral velocity and yaw rate from the Doppler\n"
                   "  range rates of one radar/points cycle of all units (least squares in RANSAC, with\n"
                   "  the units' lever arms) and publishes radar/ego_twist\n"
                   "  (geometry_msgs/TwistWithCovarianceStamped, base_link). See the README's table.\n";
      radar_slam::printParams(std::cout, radar_slam::EgoMotionRosOptions::docs());
      return 0;
    }
  }
  ros::init(argc, argv, "radar_ego_motion");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::EgoMotionRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("radar_ego_motion: %s", e.what());
    return 1;
  }
  return 0;
}
