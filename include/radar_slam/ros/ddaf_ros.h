// ROS glue of the radar-to-LaserScan converter (DDAF or closest):
// radar/points in; scan (LaserScan, base_link, truthful time_increment) and
// ddaf/points (the point each beam stands for, in odom) out. Clouds wait for
// tf odom -> base_link up to the newest detection time (a message filter on
// the cloud's whole time span, with a tolerance); dynamic_reconfigure for the
// thesis hyperparameters; /diagnostics. Used by the node and the nodelet.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>

#include "radar_slam/param_doc.h"
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <deque>
#include <memory>
#include <mutex>

#include <boost/thread/recursive_mutex.hpp>

#include "radar_slam/DdafConfig.h"
#include "radar_slam/ddaf/cloud_queue.h"
#include "radar_slam/ddaf/scan_converter.h"
#include "radar_slam/ego/doppler_filter.h"
#include "radar_slam/sequence_gap.h"

namespace radar_slam {

struct DdafRosOptions {
  ConverterOptions converter;           // ~converter, ~buffer_size, ~angular_resolution, ~bin_length,
                                        // ~max_range, ~min_range, ~lnib, ~scan_timing, ~scan_time
  std::string odom_frame = "odom";      // ~odom_frame
  std::string base_frame = "base_link"; // ~base_frame: the scan frame
  double tf_tolerance = 0.3;            // ~tf_tolerance: s a cloud may wait for tf before it is dropped
  bool lazy = false;                    // ~lazy: subscribe to radar/points only while outputs have subscribers
  bool publish_points = true;           // ~publish_points: ddaf/points
  DopplerFilterOptions doppler;         // ~doppler_filter, ~doppler_max_residual: ghost rejection before the converter
  std::string config;                   // ~config: the units' mounting, for the Doppler filter

  // The converter's keys and the node's own, one table (src/ros/ddaf_ros.cpp).
  static const OptionTable<DdafRosOptions>& table();
  static DdafRosOptions fromParams(const ros::NodeHandle& pnh);  // throws std::invalid_argument by name
  static std::vector<ParamDoc> docs();  // for --help and the README check
};

// The dynamic_reconfigure fields (cfg/Ddaf.cfg) to and from the converter's
// options, by key name.
void toReconfigure(const ConverterOptions& o, radar_slam::DdafConfig& cfg);
void fromReconfigure(const radar_slam::DdafConfig& cfg, ConverterOptions& o);

class DdafRos {
 public:
  DdafRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~DdafRos();  // prints the run's books on stderr

 private:
  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void processPending();
  void onReconfigure(radar_slam::DdafConfig& cfg, uint32_t level);
  void connectCb();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);

  ros::NodeHandle nh_, pnh_;
  DdafRosOptions options_;
  std::unique_ptr<ScanConverter> converter_;
  std::unique_ptr<DopplerFilter> doppler_;  // with ~doppler_filter
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber sub_;
  ros::Publisher scan_pub_, points_pub_;
  ros::Timer retry_timer_;
  // the server's own lock, ours to hold around updateConfig() (declared first: built first)
  boost::recursive_mutex reconfigure_mutex_;
  dynamic_reconfigure::Server<radar_slam::DdafConfig> reconfigure_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;

  std::recursive_mutex mutex_;
  CloudQueue pending_;  // clouds waiting for tf (its policy and counts)
  bool warned_no_t_ = false;
  uint64_t scans_unheard_ = 0;  // published while nobody subscribed to scan
  SequenceGap cloud_seq_;  // clouds the subscriber queue discarded (gaps in header.seq)
  uint64_t received_ = 0, bad_clouds_ = 0, no_t_clouds_ = 0, non_finite_ = 0, t_out_of_range_ = 0;
  std::string last_problem_;
  ros::WallTime rate_t0_;
  uint64_t rate_n0_ = 0;
  double rate_ = 0.0;
};

}  // namespace radar_slam
