// Value types of the radar pipeline, free of ROS: decoded detections, unit
// cycles, the aggregated cloud (radar/points) and the vehicle twist.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/can/radar_protocol.h"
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

struct Detection {
  can::DetectionFields fields;  // sensor frame
  bool has_quality = false;
  can::QualityFields quality;
};

struct UnitCycle {
  int unit = 0;              // unit index
  Time status_stamp = 0.0;   // receive time of the status frame
  Time meas_time = 0.0;      // status_stamp - latency
  unsigned announced = 0;    // detections the status frame announced
  unsigned counter = 0;      // measurement cycle counter
  bool short_cycle = false;  // closed before all announced detections arrived
  std::vector<Detection> detections;
};

struct Cloud {
  Time stamp = 0.0;  // earliest unit measurement time in the cloud
  std::vector<RadarPoint> points;
  std::vector<int> units;          // unit indices that contributed, in arrival order
  std::vector<Time> unit_times;    // their measurement times
  unsigned short_cycles = 0;
};

struct VehicleTwist {
  Time stamp = 0.0;
  double speed = 0.0;     // m/s, negative in reverse
  double yaw_rate = 0.0;  // rad/s, counter-clockwise
};

}  // namespace radar_slam
