// The odometry of a recorded bag, read one way for both offline inputs (a
// radar bag, run_offline.cpp; a LaserScan bag, scan_bag_source.cpp): the
// nav_msgs/Odometry topic, else /tf odom -> base_link (a node would wait for
// it on tf; offline it is all there).
//
// Every pose is checked the same way: a finite stamp, position and
// orientation (nan_or_inf); a unit quaternion within 1 % (not_unit);
// the topic's child_frame_id, when set, base_link (child_frame); a stamp not
// before the previous one (time_back). A pose that fails is refused:
//   BadOdometry::kRefuseBag  the read stops, one line naming the bag, the
//                            topic, the message number and the field;
//   BadOdometry::kSkip       the pose is left out, counted by reason, and
//                            the first refusal named in `warnings`.
// A repeated stamp is a duplicate and counted, not refused. Accepted poses go
// to `tum` (TUM lines) as they are read.
#pragma once

#include <rosbag/bag.h>

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "radar_slam/geometry.h"

namespace radar_slam {

enum class BadOdometry { kRefuseBag, kSkip };

struct BagOdometry {
  PoseHistory poses{1e12};
  std::vector<std::pair<Time, double>> yaw_variance;  // the messages' yaw-yaw covariance (rad^2), when > 0
  std::string source;                                 // the topic read, or "/tf"
  std::map<std::string, uint64_t> refused;            // by reason: nan_or_inf, not_unit, child_frame, time_back
  uint64_t duplicates = 0;                            // poses at an already-read stamp, ignored
  std::vector<std::string> warnings;                  // kSkip: the first refusal, named
  uint64_t refusedTotal() const {
    uint64_t n = 0;
    for (const auto& r : refused) n += r.second;
    return n;
  }
};

// Throws std::runtime_error with one line naming `bag_name`: the topic is
// not nav_msgs/Odometry; there is no odometry at all; with kRefuseBag, the
// first bad pose.
BagOdometry readBagOdometry(const rosbag::Bag& bag, const std::string& bag_name, const std::string& topic,
                            const std::string& odom_frame, const std::string& base_frame, BadOdometry policy,
                            std::ostream& tum);

}  // namespace radar_slam
