#include "mrpt_scan.h"

#include <mrpt/core/Clock.h>
#include <mrpt/poses/CPose3D.h>

namespace radar_slam {
namespace slam {

mrpt::obs::CObservation2DRangeScan::Ptr toMrptScan(const UniformScan& u, const std::string& label) {
  auto o = mrpt::obs::CObservation2DRangeScan::Create();
  o->timestamp = mrpt::Clock::fromDouble(u.stamp);
  o->sensorLabel = label;
  o->aperture = float(u.aperture);
  o->rightToLeft = true;
  o->maxRange = float(u.range_max);
  o->sensorPose = mrpt::poses::CPose3D(u.sensor_pose.x, u.sensor_pose.y, 0.0, u.sensor_pose.yaw, 0.0, 0.0);
  o->resizeScan(u.size());
  for (size_t k = 0; k < u.size(); ++k) {
    o->setScanRange(k, u.ranges[k]);
    o->setScanRangeValidity(k, u.valid[k] != 0);
  }
  return o;
}

}  // namespace slam
}  // namespace radar_slam
