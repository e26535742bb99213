#include "radar_slam/slam/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "radar_slam/tum.h"

namespace radar_slam {
namespace slam {

bool writeTum(const std::string& path, const std::vector<StampedPose>& poses, std::string* error) {
  std::ofstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  for (const StampedPose& p : poses) writeTumLine(f, p.t, p.pose);
  return bool(f);
}

bool writeMap(const GridMap& m, const std::string& pgm_path, const std::string& yaml_path, std::string* error) {
  std::ofstream pgm(pgm_path, std::ios::binary);
  if (!pgm) {
    if (error) *error = pgm_path + ": cannot write";
    return false;
  }
  pgm << "P5\n# radar_slam map\n" << m.width << " " << m.height << "\n255\n";
  for (int row = m.height - 1; row >= 0; --row)
    for (int x = 0; x < m.width; ++x) {
      const int v = m.data[size_t(row) * size_t(m.width) + size_t(x)];
      unsigned char c = 205;
      if (GridMap::occupied(v))
        c = 0;
      else if (v >= 0 && v <= GridMap::kFree)
        c = 254;
      else if (v >= 0)
        c = (unsigned char)(std::lround(255.0 * (100 - v) / 100.0));
      pgm.put(char(c));
    }
  if (!pgm) {
    if (error) *error = pgm_path + ": write failed";
    return false;
  }
  std::ofstream yaml(yaml_path);
  if (!yaml) {
    if (error) *error = yaml_path + ": cannot write";
    return false;
  }
  std::string image = pgm_path.substr(pgm_path.find_last_of('/') + 1);
  yaml << "image: " << image << "\nresolution: " << m.resolution << "\norigin: [" << m.origin_x << ", " << m.origin_y
       << ", 0.0]\nnegate: 0\noccupied_thresh: " << GridMap::kOccupied / 100.0 << "\nfree_thresh: 0.196\n";
  return bool(yaml);
}

}  // namespace slam
}  // namespace radar_slam
