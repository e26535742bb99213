// Per-beam deskew (thesis §6.3.5): a Scan whose beam i was measured at
// stamp + i·time_increment, in the scan frame as it was then, is re-expressed
// in the scan frame as it was at `stamp`, using the odometry of base_link in
// odom (translation lerped, yaw slerped between odometry samples), and then
// resampled onto the uniform angular grid of an MRPT range scan.
//
// The result (UniformScan) is ROS- and MRPT-free; src/slam/mrpt_scan.cpp turns
// it into an mrpt::obs::CObservation2DRangeScan. MRPT's grid: beam k lies at
// -aperture/2 + k·aperture/(N-1) in the frame `sensor_pose` (given in
// base_link), counter-clockwise.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/scan.h"

namespace radar_slam {
namespace slam {

struct DeskewOptions {
  // true: move every beam to the pose at the stamp (our conversion).
  // false: the timing-blind conversion of mrpt::ros1bridge::fromROS (beam
  // times ignored, beams re-indexed with its truncation and wrap-around).
  bool deskew = true;
  // Two neighbouring beams are joined into a surface segment (and the grid
  // rays between them are intersected with it) only if their ranges differ by
  // at most max_join_jump (m) + max_join_ratio · the smaller range (a wall
  // seen at a grazing angle changes range fast from beam to beam) ...
  double max_join_jump = 0.3;
  double max_join_ratio = 0.25;
  // ... and lie at most this many grid steps apart after deskew.
  double max_join_steps = 2.5;
};

struct UniformScan {
  Time stamp = 0.0;
  double aperture = 0.0;      // rad, first to last beam
  double range_min = 0.0;     // m
  double range_max = 0.0;     // m
  Pose2D sensor_pose;         // the grid's frame in base_link
  std::vector<float> ranges;  // m
  std::vector<char> valid;
  size_t size() const { return ranges.size(); }
  double angle(size_t k) const {
    return ranges.size() < 2 ? 0.0 : -0.5 * aperture + aperture * double(k) / double(ranges.size() - 1);
  }
};

// Why a scan was not converted. Counted by the pipeline; never guessed around.
enum class DeskewResult {
  kOk,
  kTooFewBeams,          // fewer than 2 beams, or a zero angle_increment
  kOdometryNotYet,       // the newest odometry is older than the last beam time: wait
  kOdometryTooOld,       // the oldest odometry is newer than the first beam time: never
};
const char* toString(DeskewResult r);

// The interval of beam times [first, last] of a scan (time_increment may be negative).
void beamTimeSpan(const Scan& s, Time* first, Time* last);

// odom: base_link in odom over time; scan_in_base: the scan frame in base_link
// (static). With options.deskew false the odometry is not consulted.
DeskewResult convertScan(const Scan& s, const PoseHistory& odom, const Pose2D& scan_in_base,
                         const DeskewOptions& options, UniformScan* out);

// The points of a UniformScan's valid beams in base_link.
std::vector<Point2D> pointsInBase(const UniformScan& u);

}  // namespace slam
}  // namespace radar_slam
