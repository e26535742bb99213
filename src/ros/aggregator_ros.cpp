#include "radar_slam/ros/aggregator_ros.h"

#include <cstdio>

#include <net/if.h>

#include "radar_slam/package_paths.h"

#include "radar_slam/can/candump_source.h"
#include "radar_slam/can/socketcan_source.h"
#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"

namespace radar_slam {

const OptionTable<AggregatorRosOptions>& AggregatorRosOptions::table() {
  using O = AggregatorRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    const bool open = true;  // the lower bound itself excluded
    t.text("config", [](O& o) -> std::string& { return o.config; },
           "vehicle configuration (mounting, CAN, sensor ids, latencies, timing, protocol)")
        .shownAs("config/tuktuk.yaml");
    t.text("candump_file", [](O& o) -> std::string& { return o.candump_file; },
           "replay this candump log instead of live SocketCAN");
    t.flag("realtime", [](O& o) -> bool& { return o.realtime; }, "pace a replay by the log timestamps");
    t.real("replay_rate", [](O& o) -> double& { return o.replay_rate; }, 0.0, 1000.0, "", "replay speed factor",
           false, open);
    t.flag("loop", [](O& o) -> bool& { return o.loop; },
           "start the log again at its end (assembly restarts, stamps keep increasing)");
    t.flag("restamp", [](O& o) -> bool& { return o.restamp; }, "replay: shift log times so the first frame is now");
    t.flag("fd_frames", [](O& o) -> bool& { return o.fd_frames; }, "live: enable CAN FD on the sockets");
    t.real("reconnect_min", [](O& o) -> double& { return o.reconnect_min; }, 0.0, 60.0, "s",
           "live: first retry after a CAN interface went down (then doubling)", false, open);
    t.real("reconnect_max", [](O& o) -> double& { return o.reconnect_max; }, 0.0, 600.0, "s",
           "live: longest wait between retries to reopen a CAN interface (not below reconnect_min)", false, open);
    t.flag("publish_static_tf", [](O& o) -> bool& { return o.publish_static_tf; }, "publish base_link -> radar_*");
    t.real("speed_sigma", [](O& o) -> double& { return o.speed_sigma; }, 0.0, 100.0, "m/s",
           "vehicle/twist speed standard deviation", false, open);
    t.real("yaw_rate_sigma", [](O& o) -> double& { return o.yaw_rate_sigma; }, 0.0, 100.0, "rad/s",
           "vehicle/twist yaw-rate standard deviation", false, open);
    t.flag("shutdown_at_end", [](O& o) -> bool& { return o.shutdown_at_end; }, "shut the node down when a replay ends");
    return t;
  }();
  return t;
}

AggregatorRosOptions AggregatorRosOptions::fromParams(const ros::NodeHandle& pnh) {
  AggregatorRosOptions o;
  o.config = configDir() + "/tuktuk.yaml";
  table().read(o, RosParamReader{pnh});
  table().checkBounds(o);
  if (o.reconnect_max < o.reconnect_min)
    throw OptionError("~reconnect_max: must not be below ~reconnect_min (" + std::to_string(o.reconnect_min) + " s)");
  return o;
}

std::vector<ParamDoc> AggregatorRosOptions::docs() {
  std::vector<ParamDoc> d = table().docs();
  // A list, read where the sockets are opened (its default comes from the configuration).
  d.push_back({"interfaces", "from the config", "", "live: CAN interfaces to open: a list, or one string (\"can0,can1\") as a command line gives it"});
  return d;
}

// The kernel's limit on an interface name, its NUL excluded (IF_NAMESIZE 16).
constexpr size_t kMaxInterfaceName = IF_NAMESIZE - 1;

// ~interfaces as a YAML list (a launch file's rosparam) or one string, as a
// command line gives it ("_interfaces:=can0,can1" or "[can0, can1]").
std::vector<std::string> interfaceList(XmlRpc::XmlRpcValue& v) {
  std::vector<std::string> out;
  auto add = [&](std::string name) {
    if (name.empty()) return;
    if (name.size() > kMaxInterfaceName)
      throw std::runtime_error("parameter 'interfaces': '" + name + "' is longer than a CAN interface name (" +
                               std::to_string(kMaxInterfaceName) + " characters)");
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw std::runtime_error("parameter 'interfaces': '" + name + "' is named twice (every frame would be read twice)");
    out.push_back(name);
  };
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
    std::string name;
    for (char c : static_cast<std::string>(v)) {
      if (c == ',' || c == ' ' || c == '[' || c == ']' || c == '\'' || c == '"') {
        add(name);
        name.clear();
      } else {
        name += c;
      }
    }
    add(name);
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
    for (int i = 0; i < v.size(); ++i) {
      if (v[i].getType() != XmlRpc::XmlRpcValue::TypeString)
        throw std::runtime_error("parameter 'interfaces': element " + std::to_string(i) + " is not a string");
      add(static_cast<std::string>(v[i]));
    }
  } else {
    throw std::runtime_error("parameter 'interfaces': must be a list of CAN interface names or one string");
  }
  if (out.empty()) throw std::runtime_error("parameter 'interfaces': no CAN interface named");
  return out;
}

