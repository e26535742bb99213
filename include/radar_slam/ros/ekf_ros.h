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
  EkfOptions ekf;                       // ~accel_sigma, ~yaw_accel_sigma, ~speed_sigma, ~yaw_rate_sigma, ~max_dt
  // ~use_radar_velocity: fuse radar/ego_twist (VelocityFusionEkf) with ~use_wheel_speed and
  // ~use_gyro of vehicle/twist; ~estimate_sensor_errors, ~wheel_scale_sigma, ~gyro_bias_sigma,
  // ~gyro_bias_walk, ~gyro_scale_sigma, ~radar_gate, ~reorder_window. fusion.ekf is `ekf`.
  VelocityFusionOptions fusion;

  static EkfRosOptions fromParams(const ros::NodeHandle& pnh);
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
