// A synthetic radar-like garage for the SLAM tests and the bench (ROS-free):
// a 54 x 30 m box with a central row of square
// columns, driven around a rounded-rectangle loop of ~119 m. Scans as the
// DDAF publishes them (base_link, 180 beams over 360°, sweep timing:
// beam i at stamp + i·scan_period/N seen from the pose at that time), range
// noise, azimuth noise, dropouts of beams and of whole sectors, multipath-like
// outliers; odometry with a scale error and a heading random walk.
#pragma once

#include <cstdint>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/scan.h"

namespace radar_slam {
namespace slam {

struct GarageOptions {
  double length = 54.0, width = 30.0;       // m, the walls
  int columns = 7;                          // along y = 0, spaced column_spacing
  double column_spacing = 8.0, column_size = 0.6;  // m
  double path_length = 42.0, path_width = 20.0, corner_radius = 3.0;  // m, the loop's outer extent
  double speed = 2.5;                       // m/s
  double laps = 5;
  double scan_rate = 20.0;                  // Hz
  int beams = 180;
  double max_range = 12.0;                  // m
  double range_sigma = 0.1;                 // m
  double azimuth_sigma = 0.0087;            // rad (0.5 deg)
  double detection_prob = 0.8;              // a beam that hits within range returns
  double sector_dropout_prob = 0.03;        // per scan: a 90 deg sector (one unit) returns nothing
  double outlier_prob = 0.05;               // a returned beam is a ghost (2R) or clutter
  bool sweep_timing = true;                 // false: time_increment 0, all beams at the stamp
  double odom_rate = 100.0;                 // Hz
  double odom_scale_error = 0.02;           // speed scale
  double odom_yaw_walk = 0.0087;            // rad per sqrt(m) (0.5 deg)
  uint32_t seed = 1;
};

struct GarageData {
  std::vector<Scan> scans;                  // frame base_link
  std::vector<StampedPose> odometry;        // base_link in odom, drifting
  std::vector<StampedPose> ground_truth;    // base_link, origin at the start pose
  double valid_fraction = 0.0;              // of all beams
};

GarageData simulateGarage(const GarageOptions& o);

// Distance (m) from a point in the map frame (= base_link at the start, which
// is the ground truth's frame) to the nearest wall or column.
double distanceToStructure(const GarageOptions& o, double map_x, double map_y);

}  // namespace slam
}  // namespace radar_slam
