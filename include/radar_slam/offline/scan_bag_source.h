// radar_slam_offline's second input: a bag that already holds the scans
// (sensor_msgs/LaserScan on `scan`, from any 2-D scanner or another radar
// converter) and odometry (nav_msgs/Odometry on `odometry`, or /tf
// odom -> base_link). The converter stage is skipped; every scan goes to the
// sink with the range limits and field of view its message carries, placed by
// the bag's tf base_link -> scan frame. A bad bag is refused with one line
// naming the topic, the message and the field.
#pragma once

#include <rosbag/bag.h>

#include "radar_slam/config.h"
#include "radar_slam/offline/run_offline.h"

namespace radar_slam {

// True when the bag has LaserScan messages on o.scan_topic and none on
// o.points_topic.
bool isScanBag(const rosbag::Bag& bag, const OfflineOptions& o);

// Throws std::runtime_error with a one-line reason.
OfflineReport runScanBag(const OfflineOptions& o, const VehicleConfig& vc, const rosbag::Bag& bag, ScanSink* sink);

// A LaserScan's fields checked as the SLAM needs them: "" or the reason,
// naming the field (e.g. "angle_increment is 0").
std::string checkLaserScan(const Scan& s, size_t intensities);

}  // namespace radar_slam
