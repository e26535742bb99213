// radar_slam_offline's SLAM stage: the scans of the converter stage go
// through the same SlamPipeline the mrpt_graphslam node runs (waiting for
// odometry, per-beam deskew, the patched engine), fed in time order.
#pragma once

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "radar_slam/offline/run_offline.h"
#include "radar_slam/slam/slam_pipeline.h"

namespace radar_slam {

class SlamSink : public ScanSink {
 public:
  // Throws slam::SlamConfigError (unreadable .ini, unknown decider).
  // When time goes backwards the engine restarts; what it had built is then
  // written to out_dir/segment_N.{trajectory.tum,graph,map.pgm,map.yaml}
  // (N = 0, 1, ...) and reported, the last segment's to the usual names.
  SlamSink(const slam::SlamOptions& options, const std::string& out_dir);

  void onScan(const Scan& scan, const PoseLookup& odom) override;
  void setScanInBase(const Pose2D& scan_in_base) override { scan_in_base_ = scan_in_base; }
  void setOdometryYawVariance(const std::vector<std::pair<Time, double>>& v) override { yaw_var_ = v; }
  // Writes trajectory.tum (base_link in map at every scan), map.pgm/.yaml and
  // graph.graph into out_dir; adds the SLAM figures to the summary.
  void finish(const std::string& out_dir, std::map<std::string, std::string>& summary) override;
  // Also write every decision of the deciders, one line each, to this file.
  void setDecisionLog(const std::string& path);
  // "Say why", for the console: per decider, candidates tried / accepted /
  // rejected by gate, and the odometry noise in use (after finish()).
  std::string decisionSummary() const;

 private:
  void saveSegment(slam::SlamEngine& e, const std::string& why);

  std::unique_ptr<slam::SlamPipeline> pipeline_;
  std::string out_dir_;
  std::vector<std::string> segments_;  // JSON objects, one per earlier segment
  size_t odom_fed_ = 0;  // poses of the offline odometry history fed so far
  Pose2D scan_in_base_;  // the scans' frame in base_link
  std::vector<std::pair<Time, double>> yaw_var_;  // the odometry messages' yaw variance
  size_t var_fed_ = 0;
  std::unique_ptr<std::ofstream> decision_log_;
  void flushDecisions();
};

// Applies `--set slam.KEY=VALUE`; throws std::invalid_argument naming the key.
void applySlamSetting(slam::SlamOptions& s, const std::string& key, const std::string& value);

}  // namespace radar_slam
