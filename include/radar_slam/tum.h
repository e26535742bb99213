// The one TUM trajectory line writer (`t x y z qx qy qz qw`, Sturm et al.
// 2012), for every file the package writes in that format: the SLAM
// trajectory, the odometry, the simulator's ground truth. Planar poses: z 0,
// the rotation about z as a quaternion. Time with microsecond digits, exact
// for microsecond stamps. ROS-free.
#pragma once

#include <ostream>

#include "radar_slam/geometry.h"

namespace radar_slam {

void writeTumLine(std::ostream& out, Time t, const Pose2D& p);

}  // namespace radar_slam
