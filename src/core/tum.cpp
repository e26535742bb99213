#include "radar_slam/tum.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace radar_slam {

void writeTumLine(std::ostream& out, Time t, const Pose2D& p) {
  const long long us = std::llround(t * 1e6);
  const long long sec = us / 1000000, frac = std::llabs(us % 1000000);
  char line[192];
  const int n = std::snprintf(line, sizeof line, "%s%lld.%06lld %.6f %.6f 0 0 0 %.9f %.9f\n",
                              (us < 0 && sec == 0) ? "-" : "", sec, frac, p.x, p.y, std::sin(0.5 * p.yaw),
                              std::cos(0.5 * p.yaw));
  out.write(line, n);
}

}  // namespace radar_slam
