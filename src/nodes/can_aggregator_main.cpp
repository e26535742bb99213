// can_aggregator: the CAN aggregator as a standalone node.
#include <ros/ros.h>

#include <cstring>
#include <iostream>

#include "radar_slam/ros/aggregator_ros.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::cout << "usage: rosrun radar_slam can_aggregator [_config:=FILE] [_candump_file:=LOG] [_realtime:=true]\n"
                   "  Reads the four corner radars from SocketCAN (or a candump -l log) and publishes\n"
                   "  radar/points (20 Hz, base_link), radar/detections, vehicle/twist, tf_static and\n"
                   "  /diagnostics. See the README's can_aggregator table.\n";
      radar_slam::printParams(std::cout, radar_slam::AggregatorRosOptions::docs());
      std::cout << "vehicle configuration keys (the aggregation: section of ~config; default, unit):\n";
      radar_slam::printKeys(std::cout, "aggregation.", radar_slam::AggregatorOptions::table().docs(false));
      return 0;
    }
  }
  ros::init(argc, argv, "can_aggregator");
  ros::NodeHandle nh, pnh("~");
  try {
    radar_slam::AggregatorRos node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("can_aggregator: %s", e.what());
    return 1;
  }
  return 0;
}
