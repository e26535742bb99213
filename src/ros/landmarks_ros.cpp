#include "radar_slam/ros/landmarks_ros.h"

#include <pcl_conversions/pcl_conversions.h>

#include <Eigen/Geometry>
#include <cmath>

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"
#include "radar_slam/ros/pcl_point_types.h"

namespace radar_slam {

const OptionTable<LandmarksRosOptions>& LandmarksRosOptions::table() {
  using O = LandmarksRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.include(LandmarkOptions::table(), [](O& o) -> LandmarkOptions& { return o.landmarks; });
    t.real("marker_scale", [](O& o) -> double& { return o.marker_scale; }, 0.0, 10.0, "m",
           "diameter of a landmark's sphere in rviz", false, true);
    t.text("fixed_frame", [](O& o) -> std::string& { return o.fixed_frame; },
           "cluster in this frame (e.g. map: SLAM's corrected frame; tf at each cloud's stamp); empty: the "
           "frame of ddaf/points (odom)");
    t.integer("tf_queue", [](O& o) -> int& { return o.tf_queue; }, 1, 10000, "clouds",
              "clouds that may wait for their transform into fixed_frame (or base_frame)");
    t.text("trajectory_topic", [](O& o) -> std::string& { return o.trajectory_topic; },
           "nav_msgs/Path of base_frame in map (SLAM's robot_trajectory): every landmark observation is placed "
           "again by the newest one, so the landmarks follow loop closures; empty: off (not with fixed_frame)");
    t.text("base_frame", [](O& o) -> std::string& { return o.base_frame; },
           "the vehicle frame of the trajectory and of tf (trajectory_topic), and the sight gate's viewpoint "
           "(max_blocked_views < 1)");
    return t;
  }();
  return t;
}

LandmarksRosOptions LandmarksRosOptions::fromParams(const ros::NodeHandle& pnh) {
  LandmarksRosOptions o;
  table().read(o, RosParamReader{pnh});
  table().checkBounds(o);
  o.landmarks.validate();
  if (!o.trajectory_topic.empty() && !o.fixed_frame.empty())
    throw OptionError("~trajectory_topic: '" + o.trajectory_topic + "' places the landmarks in the trajectory's frame; "
                      "~fixed_frame ('" + o.fixed_frame + "') cannot be set with it");
  if ((!o.trajectory_topic.empty() || o.landmarks.max_blocked_views < 1.0) && o.base_frame.empty())
    throw OptionError("~base_frame: empty (the trajectory_topic's vehicle frame, the sight gate's viewpoint)");
  return o;
}

namespace ros_conv {

radar_slam::RadarLandmarkArray toLandmarkArray(const std::vector<Landmark>& lms, const std_msgs::Header& header) {
  radar_slam::RadarLandmarkArray a;
  a.header = header;
  for (const auto& l : lms) {
    radar_slam::RadarLandmark m;
    m.id = static_cast<uint32_t>(l.id);
    m.position.x = l.x;
    m.position.y = l.y;
    m.covariance[0] = l.cov[0];
    m.covariance[1] = m.covariance[2] = l.cov[1];
    m.covariance[3] = l.cov[2];
    m.rcs = static_cast<float>(l.rcs);
    m.observations = static_cast<uint32_t>(l.observations);
    m.points = static_cast<uint32_t>(l.points);
    m.first_seen = toRos(l.first_seen);
    m.last_seen = toRos(l.last_seen);
    a.landmarks.push_back(m);
  }
  return a;
}

std::vector<LandmarkInput> transformInputs(const std::vector<LandmarkInput>& in, const std::vector<float>& z,
                                           const geometry_msgs::Transform& t) {
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d o(t.translation.x, t.translation.y, t.translation.z);
  std::vector<LandmarkInput> out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d p = R * Eigen::Vector3d(in[i].x, in[i].y, i < z.size() ? z[i] : 0.0f) + o;
    out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), in[i].rcs});
  }
  return out;
}

