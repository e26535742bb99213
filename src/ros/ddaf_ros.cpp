#include "radar_slam/ros/ddaf_ros.h"

#include <cstdio>

#include "radar_slam/package_paths.h"

#include "radar_slam/ros/conversions.h"
#include "radar_slam/ros/param_reader.h"
#include "radar_slam/ros/tf_pose_lookup.h"

namespace radar_slam {

namespace {

// The dynamic_reconfigure fields are keys of the converter's table of the same
// name (test_options checks their bounds and defaults agree): copied by name.
template <class V>
const radar_slam::DdafConfig::ParamDescription<V>* described(
    const radar_slam::DdafConfig::AbstractParamDescriptionConstPtr& d) {
  return dynamic_cast<const radar_slam::DdafConfig::ParamDescription<V>*>(d.get());
}

const OptionTable<ConverterOptions>::Key& keyOf(const std::string& field) {
  const auto* k = ConverterOptions::table().find(field);
  if (!k) throw std::logic_error("cfg/Ddaf.cfg field '" + field + "' is not a converter option");
  return *k;
}

}  // namespace

void toReconfigure(const ConverterOptions& o, radar_slam::DdafConfig& cfg) {
  ConverterOptions m = o;
  for (const auto& d : radar_slam::DdafConfig::__getParamDescriptions__()) {
    const auto& k = keyOf(d->name);
    if (const auto* p = described<double>(d)) cfg.*(p->field) = k.real(m);
    else if (const auto* p = described<int>(d)) cfg.*(p->field) = k.integer(m);
    else throw std::logic_error("cfg/Ddaf.cfg field '" + d->name + "': only double and int fields are handled");
  }
}

void fromReconfigure(const radar_slam::DdafConfig& cfg, ConverterOptions& o) {
  for (const auto& d : radar_slam::DdafConfig::__getParamDescriptions__()) {
    const auto& k = keyOf(d->name);
    if (const auto* p = described<double>(d)) k.real(o) = cfg.*(p->field);
    else if (const auto* p = described<int>(d)) k.integer(o) = cfg.*(p->field);
    else throw std::logic_error("cfg/Ddaf.cfg field '" + d->name + "': only double and int fields are handled");
  }
}

const OptionTable<DdafRosOptions>& DdafRosOptions::table() {
  using O = DdafRosOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.include(ConverterOptions::table(), [](O& o) -> ConverterOptions& { return o.converter; });
    t.shownAs("scan_time", "1 / aggregation.rate");  // of ~config, unless given
    t.text("odom_frame", [](O& o) -> std::string& { return o.odom_frame; }, "odometry frame");
    t.text("base_frame", [](O& o) -> std::string& { return o.base_frame; }, "scan frame");
    t.real("tf_tolerance", [](O& o) -> double& { return o.tf_tolerance; }, 0.0, 10.0, "s",
           "how long a cloud waits for tf before it is dropped");
    t.flag("lazy", [](O& o) -> bool& { return o.lazy; },
           "subscribe to radar/points only while scan or ddaf/points has subscribers");
    t.flag("publish_points", [](O& o) -> bool& { return o.publish_points; }, "publish ddaf/points");
    const auto doppler = [](O& o) -> DopplerFilterOptions& { return o.doppler; };
    t.includeKey(DopplerFilterOptions::table(), "enabled", doppler, "doppler_filter");
    t.includeKey(DopplerFilterOptions::table(), "max_residual", doppler, "doppler_max_residual");
    t.text("config", [](O& o) -> std::string& { return o.config; },
           "vehicle configuration: the units' mounting (doppler_filter) and the aggregation cycle (scan_time)")
        .shownAs("config/tuktuk.yaml");
    return t;
  }();
  return t;
}

DdafRosOptions DdafRosOptions::fromParams(const ros::NodeHandle& pnh) {
  DdafRosOptions o;
  o.config = configDir() + "/tuktuk.yaml";
  table().read(o, RosParamReader{pnh});
  // The publish period is the configured aggregation cycle unless ~scan_time is given.
  if (!pnh.hasParam("scan_time")) o.converter.scan_time = 1.0 / loadVehicleConfig(o.config).aggregation.rate;
  o.converter.validate();
  table().checkBounds(o);
  return o;
}

std::vector<ParamDoc> DdafRosOptions::docs() { return table().docs(); }

