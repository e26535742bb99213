#include "radar_slam/ros/aggregator_ros.h"

#include "radar_slam/package_paths.h"

#include "radar_slam/can/candump_source.h"
#include "radar_slam/can/socketcan_source.h"
#include "radar_slam/ros/conversions.h"

namespace radar_slam {

AggregatorRosOptions AggregatorRosOptions::fromParams(const ros::NodeHandle& pnh) {
  AggregatorRosOptions o;
  o.config = configDir() + "/tuktuk.yaml";
  pnh.param("config", o.config, o.config);
  pnh.param("candump_file", o.candump_file, o.candump_file);
  pnh.param("realtime", o.realtime, o.realtime);
  pnh.param("replay_rate", o.replay_rate, o.replay_rate);
  pnh.param("restamp", o.restamp, o.restamp);
  pnh.param("fd_frames", o.fd_frames, o.fd_frames);
  pnh.param("publish_static_tf", o.publish_static_tf, o.publish_static_tf);
  pnh.param("speed_sigma", o.speed_sigma, o.speed_sigma);
  pnh.param("yaw_rate_sigma", o.yaw_rate_sigma, o.yaw_rate_sigma);
  pnh.param("shutdown_at_end", o.shutdown_at_end, o.shutdown_at_end);
  pnh.param("loop", o.loop, o.loop);
  if (!(o.replay_rate > 0.0)) throw std::runtime_error("~replay_rate must be > 0");
  if (!(o.speed_sigma > 0.0)) throw std::runtime_error("~speed_sigma must be > 0");
  if (!(o.yaw_rate_sigma > 0.0)) throw std::runtime_error("~yaw_rate_sigma must be > 0");
  return o;
}

std::vector<ParamDoc> AggregatorRosOptions::docs() {
  const AggregatorRosOptions d;
  return {
      {"config", "config/tuktuk.yaml", "", "vehicle configuration (mounting, CAN, sensor ids, latencies, timing, protocol)"},
      {"candump_file", docValue(d.candump_file), "", "replay this candump log instead of live SocketCAN"},
      {"realtime", docValue(d.realtime), "", "pace a replay by the log timestamps"},
      {"replay_rate", docValue(d.replay_rate), "", "replay speed factor"},
      {"loop", docValue(d.loop), "", "start the log again at its end (assembly restarts, stamps keep increasing)"},
      {"restamp", docValue(d.restamp), "", "replay: shift log times so the first frame is now"},
      {"interfaces", "from the config", "", "live: CAN interfaces to open"},
      {"fd_frames", docValue(d.fd_frames), "", "live: enable CAN FD on the sockets"},
      {"publish_static_tf", docValue(d.publish_static_tf), "", "publish base_link -> radar_*"},
      {"speed_sigma", docValue(d.speed_sigma), "m/s", "vehicle/twist speed standard deviation"},
      {"yaw_rate_sigma", docValue(d.yaw_rate_sigma), "rad/s", "vehicle/twist yaw-rate standard deviation"},
      {"shutdown_at_end", docValue(d.shutdown_at_end), "", "shut the node down when a replay ends"},
  };
}

AggregatorRos::AggregatorRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), options_(AggregatorRosOptions::fromParams(pnh)), updater_(nh, pnh) {
  config_ = loadVehicleConfig(options_.config);
  protocol_ = std::make_unique<can::RadarProtocol>(can::RadarProtocol::load(config_.dbc_file, config_.mapping_file));
  aggregator_ = std::make_unique<Aggregator>(config_, *protocol_, AggregatorOptions::fromConfig(config_));
  aggregator_->setRejectHook([this](Reject why, const can::Received& r, const std::string& detail) {
    std::string where = r.iface;
    if (auto* f = dynamic_cast<can::CandumpSource*>(source_.get()))
      where = options_.candump_file + ":" + std::to_string(f->lineNumber());
    last_reject_ = where + ": " + rejectName(why) + (detail.empty() ? "" : " (" + detail + ")");
    if (why != Reject::kUnknownId) ROS_WARN_THROTTLE(5.0, "radar frame rejected: %s", last_reject_.c_str());
  });

  if (!options_.candump_file.empty()) {
    can::CandumpSourceOptions so;
    so.path = options_.candump_file;
    so.realtime = options_.realtime;
    so.rate = options_.replay_rate;
    source_ = std::make_unique<can::CandumpSource>(so);
  } else {
    can::SocketCanOptions so;
    std::vector<std::string> ifaces;
    for (const auto& u : config_.units)
      if (std::find(ifaces.begin(), ifaces.end(), u.can_interface) == ifaces.end()) ifaces.push_back(u.can_interface);
    pnh_.param("interfaces", ifaces, ifaces);
    so.interfaces = ifaces;
    so.fd_frames = options_.fd_frames;
    source_ = std::make_unique<can::SocketCanSource>(so);
    options_.restamp = false;  // kernel timestamps are already wall time
  }

  points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("radar/points", 10);
  detections_pub_ = nh_.advertise<radar_slam::RadarDetectionArray>("radar/detections", 40);
  twist_pub_ = nh_.advertise<geometry_msgs::TwistWithCovarianceStamped>("vehicle/twist", 50);

  updater_.setHardwareID("radar_slam can_aggregator: " + source_->describe());
  updater_.add("CAN aggregator", this, &AggregatorRos::diagnose);
  for (size_t i = 0; i < config_.units.size(); ++i) {
    updater_.add("Radar " + config_.units[i].name,
                 [this, i](diagnostic_updater::DiagnosticStatusWrapper& s) { diagnoseUnit(i, s); });
  }
  last_cycles_.assign(config_.units.size(), 0);
  unit_rate_.assign(config_.units.size(), 0.0);
  last_diag_ = ros::WallTime::now();
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });

  if (options_.publish_static_tf && options_.candump_file.empty())
    static_tf_.sendTransform(ros_conv::radarStaticTransforms(config_, ros::Time::now().toSec()));

  ROS_INFO("can_aggregator: %zu radar units from %s, reading %s", config_.units.size(), options_.config.c_str(),
           source_->describe().c_str());
  thread_ = std::thread(&AggregatorRos::run, this);
}

