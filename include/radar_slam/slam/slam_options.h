// The key table of the SLAM core's options (slam::SlamOptions: engine,
// deskew, pipeline): the names `radar_slam_offline --set slam.KEY=VALUE` and
// the mrpt_graphslam node's rosparams use, with bounds, units and meanings.
// The defaults are the structs' initialisers. ROS-free.
#pragma once

#include "radar_slam/options_table.h"
#include "radar_slam/slam/slam_pipeline.h"

namespace radar_slam {
namespace slam {

const OptionTable<SlamOptions>& slamOptionsTable();

// The table's bounds, then the checks across options; throws OptionError by name.
void validate(const SlamOptions& o);

}  // namespace slam
}  // namespace radar_slam
