// PCL point types of the package's clouds, registered with PCL so that
// pcl::fromROSMsg / pcl::toROSMsg (pcl_conversions) read and write them:
//
//   radar_slam::PclRadarPoint  radar/points: float32 x y z rcs range_rate t, uint8 unit
//   radar_slam::PclBeamPoint   ddaf/points:  float32 x y z rcs t
//
// Header-only; a user includes it with PCL and pcl_conversions on the include
// path:
//
//   pcl::PointCloud<radar_slam::PclRadarPoint> cloud;
//   pcl::fromROSMsg(*msg, cloud);
//
// PCL's own layout (x y z padded to 16 bytes, then the extra fields) differs
// from the packed one on the wire; fromROSMsg maps the fields by name.
#pragma once

#define PCL_NO_PRECOMPILE
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <cstdint>

namespace radar_slam {

struct EIGEN_ALIGN16 PclRadarPoint {
  PCL_ADD_POINT4D;       // x y z (m, base_link), and PCL's padding
  float rcs;             // dBsm
  float range_rate;      // m/s, positive receding
  float t;               // s, the unit's measurement time minus header.stamp, >= 0
  std::uint8_t unit;     // 0 FL, 1 FR, 2 RL, 3 RR
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

struct EIGEN_ALIGN16 PclBeamPoint {
  PCL_ADD_POINT4D;  // x y z (m, odom)
  float rcs;        // dBsm, the largest in the beam's bin
  float t;          // s, the beam's time minus header.stamp
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace radar_slam

POINT_CLOUD_REGISTER_POINT_STRUCT(radar_slam::PclRadarPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, rcs, rcs)(float, range_rate, range_rate)(
                                      float, t, t)(std::uint8_t, unit, unit))

POINT_CLOUD_REGISTER_POINT_STRUCT(radar_slam::PclBeamPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, rcs, rcs)(float, t, t))
