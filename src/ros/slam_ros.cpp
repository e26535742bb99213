#include "radar_slam/ros/slam_ros.h"

#include "radar_slam/package_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <cmath>

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"
#include "radar_slam/slam/slam_options.h"
#include "radar_slam/slam/trajectory_io.h"

namespace radar_slam {

const OptionTable<SlamRosOptions>& SlamRosOptions::table() {
  using O = SlamRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.include(slam::slamOptionsTable(), [](O& o) -> slam::SlamOptions& { return o.slam; });
    t.text("anchor_frame", [](O& o) -> std::string& { return o.anchor_frame; }, "the map frame")
        .param("frame_IDs/anchor_frame");
    t.text("odometry_frame", [](O& o) -> std::string& { return o.odometry_frame; }, "the odometry frame")
        .param("frame_IDs/odometry_frame");
    t.text("base_link_frame", [](O& o) -> std::string& { return o.base_link_frame; }, "the vehicle frame")
        .param("frame_IDs/base_link_frame");
    t.flag("odometry_from_tf", [](O& o) -> bool& { return o.odometry_from_tf; },
           "take odometry from tf odom -> base_link instead of input/odom");
    t.real("tf_odometry_rate", [](O& o) -> double& { return o.tf_odometry_rate; }, 0.0, 1000.0, "Hz",
           "tf polling rate when odometry_from_tf", false, /*min_open=*/true);
    t.flag("publish_map_odom_tf", [](O& o) -> bool& { return o.publish_map_odom_tf; }, "broadcast tf map -> odom");
    t.real("tf_publish_rate", [](O& o) -> double& { return o.tf_publish_rate; }, 0.0, 1000.0, "Hz",
           "map -> odom broadcast rate", false, /*min_open=*/true);
    t.real("map_update_period", [](O& o) -> double& { return o.map_update_period; }, 0.0, 3600.0, "s",
           "shortest map and robot_trajectory refresh period (stretched so that building the map takes at most "
           "10 % of the time)",
           false, /*min_open=*/true);
    t.integer("scan_queue_size", [](O& o) -> int& { return o.scan_queue_size; }, 1, 1000000, "scans",
              "input/laser_scan subscriber queue: scans arriving while an optimisation or a map build holds the "
              "node wait here (beyond it they are lost, and counted)");
    t.integer("odometry_queue_size", [](O& o) -> int& { return o.odometry_queue_size; }, 1, 1000000, "messages",
              "input/odom subscriber queue, likewise");
    t.text("output_dir", [](O& o) -> std::string& { return o.output_dir; },
           "on shutdown, write map, trajectory and graph here (created at start; earlier maps as segment_N.* when "
           "time goes back)");
    return t;
  }();
  return t;
}

SlamRosOptions SlamRosOptions::fromParams(const ros::NodeHandle& pnh) {
  SlamRosOptions o;
  o.slam.engine.ini_file = configDir() + "/graphslam.ini";
  try {
    table().read(o, RosParamReader{pnh});
    table().checkBounds(o);
  } catch (const OptionError& e) {
    throw slam::SlamConfigError(e.what());
  }
  slam::validateSlamOptions(o.slam);  // throws SlamConfigError by name
  if (!o.output_dir.empty()) {
    // Checked now, not at shutdown (when nothing could be written and the
    // log was already gone): created if missing, refused if not writable.
    std::string cur;
    for (size_t i = 0; i <= o.output_dir.size(); ++i) {
      if ((i == o.output_dir.size() || o.output_dir[i] == '/') && !cur.empty()) ::mkdir(cur.c_str(), 0755);
      if (i < o.output_dir.size()) cur += o.output_dir[i];
    }
    struct stat sb;
    if (::stat(o.output_dir.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode) || ::access(o.output_dir.c_str(), W_OK) != 0)
      throw slam::SlamConfigError("~output_dir: '" + o.output_dir + "' is not a writable directory and cannot be created (" +
                                  std::strerror(errno) + ")");
  }
  return o;
}

std::vector<ParamDoc> SlamRosOptions::docs() { return table().docs(); }