visualization_msgs::MarkerArray toLandmarkMarkers(const std::vector<Landmark>& lms, const std_msgs::Header& header,
                                                  double scale) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  for (const auto& l : lms) {
    visualization_msgs::Marker s;
    s.header = header;
    s.ns = "landmarks";
    s.id = l.id;
    s.type = visualization_msgs::Marker::SPHERE;
    s.action = visualization_msgs::Marker::ADD;
    s.pose.position.x = l.x;
    s.pose.position.y = l.y;
    s.pose.orientation.w = 1.0;
    s.scale.x = s.scale.y = s.scale.z = scale;
    s.color.r = 1.0f;
    s.color.g = 0.5f;
    s.color.a = 0.9f;
    out.markers.push_back(s);
    // 2-sigma ellipse of the covariance: a flat cylinder along its axes.
    const double a = l.cov[0], b = l.cov[1], c = l.cov[2];
    const double tr = 0.5 * (a + c), det = std::sqrt(std::max(0.25 * (a - c) * (a - c) + b * b, 0.0));
    const double l1 = tr + det, l2 = std::max(tr - det, 0.0);
    const double yaw = 0.5 * std::atan2(2.0 * b, a - c);
    visualization_msgs::Marker e = s;
    e.ns = "landmark_covariance";
    e.type = visualization_msgs::Marker::CYLINDER;
    e.scale.x = 4.0 * std::sqrt(l1);
    e.scale.y = 4.0 * std::sqrt(l2);
    e.scale.z = 0.02;
    e.pose.orientation.z = std::sin(0.5 * yaw);
    e.pose.orientation.w = std::cos(0.5 * yaw);
    e.color.r = 1.0f;
    e.color.g = 1.0f;
    e.color.b = 0.0f;
    e.color.a = 0.5f;
    out.markers.push_back(e);
    visualization_msgs::Marker t = s;
    t.ns = "landmark_labels";
    t.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    t.pose.position.z = scale;
    t.scale.x = t.scale.y = 0.0;
    t.scale.z = 0.3;
    t.color.r = t.color.g = t.color.b = 1.0f;
    t.color.a = 1.0f;
    char txt[64];
    std::snprintf(txt, sizeof(txt), "L%d %.1f dBsm", l.id, l.rcs);
    t.text = txt;
    out.markers.push_back(t);
  }
  return out;
}

}  // namespace ros_conv

