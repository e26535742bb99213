#include "radar_slam/ros/ego_motion_ros.h"

#include "radar_slam/package_paths.h"

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"

namespace radar_slam {

const OptionTable<EgoMotionRosOptions>& EgoMotionRosOptions::table() {
  using O = EgoMotionRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.text("config", [](O& o) -> std::string& { return o.config; },
           "vehicle configuration (the units' lever arms and boresights)")
        .shownAs("config/tuktuk.yaml");
    t.text("base_frame", [](O& o) -> std::string& { return o.base_frame; }, "frame_id of radar/ego_twist");
    t.include(EgoMotionOptions::table(), [](O& o) -> EgoMotionOptions& { return o.ego; });
    t.flag("publish_filtered", [](O& o) -> bool& { return o.publish_filtered; },
           "also publish radar/ego_twist_filtered: a Kalman filter over the cycles (constant acceleration)");
    return t;
  }();
  return t;
}

EgoMotionRosOptions EgoMotionRosOptions::fromParams(const ros::NodeHandle& pnh) {
  EgoMotionRosOptions o;
  o.config = configDir() + "/tuktuk.yaml";
  table().read(o, RosParamReader{pnh});
  table().checkBounds(o);
  EgoMotionEstimator check({}, o.ego);  // the estimator's own checks (std::invalid_argument)
  return o;
}

std::vector<ParamDoc> EgoMotionRosOptions::docs() { return table().docs(); }

namespace ros_conv {
geometry_msgs::TwistWithCovarianceStamped toEgoTwist(const EgoMotion& m, const std::string& frame_id) {
  geometry_msgs::TwistWithCovarianceStamped t;
  t.header.stamp = toRos(m.stamp);
  t.header.frame_id = frame_id;
  t.twist.twist.linear.x = m.vx;
  t.twist.twist.linear.y = m.vy;
  t.twist.twist.angular.z = m.yaw_rate;
  for (int i = 0; i < 6; ++i) t.twist.covariance[i * 7] = 1e6;
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.twist.covariance[idx[i] * 6 + idx[j]] = m.cov(i, j);
  return t;
}
}  // namespace ros_conv

EgoMotionRos::EgoMotionRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(EgoMotionRosOptions::fromParams(pnh)), updater_(nh, pnh) {
  const VehicleConfig config = loadVehicleConfig(options_.config);
  est_ = std::make_unique<EgoMotionEstimator>(EgoMotionEstimator::mountsOf(config), options_.ego);
  pub_ = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("radar/ego_twist", 20);
  if (options_.publish_filtered)
    filtered_pub_ = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("radar/ego_twist_filtered", 20);
  sub_ = nh.subscribe("radar/points", 20, &EgoMotionRos::onCloud, this);
  updater_.setHardwareID("radar_slam Doppler ego-motion");
  updater_.add("Radar ego-motion", this, &EgoMotionRos::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void EgoMotionRos::onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++received_;
  Cloud c;
  ros_conv::CloudReadStats st;
  std::string err;
  if (!ros_conv::fromPointCloud2(*msg, c, st, &err)) {
    ++bad_clouds_;
    last_problem_ = "radar/points: " + err;
    ROS_WARN_THROTTLE(5.0, "radar_ego_motion: %s", last_problem_.c_str());
    return;
  }
  if (!st.has_unit) {
    // Without `unit` the lever arms are unknown. (Without `t` every point is
    // taken at the stamp, as the converters do.)
    ++bad_clouds_;
    last_problem_ = "radar/points: no 'unit' field";
    ROS_WARN_THROTTLE(5.0, "radar_ego_motion: %s", last_problem_.c_str());
    return;
  }
  EgoMotion m;
  EgoReject why;
  if (!est_->estimate(c, m, &why)) {
    last_problem_ = std::string("cycle refused: ") + egoRejectName(why);
    return;
  }
  last_ = m;
  have_last_ = true;
  ++published_;
  pub_.publish(ros_conv::toEgoTwist(m, options_.base_frame));
  if (options_.publish_filtered) filtered_pub_.publish(ros_conv::toEgoTwist(filter_.update(m), options_.base_frame));
}

void EgoMotionRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const EgoMotionStats& st = est_->stats();
  s.add("clouds", received_);
  s.add("estimates published", published_);
  s.add("bad clouds", bad_clouds_);
  for (size_t i = 0; i < st.rejected.size(); ++i)
    s.add(std::string("refused ") + egoRejectName(static_cast<EgoReject>(i)), st.rejected[i]);
  for (size_t i = 0; i < st.skipped.size(); ++i)
    s.add(std::string("points skipped ") + egoPointSkipName(static_cast<EgoPointSkip>(i)), st.skipped[i]);
  if (options_.publish_filtered) s.add("filter restarts (gaps, time backwards)", filter_.restarts());
  if (have_last_) {
    s.add("inlier ratio", last_.inlier_ratio);
    s.add("residual rms (m/s)", last_.residual_rms);
    s.add("inliers", last_.inliers);
    s.add("speed (m/s)", last_.vx);
    s.add("lateral velocity (m/s)", last_.vy);
    s.add("yaw rate (rad/s)", last_.yaw_rate);
  }
  s.add("last problem", last_problem_);
  if (received_ == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no radar/points yet");
  else if (published_ == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no cycle gave an estimate yet");
  else
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
