// Files the SLAM writes (ROS-free): trajectories in TUM format
// (`t x y z qx qy qz qw`, one pose a line) and occupancy maps in map_server
// format (PGM + YAML). Each writer returns false with `error` naming the file.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/slam/slam_engine.h"

namespace radar_slam {
namespace slam {

bool writeTum(const std::string& path, const std::vector<StampedPose>& poses, std::string* error);

// map_server format: P5 PGM (254 free, 0 occupied, 205 unknown; row 0 is the
// top of the map) and YAML with image, resolution, origin, negate,
// occupied_thresh 0.65, free_thresh 0.196.
bool writeMap(const GridMap& map, const std::string& pgm_path, const std::string& yaml_path, std::string* error);

}  // namespace slam
}  // namespace radar_slam