LandmarksRos::LandmarksRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(LandmarksRosOptions::fromParams(pnh)), updater_(nh, pnh) {
  det_ = std::make_unique<LandmarkDetector>(options_.landmarks);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("radar/landmarks", 2, true);
  array_pub_ = nh.advertise<radar_slam::RadarLandmarkArray>("radar/landmark_array", 2, true);
  const std::string target = !options_.fixed_frame.empty() ? options_.fixed_frame
                             : !options_.trajectory_topic.empty() ? options_.base_frame
                                                                  : std::string();
  if (!options_.trajectory_topic.empty())
    path_sub_ = nh.subscribe(options_.trajectory_topic, 2, &LandmarksRos::onPath, this);
  if (target.empty()) {
    // The clouds are used as they come; the sight gate looks up the vehicle's position for each (without it
    // the cloud is still used, its lines of sight not judged).
    if (options_.landmarks.max_blocked_views < 1.0) {
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    }
    sub_ = nh.subscribe("ddaf/points", 20, &LandmarksRos::onPoints, this);
  } else {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    filtered_sub_.subscribe(nh, "ddaf/points", 20);
    tf_filter_ = std::make_unique<tf2_ros::MessageFilter<sensor_msgs::PointCloud2>>(
        filtered_sub_, *tf_buffer_, target, static_cast<uint32_t>(options_.tf_queue), nh);
    tf_filter_->registerCallback(&LandmarksRos::onPoints, this);
    tf_filter_->registerFailureCallback(
        [this](const sensor_msgs::PointCloud2::ConstPtr& m, tf2_ros::filter_failure_reasons::FilterFailureReason r) {
          onTfDropped(m, r);
        });
  }
  updater_.setHardwareID("radar_slam landmarks");
  updater_.add("Radar landmarks", this, &LandmarksRos::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

void LandmarksRos::onTfDropped(const sensor_msgs::PointCloud2::ConstPtr& msg,
                               tf2_ros::filter_failure_reasons::FilterFailureReason r) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++received_;
  ++tf_dropped_;
  const std::string why =
      r == tf2_ros::filter_failure_reasons::OutTheBack ? std::string("older than the tf buffer")
      : r == tf2_ros::filter_failure_reasons::EmptyFrameID
          ? std::string("empty frame_id")
          : "pushed out of the queue (" + std::to_string(options_.tf_queue) + " clouds waiting, ~tf_queue)";
  last_problem_ = "ddaf/points at " + std::to_string(msg->header.stamp.toSec()) + " (frame '" + msg->header.frame_id +
                  "'): no tf into '" + (options_.fixed_frame.empty() ? options_.base_frame : options_.fixed_frame) +
                  "': " + why + "; cloud dropped";
  ROS_WARN_THROTTLE(5.0, "radar_landmarks: %s", last_problem_.c_str());
}

void LandmarksRos::onPoints(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++received_;
  bool has_rcs = false;
  for (const auto& f : msg->fields) has_rcs = has_rcs || f.name == "rcs";
  if (!has_rcs || msg->width * msg->height * msg->point_step > msg->data.size()) {
    ++bad_clouds_;
    last_problem_ = !has_rcs ? "ddaf/points: no 'rcs' field" : "ddaf/points: data shorter than its layout";
    ROS_WARN_THROTTLE(5.0, "radar_landmarks: %s", last_problem_.c_str());
    return;
  }
  geometry_msgs::TransformStamped to_fixed;  // ~fixed_frame: the cloud into it; else base_link in the cloud's frame
  std::optional<Point2D> viewpoint;          // the vehicle in the frame of the clustering (the sight gate)
  if (tf_buffer_ && !tf_filter_) {
    viewpoint = sightViewpoint(msg->header.frame_id, msg->header.stamp);
  } else if (tf_buffer_) {
    const bool fixed = !options_.fixed_frame.empty();
    try {
      to_fixed = fixed ? tf_buffer_->lookupTransform(options_.fixed_frame, msg->header.frame_id, msg->header.stamp)
                       : tf_buffer_->lookupTransform(msg->header.frame_id, options_.base_frame, msg->header.stamp);
    } catch (const tf2::TransformException& e) {
      ++tf_failed_;
      last_problem_ = std::string("ddaf/points: tf lookup ") + (fixed ? "into '" + options_.fixed_frame : "of '" +
                      options_.base_frame) + "' failed: " + e.what() + "; cloud dropped";
      ROS_WARN_THROTTLE(5.0, "radar_landmarks: %s", last_problem_.c_str());
      return;
    }
    if (!fixed) {
      viewpoint = Point2D{to_fixed.transform.translation.x, to_fixed.transform.translation.y};
    } else if (options_.landmarks.max_blocked_views < 1.0) {
      viewpoint = sightViewpoint(options_.fixed_frame, msg->header.stamp);
    }
  }
  if (!frame_.empty() && msg->header.frame_id != frame_) {
    // Landmarks of one frame cannot be updated from another: start again.
    ++frame_changes_;
    det_ = std::make_unique<LandmarkDetector>(options_.landmarks);
    odom_poses_.clear();
    last_problem_ = "ddaf/points frame changed from '" + frame_ + "' to '" + msg->header.frame_id + "': landmarks cleared";
    ROS_WARN("radar_landmarks: %s", last_problem_.c_str());
  }
  frame_ = msg->header.frame_id;
  if (tf_filter_ && !last_stamp_.isZero() && msg->header.stamp < last_stamp_ &&
      (last_stamp_ - msg->header.stamp).toSec() <= kTfReorderTolerance) {
    // The tf filter lets waiting clouds go in the order their transforms come, not their stamps': a
    // cloud a little older than the last is used (the window is a set of scans), not taken for a reset.
    ++out_of_order_;
  } else if (!last_stamp_.isZero() && msg->header.stamp < last_stamp_) {
    // A looping replay or a restarted clock: the odometry frame starts again,
    // so the landmarks of the old one are cleared, as the other nodes reset.
    ++time_resets_;
    det_ = std::make_unique<LandmarkDetector>(options_.landmarks);
    odom_poses_.clear();
    traj_poses_.clear();
    last_problem_ = "ddaf/points stamp went back " + std::to_string((last_stamp_ - msg->header.stamp).toSec()) +
                    " s: landmarks cleared";
    ROS_WARN("radar_landmarks: %s", last_problem_.c_str());
    last_stamp_ = msg->header.stamp;  // the new clock
  }
  if (last_stamp_.isZero() || msg->header.stamp > last_stamp_) last_stamp_ = msg->header.stamp;
  pcl::PointCloud<PclBeamPoint> cloud;
  pcl::fromROSMsg(*msg, cloud);
  std::vector<LandmarkInput> in;
  std::vector<float> z;
  in.reserve(cloud.size());
  z.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    in.push_back({p.x, p.y, p.rcs});
    z.push_back(p.z);
  }
  if (tf_buffer_ && !options_.fixed_frame.empty()) in = ros_conv::transformInputs(in, z, to_fixed.transform);
  if (!options_.trajectory_topic.empty())
    odom_poses_.add(ros_conv::fromRos(msg->header.stamp),
                    {to_fixed.transform.translation.x, to_fixed.transform.translation.y,
                     ros_conv::yawOf(to_fixed.transform.rotation)});
  const uint64_t before = det_->stats().clusterings;
  det_->addScan(ros_conv::fromRos(msg->header.stamp), in, viewpoint);
  if (det_->stats().clusterings == before) return;  // publish after each clustering only
  publish(msg->header);
}

