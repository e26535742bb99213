// Conversions between the ROS-free core types and ROS messages, in one place.
// Every conversion that goes both ways has a round-trip test
// (test/ros/test_conversions.cpp).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>

#include <string>
#include <vector>

#include "radar_slam/RadarDetectionArray.h"
#include "radar_slam/aggregator/types.h"
#include "radar_slam/config.h"
#include "radar_slam/ddaf/scan_converter.h"
#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/geometry.h"
#include "radar_slam/scan.h"
#include "radar_slam/slam/slam_engine.h"  // GridMap (a plain struct; MRPT stays behind the engine's pimpl)

namespace radar_slam {
namespace ros_conv {

inline ros::Time toRos(Time t) {
  ros::Time r;
  r.fromSec(t);
  return r;
}
inline Time fromRos(const ros::Time& t) { return t.toSec(); }

// radar/points: float32 x y z rcs range_rate t, uint8 unit (README, can_aggregator's topics).
sensor_msgs::PointCloud2 toPointCloud2(const Cloud& c, const std::string& frame_id);

struct CloudReadStats {
  bool has_t = true;        // false: the cloud had no `t` field (all points taken as instantaneous)
  bool has_rcs = true;
  bool has_unit = true;
  size_t non_finite = 0;    // points dropped for NaN / Inf coordinates
  size_t t_out_of_range = 0;  // points dropped for t < 0 or t > max_t
  // Why the whole cloud was refused (fromPointCloud2 returned false), a
  // counter name: missing_field, big_endian, bad_layout.
  std::string reject_reason;
};
// Points may be at most this long after the cloud's stamp (a cloud spans
// one aggregation window: ~72 ms with ARS408 units).
constexpr double kMaxPointTime = 1.0;
// Reads any PointCloud2 with float32 x y (z, rcs, range_rate, t optional,
// unit uint8 optional). Returns false, with `error` naming the field or the
// layout fault and stats.reject_reason set, when x or y is missing or not
// FLOAT32, or when a field, point or row lies outside the data (offsets,
// point_step, row_step, width, height are checked before any read).
bool fromPointCloud2(const sensor_msgs::PointCloud2& msg, Cloud& out, CloudReadStats& stats, std::string* error,
                     double max_t = kMaxPointTime);

// ddaf/points: float32 x y z rcs t (t = offset of the beam time from the stamp).
sensor_msgs::PointCloud2 beamPointsToPointCloud2(const std::vector<BeamPoint>& pts, Time stamp,
                                                 const std::string& frame_id);

radar_slam::RadarDetectionArray toDetectionArray(const UnitCycle& c, const UnitConfig& unit);

geometry_msgs::TwistWithCovarianceStamped toTwist(const VehicleTwist& t, const std::string& frame_id,
                                                  double speed_sigma, double yaw_rate_sigma);

nav_msgs::Odometry toOdometry(const EkfState& s, const std::string& odom_frame, const std::string& base_frame);
geometry_msgs::TransformStamped toTransform(const Pose2D& p, Time t, const std::string& parent,
                                            const std::string& child, double z = 0.0);
Pose2D fromTransform(const geometry_msgs::Transform& t);
// A message pose (nav_msgs/Odometry's pose.pose) as x, y and the yaw of its orientation.
Pose2D fromPose(const geometry_msgs::Pose& p);
double yawOf(const geometry_msgs::Quaternion& q);
// The rotation by `yaw` about z (the one yaw-to-quaternion of the package).
geometry_msgs::Quaternion toQuaternion(double yaw);

// The SLAM map as nav_msgs/OccupancyGrid (map_server's layout: row-major from
// the lower-left cell, origin the lower-left corner, -1 unknown, 0..100
// occupied) and back; the grid's resolution is stored as float32, so it comes
// back rounded to float.
nav_msgs::OccupancyGrid toOccupancyGrid(const slam::GridMap& g, const std::string& frame_id, const ros::Time& stamp);
// False, with the reason, when the data does not fit width x height or the
// origin is rotated (the grid has no rotation).
bool fromOccupancyGrid(const nav_msgs::OccupancyGrid& m, slam::GridMap& out, std::string* error);
// Poses as nav_msgs/Path (robot_trajectory): each pose stamped with its own time.
nav_msgs::Path toPath(const std::vector<StampedPose>& poses, const std::string& frame_id, const ros::Time& stamp);

// Static base_link -> radar_* transforms of the configuration.
std::vector<geometry_msgs::TransformStamped> radarStaticTransforms(const VehicleConfig& c, Time stamp);

sensor_msgs::LaserScan toLaserScan(const Scan& s, const std::string& frame_id);
// False, with the reason, for a LaserScan whose angles, times or ranges
// cannot describe a scan (non-finite, zero increment, ranges and angles
// disagreeing by more than a beam, intensities of another length).
bool checkLaserScan(const sensor_msgs::LaserScan& m, std::string* error);
Scan fromLaserScan(const sensor_msgs::LaserScan& m);

}  // namespace ros_conv
}  // namespace radar_slam