AggregatorRos::~AggregatorRos() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

ros::Time AggregatorRos::stampOf(Time t) const { return ros_conv::toRos(t + time_offset_); }

void AggregatorRos::run() {
  Aggregator::Output out;
  can::Received r;
  ros::WallTime last_frame_wall = ros::WallTime::now();
  while (!stop_ && ros::ok()) {
    const auto st = source_->read(r, 0.05);
    std::lock_guard<std::mutex> lock(mutex_);
    if (st == can::FrameSource::Result::kFrame) {
      if (!offset_set_) {
        offset_set_ = true;
        if (options_.restamp) time_offset_ = ros::Time::now().toSec() - can::toSeconds(r.stamp_us);
        if (options_.publish_static_tf && !options_.candump_file.empty())
          static_tf_.sendTransform(
              ros_conv::radarStaticTransforms(config_, can::toSeconds(r.stamp_us) + time_offset_));
      }
      aggregator_->push(r, out);
      last_frame_wall = ros::WallTime::now();
    } else if (st == can::FrameSource::Result::kBadInput) {
      ++source_errors_;
      last_reject_ = source_->lastError();
      ROS_WARN_THROTTLE(5.0, "%s", last_reject_.c_str());
    } else if (st == can::FrameSource::Result::kEnd) {
      aggregator_->finish(out);
      publish(out);
      if (options_.loop) {
        can::CandumpSourceOptions so;
        so.path = options_.candump_file;
        so.realtime = options_.realtime;
        so.rate = options_.replay_rate;
        source_ = std::make_unique<can::CandumpSource>(so);
        aggregator_->restart();
        offset_set_ = false;  // the next first frame maps to "now" again
        continue;
      }
      ended_ = true;
      ROS_INFO("can_aggregator: end of %s (%lu frames, %lu clouds)", options_.candump_file.c_str(),
               static_cast<unsigned long>(aggregator_->stats().frames),
               static_cast<unsigned long>(aggregator_->stats().clouds));
      if (options_.shutdown_at_end) ros::requestShutdown();
      return;
    } else if (aggregator_->lastStamp() >= 0.0) {
      // The bus is quiet: close what is due by the time that has passed.
      aggregator_->flush(aggregator_->lastStamp() + (ros::WallTime::now() - last_frame_wall).toSec(), out);
    }
    publish(out);
  }
}