std::optional<Point2D> LandmarksRos::sightViewpoint(const std::string& frame, const ros::Time& stamp) {
  // At the cloud's stamp; when tf has not got there yet, its newest transform if at most
  // kViewpointAge older (the gate's margins are half a metre: a few centimetres of motion do not matter).
  std::string why;
  try {
    const auto b = tf_buffer_->lookupTransform(frame, options_.base_frame, stamp);
    return Point2D{b.transform.translation.x, b.transform.translation.y};
  } catch (const tf2::TransformException& e) {
    why = e.what();
  }
  try {
    const auto b = tf_buffer_->lookupTransform(frame, options_.base_frame, ros::Time(0));
    if (std::abs((stamp - b.header.stamp).toSec()) <= kViewpointAge)
      return Point2D{b.transform.translation.x, b.transform.translation.y};
    why = "newest transform " + std::to_string((stamp - b.header.stamp).toSec()) + " s from the cloud's stamp";
  } catch (const tf2::TransformException& e) {
    why = e.what();
  }
  ++no_viewpoint_;  // the cloud is used; its lines of sight are not judged
  last_problem_ = "ddaf/points: no tf of '" + options_.base_frame + "' in '" + frame + "' at " +
                  std::to_string(stamp.toSec()) + " (" + why + "): no viewpoint for the sight gate";
  ROS_WARN_THROTTLE(5.0, "radar_landmarks: %s", last_problem_.c_str());
  return std::nullopt;
}

bool LandmarksRos::place(Time t, double& x, double& y) {
  Pose2D odom, traj;
  if (!odom_poses_.at(t, odom)) return false;
  if (!traj_poses_.at(t, traj)) {
    // Newer than the last Path (it comes every few seconds): the newest correction map <- odom.
    if (traj_poses_.empty() || t < traj_poses_.earliest()) return false;
    Pose2D last_odom;
    const Time tl = traj_poses_.latest();
    if (!traj_poses_.at(tl, traj) || !odom_poses_.at(tl, last_odom)) return false;
    const Point2D p = transform(compose(traj, inverse(last_odom)), x, y);
    x = p.x;
    y = p.y;
    return true;
  }
  const Point2D p = transform(compose(traj, inverse(odom)), x, y);
  x = p.x;
  y = p.y;
  return true;
}

