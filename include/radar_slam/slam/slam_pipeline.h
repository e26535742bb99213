// The SLAM front end shared by the node and the offline tools (ROS-free):
// odometry history, scans waiting for odometry to cover their beam times,
// the deskew conversion, the engine, and what was dropped and why.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "radar_slam/geometry.h"
#include "radar_slam/scan.h"
#include "radar_slam/slam/deskew.h"
#include "radar_slam/slam/slam_engine.h"

namespace radar_slam {
namespace slam {

struct PipelineOptions {
  double odom_wait_tolerance = 0.5;  // s a scan may wait for odometry to cover its last beam
  double odom_keep = 30.0;           // s of odometry history kept
  size_t max_pending = 200;          // scans waiting at most (older ones are dropped)
};

// Every option of the SLAM core, read in one place (ros/slam_ros.cpp
// readOptions for the node; the tools build it from their command line).
struct SlamOptions {
  DeskewOptions deskew;
  EngineOptions engine;
  PipelineOptions pipeline;
};

struct PipelineCounters {
  size_t scans_in = 0;
  size_t scans_used = 0;
  size_t odometry_in = 0;
  size_t resets = 0;
  std::map<std::string, size_t> dropped;  // reason -> scans
};

// Every numeric option against its bounds (NaN and Inf refused): throws
// SlamConfigError "NAME: must be in [lo, hi] UNIT, got V" naming the option.
// The pipeline's constructor calls it (node and offline tools alike).
void validateSlamOptions(const SlamOptions& o);

class SlamPipeline {
 public:
  explicit SlamPipeline(const SlamOptions& options);  // throws SlamConfigError
  ~SlamPipeline();

  // Both return true when time went backwards, after resetting the engine.
  // yaw_variance: the odometry's pose.covariance yaw-yaw (rad^2) when it
  // carries one (< 0: none); its growth between scans bounds CRadarNRD's
  // odometry edges from below (odom_use_message_covariance).
  bool addOdometry(Time t, const Pose2D& base_in_odom, double yaw_variance = -1.0);
  bool addScan(const Scan& scan, const Pose2D& scan_in_base, Time now);
  // Converts and feeds every waiting scan that odometry now covers; drops
  // those that waited longer than odom_wait_tolerance (never a guessed pose).
  // Returns the number of scans fed to the engine.
  size_t process(Time now);
  // Drops what still waits and runs the final optimisation.
  void finish();
  // Drops the engine, odometry and waiting scans; `why` is kept for the log.
  void reset(const std::string& why);
  void drop(const std::string& reason, size_t n = 1) { counters_.dropped[reason] += n; }
  // Called by reset() with the engine about to be dropped (and why), so that
  // what it had built can be kept.
  void setResetHook(std::function<void(SlamEngine&, const std::string&)> hook) { reset_hook_ = std::move(hook); }

  SlamEngine& engine() { return *engine_; }
  const SlamEngine& engine() const { return *engine_; }
  const PipelineCounters& counters() const { return counters_; }
  const PoseHistory& odometry() const { return odom_; }
  const std::string& lastReset() const { return last_reset_; }
  const SlamOptions& options() const { return options_; }
  // The last scan fed to the engine, as converted.

 private:
  struct Pending {
    Scan scan;
    Pose2D scan_in_base;
    Time arrival;
  };
  SlamOptions options_;
  std::unique_ptr<SlamEngine> engine_;
  PoseHistory odom_;
  PoseHistory yaw_var_;  // x = the odometry's yaw variance over time (when it carries one)
  std::deque<Pending> pending_;
  PipelineCounters counters_;
  Time last_scan_stamp_ = -1e300;
  std::string last_reset_;
  std::function<void(SlamEngine&, const std::string&)> reset_hook_;
};

}  // namespace slam
}  // namespace radar_slam