SlamRos::SlamRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(SlamRosOptions::fromParams(pnh)),
      pipeline_(new slam::SlamPipeline(options_.slam)),
      tf_listener_(tf_buffer_),
      updater_(nh, pnh) {
  // Time going backwards (a looping rosbag play) restarts the engine: what it
  // had built is kept in output_dir/segment_N.* (when set), and said so.
  pipeline_->setResetHook([this](slam::SlamEngine& e, const std::string& why) {
    const auto st = e.stats();
    if (st.scans == 0) return;
    if (options_.output_dir.empty()) {
      ROS_WARN("mrpt_graphslam: %s: the map of %zu scans is dropped (set ~output_dir to keep it)", why.c_str(),
               st.scans);
      return;
    }
    e.finish();
    const std::string base = options_.output_dir + "/segment_" + std::to_string(segments_saved_++);
    std::string err;
    if (!slam::writeTum(base + ".trajectory.tum", e.trajectory(), &err) ||
        !slam::writeMap(e.map(), base + ".map.pgm", base + ".map.yaml", &err)) {
      ROS_ERROR("mrpt_graphslam: %s: could not keep the map before it: %s", why.c_str(), err.c_str());
      return;
    }
    e.saveGraph(base + ".graph");
    ROS_WARN("mrpt_graphslam: %s: the map of %zu scans and %zu nodes before it is kept in %s.*", why.c_str(), st.scans,
             st.nodes, base.c_str());
  });
  map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  path_pub_ = nh.advertise<nav_msgs::Path>("robot_trajectory", 1, true);
  scan_sub_ = nh.subscribe("input/laser_scan", uint32_t(options_.scan_queue_size), &SlamRos::onScan, this);
  if (options_.odometry_from_tf)
    tf_odom_timer_ = nh.createTimer(ros::Duration(1.0 / options_.tf_odometry_rate), [this](const ros::TimerEvent&) { pollTfOdometry(); });
  else
    odom_sub_ = nh.subscribe("input/odom", uint32_t(options_.odometry_queue_size), &SlamRos::onOdometry, this);
  save_srv_ = pnh.advertiseService("save", &SlamRos::onSave, this);
  map_timer_ = nh.createTimer(ros::Duration(options_.map_update_period), [this](const ros::TimerEvent&) { publishMap(); });
  if (options_.publish_map_odom_tf)
    tf_timer_ = nh.createTimer(ros::Duration(1.0 / options_.tf_publish_rate), [this](const ros::TimerEvent&) { publishTf(); });
  updater_.setHardwareID("radar_slam mrpt_graphslam");
  updater_.add("SLAM", this, &SlamRos::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
  const auto& e = options_.slam.engine;
  ROS_INFO("mrpt_graphslam: NRD %s, ERD %s, GSO %s, ini %s, deskew %s", e.nrd.c_str(), e.erd.c_str(), e.gso.c_str(),
           e.ini_file.c_str(), options_.slam.deskew.deskew ? "on" : "off");
}

SlamRos::~SlamRos() {
  {
    // The run's books on stderr (rosout may be gone): scans received, used,
    // dropped by reason (lost_in_subscriber_queue: never received, seen as
    // gaps in header.seq).
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& c = pipeline_->counters();
    std::string dropped;
    for (const auto& d : c.dropped) dropped += ", " + d.first + " " + std::to_string(d.second);
    std::fprintf(stderr, "mrpt_graphslam: scans in %lu, used %lu%s; %zu nodes\n", (unsigned long)c.scans_in,
                 (unsigned long)c.scans_used, dropped.empty() ? ", none dropped" : dropped.c_str(),
                 pipeline_->engine().stats().nodes);
  }
  if (options_.output_dir.empty()) return;
  std::string msg;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pipeline_->finish();
  }
  // Also on stderr: at shutdown rosout may be gone already.
  if (save(options_.output_dir, &msg)) {
    ROS_INFO("mrpt_graphslam: %s", msg.c_str());
    std::fprintf(stderr, "mrpt_graphslam: %s\n", msg.c_str());
  } else {
    ROS_ERROR("mrpt_graphslam: %s", msg.c_str());
    std::fprintf(stderr, "mrpt_graphslam: error: %s\n", msg.c_str());
  }
}