std::unique_ptr<can::FrameSource> makeFrameSource(const AggregatorRosOptions& o, const VehicleConfig& config,
                                                 const ros::NodeHandle& pnh) {
  if (!o.candump_file.empty()) {
    can::CandumpSourceOptions so;
    so.path = o.candump_file;
    so.realtime = o.realtime;
    so.rate = o.replay_rate;
    return std::make_unique<can::CandumpSource>(so);
  }
  can::SocketCanOptions so;
  std::vector<std::string> ifaces;
  for (const auto& u : config.units)
    if (std::find(ifaces.begin(), ifaces.end(), u.can_interface) == ifaces.end()) ifaces.push_back(u.can_interface);
  XmlRpc::XmlRpcValue v;
  if (pnh.getParam("interfaces", v)) ifaces = interfaceList(v);
  so.interfaces = ifaces;
  so.fd_frames = o.fd_frames;
  so.reconnect_min_s = o.reconnect_min;
  so.reconnect_max_s = o.reconnect_max;
  so.retry_at_start = true;  // an interface not up yet is an ERROR and retried, not a dead node
  return std::make_unique<can::SocketCanSource>(so);
}

AggregatorRos::AggregatorRos(ros::NodeHandle nh, ros::NodeHandle pnh) : AggregatorRos(nh, pnh, nullptr) {}

AggregatorRos::AggregatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, std::unique_ptr<can::FrameSource> source)
    : nh_(nh), pnh_(pnh), options_(AggregatorRosOptions::fromParams(pnh)), updater_(nh, pnh) {
  config_ = loadVehicleConfig(options_.config);
  protocol_ = std::make_unique<can::RadarProtocol>(can::RadarProtocol::load(config_.dbc_file, config_.mapping_file));
  aggregator_ = std::make_unique<Aggregator>(config_, *protocol_);
  source_ = source ? std::move(source) : makeFrameSource(options_, config_, pnh_);
  aggregator_->setRejectHook([this](Reject why, const can::Received& r, const std::string& detail) {
    last_reject_ = source_->where(r) + ": " + rejectName(why) + (detail.empty() ? "" : " (" + detail + ")");
    if (isError(why)) ROS_WARN_THROTTLE(5.0, "radar frame rejected: %s", last_reject_.c_str());
  });
  AggregatorRunnerOptions ro;
  ro.restamp = options_.restamp;  // never for a live bus (its kernel stamps are wall time)
  ro.loop = options_.loop;
  runner_ = std::make_unique<AggregatorRunner>(*aggregator_, *source_, ro);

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
  last_unit_diag_.assign(config_.units.size(), ros::WallTime::now());
  last_object_frames_.assign(config_.units.size(), 0);
  object_mode_recent_.assign(config_.units.size(), false);
  last_diag_ = ros::WallTime::now();
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });

  if (options_.publish_static_tf && source_->liveStamps())
    static_tf_.sendTransform(ros_conv::radarStaticTransforms(config_, ros::Time::now().toSec()));

  ROS_INFO("can_aggregator: %zu radar units from %s, reading %s", config_.units.size(), options_.config.c_str(),
           source_->describe().c_str());
  copySourceState(ros::WallTime::now().toSec());
  thread_ = std::thread(&AggregatorRos::run, this);
}

AggregatorRos::~AggregatorRos() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // The run's books on stderr (rosout may be gone at shutdown).
  std::lock_guard<std::mutex> lock(mutex_);
  const AggregatorStats& s = aggregator_->stats();
  std::string reasons;  // "unknown_id 30210, ..." (ignored ids are counted here too)
  for (size_t r = 0; r < s.rejected.size(); ++r)
    if (s.rejected[r] > 0)
      reasons += std::string(reasons.empty() ? "" : ", ") + rejectName(static_cast<Reject>(r)) + " " +
                 std::to_string(s.rejected[r]);
  // The offset maps every published stamp back to the log's time (a replay
  // evaluated against the log's ground truth).
  std::fprintf(stderr,
               "can_aggregator: frames %lu, used %lu, not used: %s; clouds made %lu, published %lu; stamp offset "
               "%.6f s (published stamp = log time + offset)\n",
               static_cast<unsigned long>(s.frames), static_cast<unsigned long>(s.used),
               reasons.empty() ? "none" : reasons.c_str(), static_cast<unsigned long>(s.clouds),
               static_cast<unsigned long>(clouds_published_), runner_->offset());
}

