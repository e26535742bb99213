// ROS glue of the Doppler ego-motion: radar/points in, radar/ego_twist
// (geometry_msgs/TwistWithCovarianceStamped, base_link) out (with
// ~publish_filtered also radar/ego_twist_filtered, the temporal filter over
// the cycles), with the inlier
// ratio, residual and refusals by reason on /diagnostics. Used by the node
// radar_ego_motion, its nodelet and candump_to_bag.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <memory>
#include <mutex>

#include "radar_slam/ego/ego_motion.h"
#include "radar_slam/ego/twist_filter.h"
#include "radar_slam/param_doc.h"

namespace radar_slam {

struct EgoMotionRosOptions {
  std::string config;                   // ~config: vehicle configuration (the units' mounting)
  std::string base_frame = "base_link"; // ~base_frame: frame_id of radar/ego_twist
  EgoMotionOptions ego;                 // ~min_detections, ~min_inliers, ...: EgoMotionOptions::table()
  bool publish_filtered = false;        // ~publish_filtered: also radar/ego_twist_filtered (EgoTwistFilter)

  // The node's keys and EgoMotionOptions' (src/ros/ego_motion_ros.cpp).
  static const OptionTable<EgoMotionRosOptions>& table();
  static EgoMotionRosOptions fromParams(const ros::NodeHandle& pnh);  // throws OptionError by name
  static std::vector<ParamDoc> docs();
};

namespace ros_conv {
// radar/ego_twist: linear.x, linear.y and angular.z with their 3x3 covariance
// in the 6x6 (x y z roll pitch yaw); the unmeasured axes get 1e6.
geometry_msgs::TwistWithCovarianceStamped toEgoTwist(const EgoMotion& m, const std::string& frame_id);
}  // namespace ros_conv

class EgoMotionRos {
 public:
  EgoMotionRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);

  EgoMotionRosOptions options_;
  std::unique_ptr<EgoMotionEstimator> est_;
  ros::Subscriber sub_;
  ros::Publisher pub_, filtered_pub_;
  EgoTwistFilter filter_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  uint64_t received_ = 0, bad_clouds_ = 0, published_ = 0;
  EgoMotion last_;
  bool have_last_ = false;
  std::string last_problem_;
};

}  // namespace radar_slam
