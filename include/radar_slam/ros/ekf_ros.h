// ROS glue of the dead-reckoning EKF: vehicle/twist in, odometry and tf
// odom -> base_link out, with /diagnostics. Used by the node and the nodelet.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <ros/ros.h>

#include "radar_slam/param_doc.h"
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <mutex>

#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/ekf/velocity_fusion.h"

namespace radar_slam {

struct EkfRosOptions {
  std::string odom_frame = "odom";      // ~odom_frame
  std::string base_frame = "base_link"; // ~base_frame
  bool publish_tf = true;               // ~publish_tf: odom -> base_link
  // ~accel_sigma, ~speed_sigma, ... (fusion.ekf: the plain EKF's options, used
  // by both filters) and ~use_radar_velocity, ~use_wheel_speed, ~use_gyro, ...:
  // VelocityFusionOptions::table().
  VelocityFusionOptions fusion;

  // The node's keys and VelocityFusionOptions' (src/ros/ekf_ros.cpp).
  static const OptionTable<EkfRosOptions>& table();
  static EkfRosOptions fromParams(const ros::NodeHandle& pnh);  // throws OptionError by name
  static std::vector<ParamDoc> docs();  // for --help and the README check
};

class EkfRos {
 public:
  EkfRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onTwist(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m);
  void onRadar(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m);
  void publishFused();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s);

  EkfRosOptions options_;
  DeadReckoningEkf ekf_;
  std::unique_ptr<VelocityFusionEkf> fusion_;  // with ~use_radar_velocity
  Time last_published_ = -1e300;
  ros::Subscriber sub_, radar_sub_;
  ros::Publisher pub_;
  tf2_ros::TransformBroadcaster tf_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  uint64_t updates_ = 0, invalid_ = 0;
  double last_twist_t_ = 0.0;
  std::string last_event_;
};

}  // namespace radar_slam
