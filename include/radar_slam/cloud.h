// The aggregated radar cloud (radar/points) as a ROS-free value type: what the
// aggregator produces and the converters (DDAF, closest) consume. It sits
// below both, so the converters do not depend on the CAN protocol.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/conventions.h"

namespace radar_slam {

// One radar/points point: base_link position, RCS, Doppler range rate, the
// time offset from the cloud stamp to its unit's measurement time and the unit.
struct RadarPoint {
  float x = 0, y = 0, z = 0;  // m, base_link
  float rcs = 0;              // dBsm
  float range_rate = 0;       // m/s, positive receding
  float t = 0;                // s, >= 0, measurement time minus cloud stamp
  uint8_t unit = 0;           // 0 FL, 1 FR, 2 RL, 3 RR
};

struct Cloud {
  Time stamp = 0.0;  // earliest unit measurement time in the cloud
  std::vector<RadarPoint> points;
  std::vector<int> units;          // unit indices that contributed, in arrival order
  std::vector<Time> unit_times;    // their measurement times
  unsigned short_cycles = 0;
};

}  // namespace radar_slam