void AggregatorRos::publish(Aggregator::Output& out) {
  if (!out.clouds.empty() && points_pub_.getNumSubscribers() > 0) {
    for (const auto& c : out.clouds) {
      auto m = ros_conv::toPointCloud2(c, config_.base_frame);
      m.header.stamp = stampOf(c.stamp);
      points_pub_.publish(m);
    }
  }
  if (!out.cycles.empty() && detections_pub_.getNumSubscribers() > 0) {
    for (const auto& c : out.cycles) {
      const UnitConfig* u = config_.unitByIndex(c.unit);
      if (!u) continue;
      auto m = ros_conv::toDetectionArray(c, *u);
      m.header.stamp = stampOf(c.meas_time);
      for (auto& d : m.detections) d.stamp = m.header.stamp;
      detections_pub_.publish(m);
    }
  }
  for (const auto& t : out.twists) {
    auto m = ros_conv::toTwist(t, config_.base_frame, options_.speed_sigma, options_.yaw_rate_sigma);
    m.header.stamp = stampOf(t.stamp);
    twist_pub_.publish(m);
  }
  out.clear();
}

void AggregatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& st = aggregator_->stats();
  s.add("source", source_->describe());
  for (const auto& kv : source_->counters()) s.add("source " + kv.first, kv.second);
  s.add("source errors", source_errors_);
  s.add("frames", st.frames);
  s.add("clouds", st.clouds);
  s.add("twists", st.twists);
  s.add("resets (time jumped back)", st.resets);
  uint64_t rejected = 0;
  for (size_t i = 0; i < kRejectCount; ++i) {
    s.add(std::string("rejected ") + rejectName(static_cast<Reject>(i)), st.rejected[i]);
    if (static_cast<Reject>(i) != Reject::kUnknownId) rejected += st.rejected[i];
  }
  s.add("last rejection", last_reject_);
  if (ended_) {
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "replay finished");
  } else if (st.frames == 0) {
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no CAN frames yet");
  } else if (rejected > 0 || source_errors_ > 0) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu frames rejected", static_cast<unsigned long>(rejected));
  } else {
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
}

void AggregatorRos::diagnoseUnit(size_t i, diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& us = aggregator_->stats().units[i];
  const ros::WallTime now = ros::WallTime::now();
  const double dt = (now - last_diag_).toSec();
  if (dt > 0.5 && i == 0) last_diag_ = now;
  if (dt > 0.5 || unit_rate_[i] == 0.0) {
    unit_rate_[i] = dt > 0 ? static_cast<double>(us.cycles - last_cycles_[i]) / std::max(dt, 1e-3) : 0.0;
    last_cycles_[i] = us.cycles;
  }
  const auto& u = config_.units[i];
  s.add("frame_id", u.frame_id);
  s.add("interface", u.can_interface);
  s.add("sensor id", u.sensor_id);
  s.add("cycle rate (Hz)", unit_rate_[i]);
  s.add("cycles", us.cycles);
  s.add("short cycles", us.short_cycles);
  s.add("detections", us.detections);
  s.add("detections per cycle", us.cycles ? static_cast<double>(us.detections) / us.cycles : 0.0);
  s.add("clouds without this unit", us.missing_in_cloud);
  for (size_t k = 0; k < kRejectCount; ++k)
    if (us.rejected[k]) s.add(std::string("rejected ") + rejectName(static_cast<Reject>(k)), us.rejected[k]);
  const double since = aggregator_->lastStamp() - us.last_cycle;
  if (us.cycles == 0) {
    s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "silent: no cycle received");
  } else if (!ended_ && since > config_.aggregation.silent_after) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "silent for %.1f s", since);
  } else if (us.short_cycles > 0) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu short cycles",
               static_cast<unsigned long>(us.short_cycles));
  } else {
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
}

}  // namespace radar_slam
