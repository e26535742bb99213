// Messages lost between a publisher and a subscriber, counted from the gaps in
// the publisher's sequence numbers (std_msgs/Header.seq): the SLAM node's
// scan-loss count, free of ROS. The numbers are 32-bit and wrap; a number
// at or behind the last one (a restarted publisher starts again lower, or a
// duplicate) is not a loss, and neither is the first one seen.
#pragma once

#include <cstdint>

namespace radar_slam {

class SequenceGap {
 public:
  // The number of messages missing right before `seq`.
  uint64_t observe(uint32_t seq) {
    uint64_t lost = 0;
    if (seen_) {
      const uint32_t ahead = seq - last_;  // modulo 2^32
      if (ahead >= 2 && ahead < 0x80000000u) lost = ahead - 1;
    }
    seen_ = true;
    last_ = seq;
    total_ += lost;
    return lost;
  }
  uint64_t total() const { return total_; }
  void reset() { seen_ = false; }

 private:
  bool seen_ = false;
  uint32_t last_ = 0;
  uint64_t total_ = 0;
};

}  // namespace radar_slam