DdafRos::DdafRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh),
      pnh_(pnh),
      options_(DdafRosOptions::fromParams(pnh)),
      converter_(std::make_unique<ScanConverter>(options_.converter)),
      tf_buffer_(ros::Duration(15.0)),
      tf_listener_(tf_buffer_, nh),
      reconfigure_(reconfigure_mutex_, pnh),
      updater_(nh, pnh),
      pending_(options_.tf_tolerance) {
  if (options_.doppler.enabled)
    doppler_ = std::make_unique<DopplerFilter>(EgoMotionEstimator::mountsOf(loadVehicleConfig(options_.config)),
                                               options_.doppler);
  auto cb = [this](const ros::SingleSubscriberPublisher&) { connectCb(); };
  scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10, cb, cb);
  points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("ddaf/points", 10, cb, cb);
  // Seed dynamic_reconfigure with the values in use, then listen.
  radar_slam::DdafConfig cfg;
  toReconfigure(options_.converter, cfg);
  {
    boost::recursive_mutex::scoped_lock lock(reconfigure_mutex_);
    reconfigure_.updateConfig(cfg);
  }
  reconfigure_.setCallback([this](radar_slam::DdafConfig& c, uint32_t level) { onReconfigure(c, level); });
  retry_timer_ = nh_.createTimer(ros::Duration(0.01), [this](const ros::TimerEvent&) { processPending(); });
  updater_.setHardwareID("radar_slam " + options_.converter.converterName() + " converter");
  updater_.add("Radar to LaserScan (" + options_.converter.converterName() + ")", this, &DdafRos::diagnose);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
  rate_t0_ = ros::WallTime::now();
  connectCb();
  ROS_INFO("ddaf: %s converter, %d beams, %s timing, buffer %d", options_.converter.converterName().c_str(),
           options_.converter.beams(), options_.converter.timingName().c_str(), options_.converter.buffer_size);
}

DdafRos::~DdafRos() {
  // The run's books on stderr (rosout may be gone at shutdown), the first
  // link of the chain aggregator -> ddaf -> mrpt_graphslam.
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const CloudQueueStats& q = pending_.stats();
  std::fprintf(stderr,
               "ddaf: clouds received %lu, lost in subscriber queue %lu, dropped: no tf %lu, unreadable %lu; "
               "scans published %lu (%lu with no subscriber)\n",
               static_cast<unsigned long>(received_), static_cast<unsigned long>(cloud_seq_.total()),
               static_cast<unsigned long>(q.dropped_waiting + q.dropped_no_odometry),
               static_cast<unsigned long>(bad_clouds_), static_cast<unsigned long>(q.scans),
               static_cast<unsigned long>(scans_unheard_));
}

void DdafRos::connectCb() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const bool wanted = !options_.lazy || scan_pub_.getNumSubscribers() > 0 || points_pub_.getNumSubscribers() > 0;
  if (wanted && !sub_) {
    sub_ = nh_.subscribe("radar/points", 20, &DdafRos::onCloud, this);
  } else if (!wanted && sub_) {
    sub_.shutdown();
    pending_.clear();
  }
}

void DdafRos::onReconfigure(radar_slam::DdafConfig& cfg, uint32_t) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  ConverterOptions o = options_.converter;
  fromReconfigure(cfg, o);
  try {
    auto c = std::make_unique<ScanConverter>(o);
    converter_ = std::move(c);
    options_.converter = o;
    ROS_INFO("ddaf: reconfigured (buffer %d, %.2f deg, %.2f m bins, %.1f m, lnib %d); buffer restarts", o.buffer_size,
             o.angular_resolution, o.bin_length, o.max_range, o.lnib);
  } catch (const std::invalid_argument& e) {
    last_problem_ = std::string("reconfigure refused: ") + e.what();
    ROS_ERROR("ddaf: %s", last_problem_.c_str());
    toReconfigure(options_.converter, cfg);  // report what stays in use
  }
}

void DdafRos::onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  ++received_;
  // Clouds the subscriber queue discarded while we were busy leave a gap in
  // the aggregator's sequence numbers.
  if (const uint64_t lost = cloud_seq_.observe(msg->header.seq)) {
    last_problem_ = std::to_string(lost) + " cloud(s) lost in the subscriber queue (processing behind the input)";
    ROS_WARN_THROTTLE(5.0, "ddaf: %s", last_problem_.c_str());
  }
  Cloud c;
  ros_conv::CloudReadStats st;
  std::string err;
  if (msg->header.frame_id != options_.base_frame) {
    ++bad_clouds_;
    last_problem_ = "cloud in frame '" + msg->header.frame_id + "', expected '" + options_.base_frame + "'";
    ROS_WARN_THROTTLE(5.0, "ddaf: %s: dropped", last_problem_.c_str());
    return;
  }
  if (!ros_conv::fromPointCloud2(*msg, c, st, &err)) {
    ++bad_clouds_;
    last_problem_ = "radar/points: " + err;
    ROS_WARN_THROTTLE(5.0, "ddaf: %s", last_problem_.c_str());
    return;
  }
  non_finite_ += st.non_finite;
  t_out_of_range_ += st.t_out_of_range;
  if (st.t_out_of_range) {
    last_problem_ = "radar/points: " + std::to_string(st.t_out_of_range) + " points with t outside [0, " +
                    std::to_string(ros_conv::kMaxPointTime) + "] s dropped";
    ROS_WARN_THROTTLE(5.0, "ddaf: %s", last_problem_.c_str());
  }
  if (!st.has_t) {
    ++no_t_clouds_;
    if (!warned_no_t_) {
      warned_no_t_ = true;
      ROS_WARN("ddaf: radar/points has no 't' field: every point is taken as measured at the cloud stamp");
    }
  }
  if (doppler_) doppler_->apply(c);  // ghost rejection before the converter (counted by the filter)
  if (!pending_.push(std::move(c))) ROS_WARN("ddaf: time went backwards (a looping replay?): buffer cleared");
  processPending();
}