void SlamRos::noteReset() {
  last_event_ = pipeline_->lastReset() + ": the engine was reset";
  ROS_WARN("mrpt_graphslam: %s", last_event_.c_str());
}

void SlamRos::addOdometry(Time t, const Pose2D& p, double yaw_variance) {
  if (pipeline_->addOdometry(t, p, yaw_variance)) noteReset();
  const auto t0 = std::chrono::steady_clock::now();
  pipeline_->process(ros_conv::fromRos(ros::Time::now()));
  processing_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  logDecisions();
}

void SlamRos::onOdometry(const nav_msgs::Odometry::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double v = m->pose.covariance[35];  // yaw-yaw, when the odometry carries one
  addOdometry(ros_conv::fromRos(m->header.stamp), ros_conv::fromPose(m->pose.pose), std::isfinite(v) && v > 0.0 ? v : -1.0);
}

void SlamRos::pollTfOdometry() {
  std::lock_guard<std::mutex> lock(mutex_);
  geometry_msgs::TransformStamped t;
  try {
    t = tf_buffer_.lookupTransform(options_.odometry_frame, options_.base_link_frame, ros::Time(0));
  } catch (const tf2::TransformException&) {
    return;
  }
  const Time stamp = ros_conv::fromRos(t.header.stamp);
  if (stamp == last_tf_odom_) return;
  last_tf_odom_ = stamp;
  addOdometry(stamp, ros_conv::fromTransform(t.transform));
}

void SlamRos::onScan(const sensor_msgs::LaserScan::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Scans the subscriber queue discarded while we were busy leave a gap in
  // the publisher's sequence numbers (SequenceGap counts them).
  if (const uint64_t lost = scan_seq_.observe(m->header.seq)) {
    pipeline_->drop("lost_in_subscriber_queue", size_t(lost));
    last_event_ = std::to_string(lost) + " scan(s) lost in the subscriber queue (processing behind the input)";
    ROS_WARN_THROTTLE(5.0, "mrpt_graphslam: %s", last_event_.c_str());
  }
  const std::string& frame = m->header.frame_id;
  auto it = scan_frames_.find(frame);
  if (it == scan_frames_.end()) {
    Pose2D p;
    if (frame != options_.base_link_frame) {
      try {
        p = ros_conv::fromTransform(
            tf_buffer_.lookupTransform(options_.base_link_frame, frame, ros::Time(0), ros::Duration(0.1)).transform);
      } catch (const tf2::TransformException& e) {
        pipeline_->drop("no_tf_to_base_link");
        last_event_ = "scan frame '" + frame + "' has no tf to '" + options_.base_link_frame + "': scan refused";
        ROS_WARN_THROTTLE(5.0, "mrpt_graphslam: %s", last_event_.c_str());
        return;
      }
    }
    it = scan_frames_.emplace(frame, p).first;
  }
  std::string bad;
  if (!ros_conv::checkLaserScan(*m, &bad)) {
    pipeline_->drop("bad_layout");
    last_event_ = "scan refused: " + bad;
    ROS_WARN_THROTTLE(5.0, "mrpt_graphslam: %s", last_event_.c_str());
    return;
  }
  if (pipeline_->addScan(ros_conv::fromLaserScan(*m), it->second, ros_conv::fromRos(ros::Time::now()))) noteReset();
  const auto t0 = std::chrono::steady_clock::now();
  pipeline_->process(ros_conv::fromRos(ros::Time::now()));
  processing_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  logDecisions();
}

void SlamRos::logDecisions() {
  // "Say why": every decision of the deciders at DEBUG on the logger
  // ros.radar_slam.decisions (rosconsole set_logger_level to see them).
  for (const std::string& l : pipeline_->engine().takeDecisionLog()) ROS_DEBUG_NAMED("decisions", "%s", l.c_str());
}