void LandmarksRos::publish(const std_msgs::Header& cloud_header) {
  std_msgs::Header h = cloud_header;
  std::vector<Landmark> lms;
  if (options_.trajectory_topic.empty() || traj_poses_.empty()) {
    lms = det_->landmarks();
    if (tf_buffer_ && !options_.fixed_frame.empty()) h.frame_id = options_.fixed_frame;
  } else {
    unplaced_ = 0;
    lms = det_->placedLandmarks([this](Time t, double& x, double& y) {
      if (place(t, x, y)) return true;
      ++unplaced_;
      return false;
    });
    h.frame_id = traj_frame_;
  }
  published_ = lms.size();
  markers_pub_.publish(ros_conv::toLandmarkMarkers(lms, h, options_.marker_scale));
  array_pub_.publish(ros_conv::toLandmarkArray(lms, h));
}

void LandmarksRos::onPath(const nav_msgs::Path::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++paths_;
  PoseHistory h(1e12);
  for (const auto& p : msg->poses) {
    const Pose2D q{p.pose.position.x, p.pose.position.y, ros_conv::yawOf(p.pose.orientation)};
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.yaw) || !h.add(ros_conv::fromRos(p.header.stamp), q)) {
      ++bad_paths_;
      last_problem_ = options_.trajectory_topic + ": a pose at " + std::to_string(p.header.stamp.toSec()) +
                      " is not finite or not after the one before: path ignored";
      ROS_WARN_THROTTLE(5.0, "radar_landmarks: %s", last_problem_.c_str());
      return;
    }
  }
  if (h.empty()) return;
  traj_poses_ = std::move(h);
  traj_frame_ = msg->header.frame_id;
  std_msgs::Header hd;
  hd.stamp = msg->header.stamp;
  hd.frame_id = frame_;
  if (det_->stats().clusterings > 0) publish(hd);
}

void LandmarksRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const LandmarkStats& st = det_->stats();
  s.add("clouds", received_);
  s.add("bad clouds", bad_clouds_);
  s.add("frame changes", frame_changes_);
  s.add("time resets", time_resets_);
  s.add("fixed frame", options_.fixed_frame.empty() ? frame_ + " (the clouds')" : options_.fixed_frame);
  s.add("clouds dropped by tf", tf_dropped_);
  s.add("tf lookups failed", tf_failed_);
  s.add("clouds out of order after waiting for tf", out_of_order_);
  s.add("trajectory", options_.trajectory_topic.empty() ? std::string("(off)") : options_.trajectory_topic);
  s.add("trajectories received", paths_);
  s.add("trajectories refused", bad_paths_);
  s.add("observations without a pose (last placement)", unplaced_);
  s.add("points", st.points);
  s.add("points below min_point_rcs or non-finite", st.points_weak);
  s.add("clusterings", st.clusterings);
  s.add("clusters", st.clusters);
  s.add("refused few points", st.rejected_few_points);
  s.add("refused few scans", st.rejected_few_cycles);
  s.add("refused extent", st.rejected_extent);
  s.add("refused weak", st.rejected_weak);
  s.add("refused crowded", st.rejected_crowded);
  s.add("refused behind a surface", st.rejected_behind_surface);
  s.add("sight not judged (no viewpoint, too near)", st.unjudged_sight);
  s.add("clouds without a viewpoint (sight gate)", no_viewpoint_);
  s.add("accepted", st.accepted);
  s.add("landmarks", det_->landmarks().size());  // in the clustering's frame, before any placement
  s.add("landmarks published", published_);
  s.add("candidates", det_->all().size());
  s.add("last problem", last_problem_);
  if (received_ == 0) s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no ddaf/points yet");
  else s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
