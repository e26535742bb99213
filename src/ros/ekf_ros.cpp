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
  auto& f = o.fusion;
  pnh.param("use_radar_velocity", f.use_radar_velocity, f.use_radar_velocity);
  pnh.param("use_wheel_speed", f.use_wheel_speed, f.use_wheel_speed);
  pnh.param("use_gyro", f.use_gyro, f.use_gyro);
  pnh.param("estimate_sensor_errors", f.estimate_sensor_errors, f.estimate_sensor_errors);
  pnh.param("wheel_scale_sigma", f.wheel_scale_sigma, f.wheel_scale_sigma);
  pnh.param("gyro_bias_sigma", f.gyro_bias_sigma, f.gyro_bias_sigma);
  pnh.param("gyro_bias_walk", f.gyro_bias_walk, f.gyro_bias_walk);
  pnh.param("gyro_scale_sigma", f.gyro_scale_sigma, f.gyro_scale_sigma);
  pnh.param("radar_gate", f.radar_gate, f.radar_gate);
  pnh.param("reorder_window", f.reorder_window, f.reorder_window);
  f.ekf = o.ekf;
  if (!f.use_radar_velocity && (!f.use_wheel_speed || !f.use_gyro))
    throw std::invalid_argument("~use_wheel_speed and ~use_gyro can be false only with ~use_radar_velocity");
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
      {"use_radar_velocity", docValue(d.fusion.use_radar_velocity), "", "fuse radar/ego_twist (Doppler ego-motion)"},
      {"use_wheel_speed", docValue(d.fusion.use_wheel_speed), "", "fuse the speed of vehicle/twist (false: the radar instead)"},
      {"use_gyro", docValue(d.fusion.use_gyro), "", "fuse the yaw rate of vehicle/twist"},
      {"estimate_sensor_errors", docValue(d.fusion.estimate_sensor_errors), "", "with radar: estimate wheel scale, gyro bias and gyro scale"},
      {"wheel_scale_sigma", docValue(d.fusion.wheel_scale_sigma), "", "prior sigma of the wheel-speed scale error (relative)"},
      {"gyro_bias_sigma", docValue(d.fusion.gyro_bias_sigma), "rad/s", "prior sigma of the gyro bias"},
      {"gyro_bias_walk", docValue(d.fusion.gyro_bias_walk), "rad/s/sqrts", "random walk of the gyro bias"},
      {"gyro_scale_sigma", docValue(d.fusion.gyro_scale_sigma), "", "prior sigma of the gyro scale error (relative)"},
      {"radar_gate", docValue(d.fusion.radar_gate), "", "chi-square(2) gate on a radar innovation (0: none)"},
      {"reorder_window", docValue(d.fusion.reorder_window), "s", "a measurement this late is put in time order"},
      {"max_gap", docValue(d.ekf.max_gap), "s", "across a longer gap the pose is held, not extrapolated (warned)"},
  };
}

EkfRos::EkfRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(EkfRosOptions::fromParams(pnh)), ekf_(options_.ekf), updater_(nh, pnh) {
  pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 50);
  if (options_.fusion.use_radar_velocity) {
    fusion_ = std::make_unique<VelocityFusionEkf>(options_.fusion);
    radar_sub_ = nh.subscribe("radar/ego_twist", 50, &EkfRos::onRadar, this);
  }
  sub_ = nh.subscribe("vehicle/twist", 100, &EkfRos::onTwist, this);
  updater_.setHardwareID("radar_slam odometry EKF");
  updater_.add("Odometry EKF", this, &EkfRos::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void EkfRos::publishFused() {
  const EkfState s = fusion_->state();
  if (!(s.stamp > last_published_)) return;  // a late measurement changed the past: the next one publishes
  last_published_ = s.stamp;
  ++updates_;
  pub_.publish(ros_conv::toOdometry(s, options_.odom_frame, options_.base_frame));
  if (options_.publish_tf)
    tf_.sendTransform(ros_conv::toTransform(s.pose(), s.stamp, options_.odom_frame, options_.base_frame));
}

void EkfRos::onRadar(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  Eigen::Matrix2d R;
  const auto& c = m->twist.covariance;
  R << c[0], c[5], c[30], c[35];
  using Res = VelocityFusionEkf::Result;
  const Res r = fusion_->addRadar(ros_conv::fromRos(m->header.stamp), m->twist.twist.linear.x, m->twist.twist.angular.z, R);
  if (r == Res::kInvalid) {
    ++invalid_;
    last_event_ = "radar/ego_twist with a non-finite value or covariance rejected";
    ROS_WARN_THROTTLE(5.0, "odometry: %s", last_event_.c_str());
    return;
  }
  if (r == Res::kTooLate) last_event_ = "radar/ego_twist older than reorder_window dropped";
  if (r == Res::kGated) last_event_ = "radar/ego_twist outside the gate";
  publishFused();
}

void EkfRos::onTwist(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Time t = ros_conv::fromRos(m->header.stamp);
  if (fusion_) {
    using Res = VelocityFusionEkf::Result;
    const Res r = fusion_->addVehicle(t, m->twist.twist.linear.x, m->twist.twist.angular.z, m->twist.covariance[0],
                                      m->twist.covariance[35]);
    if (r == Res::kInvalid) {
      ++invalid_;
      last_event_ = "non-finite vehicle/twist rejected";
      ROS_WARN_THROTTLE(5.0, "odometry: %s", last_event_.c_str());
      return;
    }
    if (r == Res::kTimeBackwards) {
      last_event_ = "time jumped backwards: odometry reset to the origin";
      ROS_WARN("odometry: %s", last_event_.c_str());
      last_published_ = -1e300;
    } else if (r == Res::kGap) {
      last_event_ = "gap in vehicle/twist longer than max_dt";
      ROS_WARN_THROTTLE(5.0, "odometry: %s", last_event_.c_str());
    }
    publishFused();
    return;
  }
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
  s.add("rejected non-finite", invalid_);  // vehicle/twist, and radar/ego_twist (also a covariance that is not positive)
  if (fusion_) {
    const auto& n = fusion_->counts();
    s.add("gaps", n.gaps);
    s.add("resets (time jumped back)", n.resets);
    s.add("radar estimates fused", n.radar);
    s.add("radar put in time order", n.reordered);
    s.add("radar too late", n.too_late);
    s.add("radar gated", n.gated);
    s.add("wheel scale error", fusion_->x()(5));
    s.add("gyro bias (rad/s)", fusion_->x()(6));
    s.add("gyro scale error", fusion_->x()(7));
  } else {
    s.add("gaps", ekf_.gaps());
    s.add("gaps not extrapolated", ekf_.gapResets());
    s.add("resets (time jumped back)", ekf_.resets());
  }
  s.add("last event", last_event_);
  const EkfState st = fusion_ ? fusion_->state() : ekf_.state();
  s.add("speed (m/s)", st.x(3));
  s.add("yaw rate (rad/s)", st.x(4));
  s.add("position sigma (m)", std::sqrt(std::max(0.0, st.P(0, 0) + st.P(1, 1))));
  if (updates_ == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no vehicle/twist yet");
  else
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
