// radar_landmarks: ddaf/points -> radar/landmarks (MarkerArray) and radar/landmark_array as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/landmarks_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout << "usage: rosrun radar_slam radar_landmarks [_min_mean_rcs:=12] ...\n"
                   "  Clusters the DDAF points of ddaf/points (over a window of scans, in x, y and RCS)\n"
                   "  into corner-reflector landmarks and publishes them in the points' frame on\n"
                   "  radar/landmarks (visualization_msgs/MarkerArray) and radar/landmark_array\n"
                   "  (radar_slam/RadarLandmarkArray: positions with covariance). See the README's table.\n";
      radar_slam::printParams(std::cout, radar_slam::LandmarksRosOptions::docs());
      return 0;
    }
  }
  ros::init(argc, argv, "radar_landmarks");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::LandmarksRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("radar_landmarks: %s", e.what());
    return 1;
  }
  return 0;
}