ros::Time AggregatorRos::stampOf(Time t) const { return ros_conv::toRos(t + runner_->offset()); }

void AggregatorRos::run() {
  // The loop's policy (stamps, quiet bus, looping, the end) is AggregatorRunner's.
  using Step = AggregatorRunner::Step;
  Aggregator::Output out;
  while (!stop_ && ros::ok()) {
    const auto r = runner_->read(0.05);  // without the lock: a paced replay sleeps here
    std::lock_guard<std::mutex> lock(mutex_);
    const uint64_t errors_before = runner_->sourceErrors();
    const double wall = ros::WallTime::now().toSec();
    const Step step = runner_->handle(r, wall, ros::Time::now().toSec(), out);
    if (runner_->sourceErrors() != errors_before) last_reject_ = runner_->lastError();
    if (step != Step::kFrame || wall - source_copied_wall_ > 0.2) copySourceState(wall);
    if (step == Step::kFrame && runner_->firstOfPass() && options_.publish_static_tf && !source_->liveStamps())
      static_tf_.sendTransform(ros_conv::radarStaticTransforms(config_, runner_->lastLogTime() + runner_->offset()));
    if (step == Step::kBadInput) ROS_WARN_THROTTLE(5.0, "%s", last_reject_.c_str());
    if (step == Step::kQuiet && !runner_->sourceDown().empty())
      ROS_ERROR_THROTTLE(10.0, "can_aggregator: %s", runner_->sourceDown().c_str());
    if (step == Step::kEnded && runner_->failed()) ROS_ERROR("can_aggregator: %s", last_reject_.c_str());
    publish(out);
    if (step == Step::kEnded) {
      ended_ = true;
      ROS_INFO("can_aggregator: end of %s (%lu frames, %lu clouds)", source_->describe().c_str(),
               static_cast<unsigned long>(aggregator_->stats().frames),
               static_cast<unsigned long>(aggregator_->stats().clouds));
      if (options_.shutdown_at_end) ros::requestShutdown();
      return;
    }
  }
}

void AggregatorRos::copySourceState(double wall_now) {
  source_text_ = source_->describe();
  source_counters_ = source_->counters();
  source_copied_wall_ = wall_now;
}

