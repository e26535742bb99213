// A planar range scan with the meaning of sensor_msgs/LaserScan (REP-117:
// +Inf = no return in the sector, NaN = invalid): beam i lies at
// angle_min + i * angle_increment and was measured at
// stamp + i * time_increment, expressed in the scan frame as it was then.
#pragma once

#include <cstddef>
#include <vector>

#include "radar_slam/conventions.h"

namespace radar_slam {

struct Scan {
  Time stamp = 0.0;
  double angle_min = 0.0;        // rad
  double angle_max = 0.0;        // rad, angle of the last beam
  double angle_increment = 0.0;  // rad
  double time_increment = 0.0;   // s between beams
  double scan_time = 0.0;        // s between scans
  double range_min = 0.0;        // m
  double range_max = 0.0;        // m
  std::vector<float> ranges;       // m
  std::vector<float> intensities;  // here: dBsm (maximum RCS of the beam's detections)

  size_t size() const { return ranges.size(); }
  double angle(size_t i) const { return angle_min + static_cast<double>(i) * angle_increment; }
  Time beamTime(size_t i) const { return stamp + static_cast<double>(i) * time_increment; }
};

}  // namespace radar_slam
