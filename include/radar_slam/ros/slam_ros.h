// ROS glue of the SLAM (node `mrpt_graphslam` and nodelet
// radar_slam/MrptGraphslamNodelet): scan and odometry (topic or tf) in, map,
// robot_trajectory and tf map->odom out, a save service, /diagnostics. The
// SLAM itself is the ROS-free slam::SlamPipeline; MRPT stays out of this header.
#pragma once

#include <chrono>

#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "radar_slam/options_table.h"
#include "radar_slam/param_doc.h"
#include "radar_slam/sequence_gap.h"
#include "radar_slam/slam/slam_pipeline.h"

namespace radar_slam {

// Every parameter of the node, in one key table (table(), read by fromParams). Names follow
// mrpt_graphslam_2d where it has them (frame_IDs/*, deciders_optimizers/*, ini_file).
struct SlamRosOptions {
  std::string anchor_frame = "map";          // ~frame_IDs/anchor_frame
  std::string odometry_frame = "odom";       // ~frame_IDs/odometry_frame
  std::string base_link_frame = "base_link"; // ~frame_IDs/base_link_frame
  bool odometry_from_tf = false;             // ~odometry_from_tf: tf odom->base_link instead of input/odom
  double tf_odometry_rate = 100.0;           // ~tf_odometry_rate (Hz) when odometry_from_tf
  bool publish_map_odom_tf = true;           // ~publish_map_odom_tf
  double tf_publish_rate = 20.0;             // ~tf_publish_rate (Hz) of map->odom
  double map_update_period = 2.0;            // ~map_update_period (s) of map and robot_trajectory
  // Subscriber queues (messages): a whole-graph optimisation or a map build
  // holds the callbacks; the queues take what arrives meanwhile (scans lost
  // beyond them are counted, lost_in_subscriber_queue).
  int scan_queue_size = 1000;                // ~scan_queue_size: 72 s of scans at 13.9 Hz
  int odometry_queue_size = 5000;            // ~odometry_queue_size: 100 s of odometry at 50 Hz
  std::string output_dir;                    // ~output_dir: on shutdown, map/trajectory/graph go here
  slam::SlamOptions slam;                    // every key of slam::slamOptionsTable() (~ini_file,
                                             // ~deciders_optimizers/{NRD,ERD,GSO}, ~deskew, ~map_*, ...)

  static SlamRosOptions fromParams(const ros::NodeHandle& pnh);
  // The SLAM core's keys (slam::slamOptionsTable) and the node's own, one table.
  static const OptionTable<SlamRosOptions>& table();
  static std::vector<ParamDoc> docs();  // for --help and the README check
};

class SlamRos {
 public:
  SlamRos(ros::NodeHandle nh, ros::NodeHandle pnh);  // throws slam::SlamConfigError
  ~SlamRos();

  // Writes map.pgm/.yaml, trajectory.tum and graph.graph into dir.
  bool save(const std::string& dir, std::string* message);

 private:
  void onScan(const sensor_msgs::LaserScan::ConstPtr& m);
  void onOdometry(const nav_msgs::Odometry::ConstPtr& m);
  void pollTfOdometry();
  void addOdometry(Time t, const Pose2D& p, double yaw_variance = -1.0);
  void publishMap();
  void publishTf();
  bool onSave(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);
  void noteReset();
  void logDecisions();

  SlamRosOptions options_;
  std::unique_ptr<slam::SlamPipeline> pipeline_;
  ros::Subscriber scan_sub_, odom_sub_;
  ros::Publisher map_pub_, path_pub_;
  ros::ServiceServer save_srv_;
  ros::Time last_tf_stamp_;  // of the last map->odom sent
  ros::Timer map_timer_, tf_timer_, tf_odom_timer_;
  ros::WallTimer diag_timer_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  diagnostic_updater::Updater updater_;
  std::mutex mutex_;
  std::map<std::string, Pose2D> scan_frames_;  // static scan frame -> base_link
  std::string last_event_;
  Time last_tf_odom_ = -1.0;
  double processing_s_ = 0.0;
  SequenceGap scan_seq_;  // scans lost in the subscriber queue
  std::chrono::steady_clock::time_point map_hold_until_{};
  double map_build_s_ = 0.0;
  size_t map_updates_ = 0;
  size_t segments_saved_ = 0;  // engines kept in output_dir/segment_N.* when time went back
};

}  // namespace radar_slam