void AggregatorRos::publish(Aggregator::Output& out) {
  if (!out.clouds.empty() && points_pub_.getNumSubscribers() > 0) {
    for (const auto& c : out.clouds) {
      auto m = ros_conv::toPointCloud2(c, config_.base_frame);
      m.header.stamp = stampOf(c.stamp);
      points_pub_.publish(m);
      ++clouds_published_;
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
  s.add("source", source_text_);
  for (const auto& kv : source_counters_) s.add("source " + kv.first, kv.second);
  s.add("source errors", runner_->sourceErrors());
  s.add("frames", st.frames);
  s.add("frames used", st.used);
  s.add("frames padded beyond the DBC length (accepted)", st.padded);
  s.add("clouds", st.clouds);
  s.add("twists", st.twists);
  s.add("resets (time jumped back)", st.resets);
  uint64_t errors = 0;
  for (size_t i = 0; i < kRejectCount; ++i) {
    const Reject why = static_cast<Reject>(i);
    s.add(std::string("rejected ") + rejectName(why), st.rejected[i]);
    if (isError(why)) errors += st.rejected[i];
  }
  s.add("last rejection", last_reject_);
  // The warning covers the last window only, so it clears once the bus is clean again.
  const ros::WallTime now = ros::WallTime::now();
  const double dt = (now - last_diag_).toSec();
  if (dt > 0.5) {
    window_errors_ = errors - last_errors_;
    window_source_errors_ = runner_->sourceErrors() - last_source_errors_;
    window_s_ = dt;
    last_errors_ = errors;
    last_source_errors_ = runner_->sourceErrors();
    last_diag_ = now;
  }
  const std::string down = runner_->sourceDown();
  s.add("source down", down.empty() ? "no" : down);
  const AggregatorHealth h =
      aggregatorHealth(ended_, st.frames, window_errors_, window_source_errors_, window_s_, down);
  s.summary(static_cast<unsigned char>(h.level), h.message);
}

namespace {
const char* outputTypeName(int v, int clusters) {
  if (v < 0) return "unknown (no RadarState)";
  if (v == clusters) return "clusters";
  if (v == 1) return "objects";
  if (v == 0) return "none";
  return "other";
}
const char* motionName(int v) {
  switch (v) {
    case 0: return "input ok";
    case 1: return "speed missing";
    case 2: return "yaw rate missing";
    case 3: return "speed and yaw rate missing";
    default: return "unknown";
  }
}
}  // namespace

void AggregatorRos::diagnoseUnit(size_t i, diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& us = aggregator_->stats().units[i];
  const ros::WallTime now = ros::WallTime::now();
  const double dt = (now - last_unit_diag_[i]).toSec();
  const uint64_t objects = us.rejected[static_cast<size_t>(Reject::kObjectList)];
  if (dt > 0.5) {
    unit_rate_[i] = static_cast<double>(us.cycles - last_cycles_[i]) / dt;
    last_cycles_[i] = us.cycles;
    object_mode_recent_[i] = objects > last_object_frames_[i];
    last_object_frames_[i] = objects;
    last_unit_diag_[i] = now;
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
  s.add("sends quality (learned from the bus)", us.sends_quality < 0 ? "not known yet" : us.sends_quality ? "yes" : "no");
  s.add("quality frames", us.quality_frames);
  s.add("cycles missing quality frames", us.cycles_missing_quality);
  s.add("padded frames (accepted)", us.padded_frames);
  s.add("clouds without this unit", us.missing_in_cloud);
  const auto& rs = us.state;
  const bool have_state = us.state_frames > 0;
  s.add("RadarState frames", us.state_frames);
  s.add("output type", outputTypeName(rs.output_type, protocol_->clusterOutputType()));
  if (have_state) {
    s.add("RadarState age (s)", aggregator_->lastStamp() - us.state_stamp);
    s.add("SendQuality", rs.send_quality);
    s.add("SendExtInfo", rs.send_ext_info);
    s.add("max distance (m)", rs.max_distance);
    s.add("sensor id (RadarState)", rs.sensor_id);
    s.add("motion input", motionName(rs.motion_rx));
    s.add("RCS threshold", rs.rcs_threshold == 1 ? "high sensitivity" : rs.rcs_threshold == 0 ? "standard" : "unknown");
  }
  std::string faults;
  auto fault = [&](int v, const char* name) {
    if (v == 1) faults += (faults.empty() ? "" : ", ") + std::string(name);
  };
  fault(rs.persistent_error, "persistent error");
  fault(rs.interference, "interference");
  fault(rs.temperature_error, "temperature error");
  fault(rs.temporary_error, "temporary error");
  fault(rs.voltage_error, "voltage error");
  if (have_state) s.add("faults", faults.empty() ? "none" : faults);
  if (us.version_frames > 0) {
    char v[48];
    std::snprintf(v, sizeof(v), "%d.%d.%d", us.version.major, us.version.minor, us.version.patch);
    s.add("firmware version", v);
  }
  s.add("object list frames", objects);
  for (size_t k = 0; k < kRejectCount; ++k)
    if (us.rejected[k]) s.add(std::string("rejected ") + rejectName(static_cast<Reject>(k)), us.rejected[k]);
  const double since = aggregator_->lastStamp() - us.last_cycle;
  const bool object_mode = (have_state && rs.output_type >= 0 && rs.output_type != protocol_->clusterOutputType()) ||
                           object_mode_recent_[i] || (us.cycles == 0 && objects > 0);
  if (object_mode) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
               "%s sends %s, not the cluster list: run radar_configure --unit %s --output-type clusters "
               "--interface %s --yes (vehicle standing)",
               u.name.c_str(), outputTypeName(rs.output_type, protocol_->clusterOutputType()), u.name.c_str(),
               u.can_interface.c_str());
  } else if (have_state && rs.sensor_id >= 0 && rs.sensor_id != u.sensor_id) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "RadarState says sensor id %d, configured %d", rs.sensor_id,
               u.sensor_id);
  } else if (rs.persistent_error == 1) {
    s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "persistent error reported by the unit");
  } else if (us.cycles == 0) {
    s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "silent: no cycle received");
  } else if (!ended_ && since > config_.aggregation.silent_after) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "silent for %.1f s", since);
  } else if (!faults.empty()) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "unit reports: %s", faults.c_str());
  } else if (have_state && rs.motion_rx > 0) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "unit reports motion input: %s", motionName(rs.motion_rx));
  } else if (us.short_cycles > 0) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu short cycles",
               static_cast<unsigned long>(us.short_cycles));
  } else if (us.cycles_missing_quality > 0) {
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu cycles without all their quality frames%s",
               static_cast<unsigned long>(us.cycles_missing_quality),
               have_state && rs.send_quality == 1 ? " (RadarState says SendQuality on)" : "");
  } else {
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
}

}  // namespace radar_slam
