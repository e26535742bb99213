// Value types of the CAN side of the radar pipeline, free of ROS: decoded
// detections, unit cycles and the vehicle twist. The aggregated cloud
// (radar/points) is in radar_slam/cloud.h, below this and the converters.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/cloud.h"
#include "radar_slam/conventions.h"

namespace radar_slam {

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

struct VehicleTwist {
  Time stamp = 0.0;
  double speed = 0.0;     // m/s, negative in reverse
  double yaw_rate = 0.0;  // rad/s, counter-clockwise
};

}  // namespace radar_slam
