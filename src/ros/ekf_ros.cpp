#include "radar_slam/ros/ekf_ros.h"

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"

namespace radar_slam {

const OptionTable<EkfRosOptions>& EkfRosOptions::table() {
  using O = EkfRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.text("odom_frame", [](O& o) -> std::string& { return o.odom_frame; }, "odometry frame");
    t.text("base_frame", [](O& o) -> std::string& { return o.base_frame; }, "vehicle frame");
    t.flag("publish_tf", [](O& o) -> bool& { return o.publish_tf; }, "broadcast odom -> base_link");
    t.include(VelocityFusionOptions::table(), [](O& o) -> VelocityFusionOptions& { return o.fusion; });
    return t;
  }();
  return t;
}

EkfRosOptions EkfRosOptions::fromParams(const ros::NodeHandle& pnh) {
  EkfRosOptions o;
  table().read(o, RosParamReader{pnh});
  table().checkBounds(o);
  o.fusion.validate();
  return o;
}

std::vector<ParamDoc> EkfRosOptions::docs() { return table().docs(); }

EkfRos::EkfRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(EkfRosOptions::fromParams(pnh)), ekf_(options_.fusion.ekf), updater_(nh, pnh) {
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
