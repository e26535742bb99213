// radar_slam_offline's engine: a recorded bag through the converter stage
// (DDAF or closest, the same core the nodelet runs) and on to the SLAM
// stage, as fast as the CPU allows. Odometry comes from the bag's `odometry`
// topic (or its /tf odom -> base_link when that topic is missing), read and
// checked by bag_odometry.h.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "radar_slam/ddaf/scan_converter.h"
#include "radar_slam/ego/doppler_filter.h"
#include "radar_slam/ghost/behind_surface_filter.h"
#include "radar_slam/geometry.h"

namespace radar_slam {

// A consumer of the converter's scans (the SLAM stage implements it).
class ScanSink {
 public:
  virtual ~ScanSink() = default;
  virtual void onScan(const Scan& scan, const PoseLookup& odom) = 0;
  // The scans' frame in base_link, before the first scan (LaserScan bags;
  // the converters' scans are in base_link). A sink that cannot place them refuses.
  // The odometry messages' yaw variance (pose.covariance yaw-yaw, rad^2) at
  // their stamps, when they carry one; before the first scan.
  virtual void setOdometryYawVariance(const std::vector<std::pair<Time, double>>& yaw_variance) {}
  virtual void setScanInBase(const Pose2D& scan_in_base) {
    if (scan_in_base.x != 0.0 || scan_in_base.y != 0.0 || scan_in_base.yaw != 0.0)
      throw std::runtime_error("this stage takes scans in base_link only");
  }
  // End of input: write results into `out_dir`; add figures to `summary` (JSON members).
  virtual void finish(const std::string& out_dir, std::map<std::string, std::string>& summary) = 0;
};

struct OfflineOptions {
  std::string bag;                 // --bag
  std::string out_dir;             // --out
  std::string config;              // --config (vehicle YAML; frames)
  ConverterOptions converter;      // --converter, --set ddaf.KEY=VALUE
  bool scan_time_set = false;      // --set ddaf.scan_time given; else 1 / the config's aggregation.rate
  std::string scans_bag;           // --scans-bag: write scan, ddaf/points, radar/points, tf
  std::string labels;              // --labels: the simulator's labels CSV, for ghost survival
  DopplerFilterOptions doppler;    // --set doppler.KEY=VALUE: ghost rejection before both converters
  BehindSurfaceOptions ghost;      // --set ghost.KEY=VALUE: behind-a-surface rejection (after doppler), map from DDAF
  std::string points_topic = "radar/points";
  std::string odom_topic = "odometry";
  std::string scan_topic = "scan";  // a LaserScan bag (no points_topic): scan_bag_source.h
  std::function<void(double)> progress;  // fraction of the bag's time span processed
};

struct OfflineReport {
  std::string input = "radar";  // or "laser_scan": a bag of LaserScans, no converter stage
  uint64_t beams_valid = 0;      // laser_scan: valid beams of the input scans
  uint64_t clouds = 0, raw_detections = 0, scans = 0;
  uint64_t beams_ddaf = 0, beams_closest = 0;  // valid beams of both converters (the thesis counts)
  uint64_t dropped_no_odom = 0, non_finite = 0, resets = 0;
  uint64_t below_min_rcs = 0;  // detections weaker than ddaf.min_rcs, not binned (the primary converter's)
  uint64_t t_out_of_range = 0;       // points with t outside [0, kMaxPointTime]
  uint64_t odometry_non_finite = 0;  // odometry poses with NaN/Inf, refused
  uint64_t odometry_refused = 0;     // other odometry poses refused (not a unit quaternion, child frame, time back)
  uint64_t odometry_duplicates = 0;  // odometry poses at an already-read stamp, ignored
  std::string odometry_source;       // the odometry topic read, or "/tf" (odom -> base_link) when it had none
  uint64_t bad_clouds = 0;           // clouds refused whole ...
  std::map<std::string, uint64_t> dropped_clouds;  // ... by reason (bad_layout, missing_field, ...)
  std::vector<std::string> warnings;  // the first of each kind, one line each
  double data_time = 0.0, wall_time = 0.0;
  // Ghost survival (with --labels): labelled ghosts, and how many reach the scans per converter.
  bool have_labels = false;
  uint64_t labelled = 0, unmatched = 0;
  std::map<std::string, uint64_t> by_class, survived_ddaf, survived_closest;
  DopplerFilterStats doppler;                      // with doppler.enabled
  std::map<std::string, uint64_t> doppler_dropped;  // with labels: dropped detections per class
  BehindSurfaceStats ghost;                        // with ghost.enabled
  std::map<std::string, uint64_t> ghost_dropped;   // with labels: dropped detections per class
};

// Throws std::runtime_error with a one-line reason (unreadable bag, missing topics, bad options).
OfflineReport runOffline(const OfflineOptions& o, ScanSink* sink);

// Applies `--set ddaf.KEY=VALUE` to converter options; throws naming the key.
void applyConverterSetting(ConverterOptions& c, const std::string& key, const std::string& value);
// Applies `--set doppler.KEY=VALUE` (enabled, max_residual, inlier_threshold); throws naming the key.
void applyDopplerSetting(DopplerFilterOptions& d, const std::string& key, const std::string& value);

// Applies `--set ghost.KEY=VALUE` (BehindSurfaceOptions::table()); throws naming the key.
void applyGhostSetting(BehindSurfaceOptions& g, const std::string& key, const std::string& value);

// Writes summary.json from the report plus the sink's members.
void writeSummary(const std::string& path, const OfflineOptions& o, const OfflineReport& r,
                  const std::map<std::string, std::string>& extra);

}  // namespace radar_slam
