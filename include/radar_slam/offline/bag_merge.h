// A bag copied in time order with more messages interleaved: simulate_garage
// adds /ground_truth/odom to candump_to_bag's output this way, so that a
// time-ordered reader (rosbag play, the offline tools) reads every chunk once.
#pragma once

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>

#include <string>
#include <vector>

namespace radar_slam {

// Copies every message of `in` (open for reading) to `out` (open for writing)
// in `in`'s time order, with connection headers kept, and writes `extra` on
// `topic`, each at its header.stamp: after the messages of `in` stamped at or
// before it and before those stamped after it. Returns the messages written.
// Throws std::invalid_argument when `extra` is not in time order.
size_t copyWithOdometry(rosbag::Bag& in, rosbag::Bag& out, const std::string& topic,
                        const std::vector<nav_msgs::Odometry>& extra);

}  // namespace radar_slam