void SlamRos::publishTf() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pipeline_->engine().stats().scans == 0) return;
  // Under a /clock slower than the timer (rosbag play -r 8: /clock at 100 Hz
  // wall, the timer at 160 Hz wall) now() repeats; tf2 warns of every
  // repeated stamp (TF_REPEATED_DATA), so a stamp goes out once.
  const ros::Time now = ros::Time::now();
  if (now == last_tf_stamp_) return;
  last_tf_stamp_ = now;
  tf_broadcaster_.sendTransform(ros_conv::toTransform(pipeline_->engine().mapToOdom(), ros_conv::fromRos(now),
                                                      options_.anchor_frame, options_.odometry_frame));
}

void SlamRos::publishMap() {
  std::lock_guard<std::mutex> lock(mutex_);
  const slam::SlamEngine& e = pipeline_->engine();
  if (e.stats().nodes == 0) return;
  // Building the map takes longer as the drive grows; the refresh waits so
  // that it takes at most a tenth of the node's time (map_update_period is
  // the shortest period).
  const auto start = std::chrono::steady_clock::now();
  if (start < map_hold_until_) return;
  const ros::Time now = ros::Time::now();
  const nav_msgs::OccupancyGrid m = ros_conv::toOccupancyGrid(e.map(), options_.anchor_frame, now);
  map_pub_.publish(m);
  path_pub_.publish(ros_conv::toPath(e.trajectory(), options_.anchor_frame, now));
  ++map_updates_;
  const auto took = std::chrono::steady_clock::now() - start;
  map_build_s_ = std::chrono::duration<double>(took).count();
  map_hold_until_ = start + 10 * took;
}

bool SlamRos::save(const std::string& dir, std::string* message) {
  std::lock_guard<std::mutex> lock(mutex_);
  const slam::SlamEngine& e = pipeline_->engine();
  std::string err;
  if (!slam::writeMap(e.map(), dir + "/map.pgm", dir + "/map.yaml", &err) ||
      !slam::writeTum(dir + "/trajectory.tum", e.trajectory(), &err)) {
    *message = err;
    return false;
  }
  e.saveGraph(dir + "/graph.graph");
  *message = "saved map.pgm, map.yaml, trajectory.tum, graph.graph in " + dir;
  return true;
}

bool SlamRos::onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::string dir = options_.output_dir.empty() ? std::string(".") : options_.output_dir;
  res.success = save(dir, &res.message);
  return true;
}

void SlamRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& c = pipeline_->counters();
  const auto st = pipeline_->engine().stats();
  s.add("scans in", c.scans_in);
  s.add("scans used", c.scans_used);
  for (const auto& d : c.dropped) s.add("scans dropped: " + d.first, d.second);
  s.add("odometry in", c.odometry_in);
  s.add("resets (time went backwards)", c.resets);
  s.add("nodes", st.nodes);
  s.add("edges", st.edges);
  s.add("loop closures", st.loop_closures);
  // Say why: per decider, candidate constraints tried, accepted, rejected by gate.
  for (const auto& d : st.decisions)
    for (const auto& c : d.second) {
      const std::string& k = c.first;
      const std::string what = k.rfind("rejected_by_", 0) == 0 ? "rejected by " + k.substr(12) : k;
      s.add(d.first + " candidates " + what, c.second);
    }
  if (st.decisions.count("CRadarNRD")) {
    s.add("odometry yaw noise in use (deg/sqrt(m))", st.odom_yaw_noise_deg_per_sqrt_m);
    s.add("odometry xy noise in use (m per m)", st.odom_xy_noise_per_m);
    s.add("odometry noise estimated from (matches)", st.odom_noise_samples);
    s.add("odometry edges raised to the messages' covariance", st.odom_message_covariance_nodes);
  }
  s.add("map updates", map_updates_);
  s.add("last map build (ms)", 1e3 * map_build_s_);
  s.add("processing time per scan (ms)", c.scans_used ? 1e3 * processing_s_ / double(c.scans_used) : 0.0);
  s.add("last event", last_event_);
  if (c.scans_used == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no scan processed yet");
  else if (!c.dropped.empty())
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some scans dropped");
  else
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
