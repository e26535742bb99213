// Where the package's own files are at run time: the one resolver for the
// config folder (and the data beside it). Nothing here is baked in at build
// time, so a devel space, an install space (`catkin_make install`) and a moved
// checkout all work.
#pragma once

#include <string>

namespace radar_slam {

// The radar_slam package folder (the one holding package.xml and config/), in
// this order:
//   1. $RADAR_SLAM_PACKAGE_DIR, if set (must hold config/);
//   2. the first entry of $ROS_PACKAGE_PATH that is the package or holds it as
//      radar_slam/ (what `rospack find radar_slam` gives after sourcing a
//      devel or install space's setup.bash);
//   3. beside the running executable: PREFIX/lib/radar_slam/EXE gives
//      PREFIX/share/radar_slam (an install space).
// Throws std::runtime_error naming what was tried.
std::string packageDir();

// packageDir() + "/config".
std::string configDir();

}  // namespace radar_slam