void DdafRos::processPending() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const TfPoseLookup odom(tf_buffer_, options_.odom_frame, options_.base_frame);
  // The policy (wait, drop, reset) is CloudQueue's; here it is published and said.
  pending_.process(*converter_, odom, ros_conv::fromRos(ros::Time::now()),
                   [&](CloudQueue::Event e, const ScanOutput& out) {
                     using E = CloudQueue::Event;
                     if (e == E::kDroppedWaiting) {
                       last_problem_ = "no tf " + options_.odom_frame + " -> " + options_.base_frame + " within " +
                                       std::to_string(options_.tf_tolerance) + " s of a cloud: dropped";
                       ROS_WARN_THROTTLE(5.0, "ddaf: %s", last_problem_.c_str());
                     } else if (e == E::kDroppedNoOdometry) {
                       last_problem_ = "no tf " + options_.odom_frame + " -> " + options_.base_frame +
                                       " at the cloud's times (" + odom.lastError() + "): dropped";
                       ROS_WARN_THROTTLE(5.0, "ddaf: %s", last_problem_.c_str());
                     } else if (e == E::kScan) {
                       if (scan_pub_.getNumSubscribers() == 0) ++scans_unheard_;
                       scan_pub_.publish(ros_conv::toLaserScan(out.scan, options_.base_frame));
                       if (options_.publish_points && points_pub_.getNumSubscribers() > 0)
                         points_pub_.publish(
                             ros_conv::beamPointsToPointCloud2(out.points, out.scan.stamp, options_.odom_frame));
                     }
                   });
}

void DdafRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& s) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const ros::WallTime now = ros::WallTime::now();
  const double dt = (now - rate_t0_).toSec();
  if (dt > 0.5) {
    rate_ = static_cast<double>(pending_.stats().scans - rate_n0_) / dt;
    rate_n0_ = pending_.stats().scans;
    rate_t0_ = now;
  }
  const auto& st = converter_->stats();
  s.add("converter", options_.converter.converterName());
  if (doppler_) {
    const DopplerFilterStats& d = doppler_->stats();
    s.add("doppler: kept", d.kept);
    s.add("doppler: dropped inconsistent", d.dropped_inconsistent);
    s.add("doppler: kept unjudged (no ego-motion)", d.kept_unjudged);
    s.add("doppler: clouds without ego-motion", d.clouds_unjudged);
  }
  s.add("scan timing", options_.converter.timingName());
  s.add("buffer fill", std::to_string(converter_->bufferFill()) + " / " + std::to_string(options_.converter.buffer_size));
  s.add("clouds received", received_);
  s.add("clouds lost in subscriber queue", cloud_seq_.total());
  const CloudQueueStats& q = pending_.stats();
  s.add("clouds waiting for tf", pending_.size());
  s.add("tf waits", q.waits);
  s.add("clouds dropped: no tf", q.dropped_waiting + q.dropped_no_odometry);
  s.add("clouds dropped: unreadable", bad_clouds_);
  s.add("clouds without t field", no_t_clouds_);
  s.add("non-finite points dropped", non_finite_ + st.non_finite);
  s.add("detections below min_rcs (not binned)", st.below_min_rcs);
  s.add("points dropped: t out of range", t_out_of_range_);
  s.add("time resets", q.time_resets);
  s.add("scans published", q.scans);
  s.add("scans published with no subscriber", scans_unheard_);
  s.add("output rate (Hz)", rate_);
  s.add("valid beams per scan", st.scans ? static_cast<double>(st.beams_valid) / st.scans : 0.0);
  s.add("last problem", last_problem_);
  if (received_ == 0)
    s.summary(diagnostic_msgs::DiagnosticStatus::WARN, sub_ ? "no radar/points yet" : "idle (lazy: no subscribers)");
  else if (q.dropped_waiting + q.dropped_no_odometry > 0 || bad_clouds_ > 0 || cloud_seq_.total() > 0)
    s.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%lu clouds dropped, %lu lost in the subscriber queue",
               static_cast<unsigned long>(q.dropped_waiting + q.dropped_no_odometry + bad_clouds_),
               static_cast<unsigned long>(cloud_seq_.total()));
  else
    s.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
}

}  // namespace radar_slam
