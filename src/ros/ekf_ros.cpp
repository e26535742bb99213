#include "radar_slam/ros/ekf_ros.h"

#include "radar_slam/ros/conversions.h"

namespace radar_slam {

EkfRosOptions EkfRosOptions::fromParams(const ros::NodeHandle& pnh) {
  EkfRosOptions o;
  pnh.param("odom_frame", o.odom_frame, o.odom_frame);
  pnh.param("base_frame", o.base_frame, o.base_frame);
  pnh.param("publish_tf", o.publish_tf, o.publish_tf);
  pnh.param("accel_sigma", o.ekf.accel_sigma, o.ekf.accel_sigma);
  pnh.param("yaw_accel_sigma", o.ekf.yaw_accel_sigma, o.ekf.yaw_accel_sigma);
  pnh.param("speed_sigma", o.ekf.speed_sigma, o.ekf.speed_sigma);
  pnh.param("yaw_rate_sigma", o.ekf.yaw_rate_sigma, o.ekf.yaw_rate_sigma);
  pnh.param("max_dt", o.ekf.max_dt, o.ekf.max_dt);
  pnh.param("max_gap", o.ekf.max_gap, o.ekf.max_gap);
  return o;
}

std::vector<ParamDoc> EkfRosOptions::docs() {
  const EkfRosOptions d;
  return {
      {"odom_frame", docValue(d.odom_frame), "", "odometry frame"},
      {"base_frame", docValue(d.base_frame), "", "vehicle frame"},
      {"publish_tf", docValue(d.publish_tf), "", "broadcast odom -> base_link"},
      {"accel_sigma", docValue(d.ekf.accel_sigma), "m/s^2/sqrtHz", "white acceleration noise"},
      {"yaw_accel_sigma", docValue(d.ekf.yaw_accel_sigma), "rad/s^2/sqrtHz", "white yaw acceleration noise"},
      {"speed_sigma", docValue(d.ekf.speed_sigma), "m/s", "used when a measurement has no variance"},
      {"yaw_rate_sigma", docValue(d.ekf.yaw_rate_sigma), "rad/s", "used when a measurement has no variance"},
      {"max_dt", docValue(d.ekf.max_dt), "s", "a longer gap between measurements is counted"},
      {"max_gap", docValue(d.ekf.max_gap), "s", "across a longer gap the pose is held, not extrapolated (warned)"},
  };
}

EkfRos::EkfRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(EkfRosOptions::fromParams(pnh)), ekf_(options_.ekf), updater_(nh, pnh) {
  pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 50);
  sub_ = nh.subscribe("vehicle/twist", 100, &EkfRos::onTwist, this);
  updater_.setHardwareID("radar_slam odometry EKF");
  updater_.add("Odometry EKF", this, &EkfRos::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void EkfRos::onTwist(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Time t = ros_conv::fromRos(m->header.stamp);
  const auto r = ekf_.update(t, m->twist.twist.linear.x, m->twist.twist.angular.z, m->twist.covariance[0],
                             m->twist.covariance[35]);
  if (r == DeadReckoningEkf::Result::kInvalid) {
    ++invalid_;
    last_event_ = "non-finite vehicle/twist rejected";
    ROS_WARN_THROTTLE(5.0, "odometry: %s", last_event_.c_str());
    return;
  }
  if (r == DeadReckoningEkf::Result::kTimeBackwards) {
    last_event_ = "time jumped backwards: odometry reset to the origin";
    ROS_WARN("odometry: %s", last_event_.c_str());
  } else if (r == DeadReckoningEkf::Result::kGapReset) {
    last_event_ = "gap in vehicle/twist longer than max_gap: pose held, not extrapolated";
    ROS_WARN("odometry: %s (%.1f s)", last_event_.c_str(), t - last_twist_t_);
  } else if (r == DeadReckoningEkf::Result::kGap) {
    last_event_ = "gap in vehicle/twist longer than max_dt";
    ROS_WARN_THROTTLE(5.0, "odometry: %s", last_event_.c_str());
  }
  last_twist_t_ = t;
  ++updates_;
  const EkfState& s = ekf_.state();
  pub_.publish(ros_conv::toOdometry(s, options_.odom_frame, options_.base_frame));
  if (options_.publish_tf)
    tf_.sendTransform(ros_conv::toTransform(s.pose(), t, options_.odom_frame, options_.base_frame));
}

void EkfRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  s.add("updates", updates_);
  s.add("rejected non-finite", invalid_);
  s.add("gaps", ekf_.gaps());
  s.add("gaps not extrapolated", ekf_.gapResets());
  s.add("resets (time jumped back)", ekf_.resets());
  s.add("last event", last_event_);
  const auto& st = ekf_.state();
  s.add("speed (m/s)", st.x(3));
  s.add("yaw rate (rad/s)", st.x(4));
  s.add("position sigma (m)", std::sqrt(std::max(0.0, st.P(0, 0) + st.P(1, 1))));
  if (updates_ == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no vehicle/twist yet");
  else
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
