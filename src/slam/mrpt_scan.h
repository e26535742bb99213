// UniformScan -> mrpt::obs::CObservation2DRangeScan (internal to src/slam and tests).
#pragma once

#include <mrpt/obs/CObservation2DRangeScan.h>

#include <string>

#include "radar_slam/slam/deskew.h"

namespace radar_slam {
namespace slam {

mrpt::obs::CObservation2DRangeScan::Ptr toMrptScan(const UniformScan& u, const std::string& label = "radar");

}  // namespace slam
}  // namespace radar_slam
