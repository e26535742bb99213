#include "radar_slam/offline/bag_merge.h"

#include <rosbag/view.h>

#include <stdexcept>

namespace radar_slam {

size_t copyWithOdometry(rosbag::Bag& in, rosbag::Bag& out, const std::string& topic,
                        const std::vector<nav_msgs::Odometry>& extra) {
  for (size_t i = 1; i < extra.size(); ++i)
    if (extra[i].header.stamp < extra[i - 1].header.stamp)
      throw std::invalid_argument(topic + ": message " + std::to_string(i) + " is earlier than the one before");
  size_t g = 0, n = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(in)) {
    for (; g < extra.size() && extra[g].header.stamp < m.getTime(); ++g, ++n) out.write(topic, extra[g].header.stamp, extra[g]);
    out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    ++n;
  }
  for (; g < extra.size(); ++g, ++n) out.write(topic, extra[g].header.stamp, extra[g]);
  return n;
}

}  // namespace radar_slam
