#include "radar_slam/ros/ego_motion_ros.h"

#include "radar_slam/package_paths.h"

#include "radar_slam/ros/conversions.h"

namespace radar_slam {

EgoMotionRosOptions EgoMotionRosOptions::fromParams(const ros::NodeHandle& pnh) {
  EgoMotionRosOptions o;
  o.config = configDir() + "/tuktuk.yaml";
  pnh.param("config", o.config, o.config);
  pnh.param("base_frame", o.base_frame, o.base_frame);
  auto& e = o.ego;
  pnh.param("min_detections", e.min_detections, e.min_detections);
  pnh.param("min_inliers", e.min_inliers, e.min_inliers);
  pnh.param("min_inlier_ratio", e.min_inlier_ratio, e.min_inlier_ratio);
  pnh.param("inlier_threshold", e.inlier_threshold, e.inlier_threshold);
  pnh.param("ransac_iterations", e.ransac_iterations, e.ransac_iterations);
  pnh.param("min_range", e.min_range, e.min_range);
  pnh.param("max_abs_range_rate", e.max_abs_range_rate, e.max_abs_range_rate);
  pnh.param("min_geometry", e.min_geometry, e.min_geometry);
  pnh.param("min_sigma", e.min_sigma, e.min_sigma);
  pnh.param("nonholonomic", e.nonholonomic, e.nonholonomic);
  pnh.param("nonholonomic_x", e.nonholonomic_x, e.nonholonomic_x);
  pnh.param("nonholonomic_sigma", e.nonholonomic_sigma, e.nonholonomic_sigma);
  EgoMotionEstimator check({}, e);  // throws std::invalid_argument naming the option
  return o;
}

std::vector<ParamDoc> EgoMotionRosOptions::docs() {
  const EgoMotionRosOptions d;
  const EgoMotionOptions& e = d.ego;
  return {
      {"config", "config/tuktuk.yaml", "", "vehicle configuration (the units' lever arms and boresights)"},
      {"base_frame", docValue(d.base_frame), "", "frame_id of radar/ego_twist"},
      {"min_detections", docValue(e.min_detections), "detections", "usable detections a cycle needs"},
      {"min_inliers", docValue(e.min_inliers), "detections", "inliers a cycle needs"},
      {"min_inlier_ratio", docValue(e.min_inlier_ratio), "", "inliers / usable detections a cycle needs"},
      {"inlier_threshold", docValue(e.inlier_threshold), "m/s", "range-rate residual of an inlier"},
      {"ransac_iterations", docValue(e.ransac_iterations), "", "RANSAC hypotheses at most"},
      {"min_range", docValue(e.min_range), "m", "nearer detections are not used"},
      {"max_abs_range_rate", docValue(e.max_abs_range_rate), "m/s", "larger range rates are not used"},
      {"min_geometry", docValue(e.min_geometry), "", "smallest eigenvalue of the normalised information matrix"},
      {"min_sigma", docValue(e.min_sigma), "m/s", "floor of the residual sigma in the covariance"},
      {"nonholonomic", docValue(e.nonholonomic), "", "constrain the lateral velocity at nonholonomic_x to zero"},
      {"nonholonomic_x", docValue(e.nonholonomic_x), "m", "x on base_link's axis with no lateral velocity (rear axle)"},
      {"nonholonomic_sigma", docValue(e.nonholonomic_sigma), "m/s", "how strictly (sigma of that lateral velocity)"},
  };
}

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
