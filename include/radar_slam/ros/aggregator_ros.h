// ROS glue of the CAN aggregator: reads a FrameSource (SocketCAN or a
// candump file) in a thread, feeds the core Aggregator and publishes
// radar/points, radar/detections, vehicle/twist, the static radar tf and
// /diagnostics. Used unchanged by the node and the nodelet.
#pragma once

#include "radar_slam/vehicle_noise.h"
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "radar_slam/param_doc.h"
#include <tf2_ros/static_transform_broadcaster.h>

#include <atomic>
#include <memory>
#include <map>
#include <mutex>
#include <thread>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/aggregator/runner.h"
#include "radar_slam/can/source.h"

namespace radar_slam {

struct AggregatorRosOptions {
  std::string config;            // ~config: vehicle YAML (default: the package's config/tuktuk.yaml)
  std::string candump_file;      // ~candump_file: replay this log instead of live CAN
  bool realtime = true;          // ~realtime: pace the replay by the log timestamps
  double replay_rate = 1.0;      // ~replay_rate: replay speed factor
  bool restamp = true;           // ~restamp: shift log times so the first frame is "now"
  bool fd_frames = true;         // ~fd_frames: enable CAN FD on live sockets
  double reconnect_min = 0.1;    // ~reconnect_min: s, first retry after an interface went down
  double reconnect_max = 5.0;    // ~reconnect_max: s, the back-off ceiling
  bool publish_static_tf = true; // ~publish_static_tf: base_link -> radar_* transforms
  double speed_sigma = kDefaultSpeedSigma;       // ~speed_sigma: m/s, twist covariance
  double yaw_rate_sigma = kDefaultYawRateSigma;  // ~yaw_rate_sigma: rad/s, twist covariance
  bool shutdown_at_end = false;  // ~shutdown_at_end: ros::shutdown() when the log ends
  bool loop = false;             // ~loop: start the log again at its end (stamps keep increasing)

  // The node's keys (src/ros/aggregator_ros.cpp); the aggregation timing is
  // the configuration's `aggregation:` section (AggregatorOptions::table()).
  static const OptionTable<AggregatorRosOptions>& table();
  static AggregatorRosOptions fromParams(const ros::NodeHandle& pnh);  // throws OptionError by name
  static std::vector<ParamDoc> docs();  // for --help and the README check (the table and ~interfaces)
};

// The node's frame source from its options: the candump log, or SocketCAN on
// ~interfaces (default: the configuration's).
// ~interfaces: a YAML list of names or one string ("can0,can1", "[can0 can1]",
// as a command line's _interfaces:=... gives it); throws naming the parameter.
std::vector<std::string> interfaceList(XmlRpc::XmlRpcValue& v);
std::unique_ptr<can::FrameSource> makeFrameSource(const AggregatorRosOptions& o, const VehicleConfig& config,
                                                 const ros::NodeHandle& pnh);

class AggregatorRos {
 public:
  // Throws std::runtime_error (one line naming the file/field) on bad config.
  // The frames come from ~candump_file or the configuration's interfaces
  // (makeFrameSource), or from `source` when one is given (tests, adapters).
  AggregatorRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  AggregatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, std::unique_ptr<can::FrameSource> source);
  ~AggregatorRos();

 private:
  void run();
  void publish(Aggregator::Output& out);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);
  void diagnoseUnit(size_t i, diagnostic_updater::DiagnosticStatusWrapper& s);
  ros::Time stampOf(Time t) const;

  ros::NodeHandle nh_, pnh_;
  AggregatorRosOptions options_;
  VehicleConfig config_;
  std::unique_ptr<can::RadarProtocol> protocol_;
  std::unique_ptr<Aggregator> aggregator_;
  std::unique_ptr<can::FrameSource> source_;
  std::unique_ptr<AggregatorRunner> runner_;  // the read loop's policy
  ros::Publisher points_pub_, detections_pub_, twist_pub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;

  std::mutex mutex_;  // guards aggregator_ stats for diagnostics
  uint64_t clouds_published_ = 0;  // on radar/points (a cloud made with no subscriber is not)
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> ended_{false};
  std::string last_reject_;
  // The source's description and counters, copied by the reading thread
  // under mutex_ (the source itself is read without the lock).
  std::string source_text_;
  std::map<std::string, uint64_t> source_counters_;
  double source_copied_wall_ = -1.0;
  void copySourceState(double wall_now);
  // Per-unit rate windows (each unit its own, so one unit's update cannot
  // shorten another's window) and the aggregator's rejection window.
  std::vector<uint64_t> last_cycles_;
  std::vector<ros::WallTime> last_unit_diag_;
  std::vector<double> unit_rate_;
  std::vector<uint64_t> last_object_frames_;
  std::vector<bool> object_mode_recent_;
  ros::WallTime last_diag_;
  uint64_t last_errors_ = 0, last_source_errors_ = 0;
  uint64_t window_errors_ = 0, window_source_errors_ = 0;
  double window_s_ = 0.0;
};

}  // namespace radar_slam
