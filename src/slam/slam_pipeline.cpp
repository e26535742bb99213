#include "radar_slam/slam/slam_pipeline.h"

#include "radar_slam/slam/slam_options.h"

#include <cmath>
#include <sstream>

namespace radar_slam {
namespace slam {

namespace {
void inRange(const char* name, double v, double lo, double hi, const char* unit, bool lo_open = false) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (ok) return;
  std::ostringstream s;
  s << name << ": must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]" << (*unit ? " " : "") << unit
    << ", got " << v;
  throw SlamConfigError(s.str());
}
}  // namespace

void validateSlamOptions(const SlamOptions& o) {
  // The keys' bounds are in slamOptionsTable(): map_resolution 1e-5 once made
  // MRPT's grid segfault at the end of a run, 0 threw a multi-line MRPT error.
  try {
    validate(o);
  } catch (const OptionError& e) {
    throw SlamConfigError(e.what());
  }
  inRange("odom_keep", o.pipeline.odom_keep, 0.0, 3600.0, "s", true);
  if (o.pipeline.max_pending < 1 || o.pipeline.max_pending > 100000)
    throw SlamConfigError("max_pending: must be in [1, 100000] scans, got " + std::to_string(o.pipeline.max_pending));
}

SlamPipeline::SlamPipeline(const SlamOptions& options)
    : options_((validateSlamOptions(options), options)),
      engine_(new SlamEngine(options.engine)),
      odom_(options.pipeline.odom_keep),
      yaw_var_(options.pipeline.odom_keep) {}

SlamPipeline::~SlamPipeline() = default;

void SlamPipeline::reset(const std::string& why) {
  if (reset_hook_ && engine_) reset_hook_(*engine_, why);
  engine_.reset();  // the MRPT engine first: its deciders hold the graph
  engine_.reset(new SlamEngine(options_.engine));
  odom_.clear();
  yaw_var_.clear();
  counters_.dropped["reset"] += pending_.size();
  pending_.clear();
  last_scan_stamp_ = -1e300;
  last_reset_ = why;
  ++counters_.resets;
}

bool SlamPipeline::addOdometry(Time t, const Pose2D& p, double yaw_variance) {
  ++counters_.odometry_in;
  bool was_reset = false;
  if (!odom_.empty() && t < odom_.latest()) {
    reset("odometry time went backwards from " + std::to_string(odom_.latest()) + " to " + std::to_string(t));
    was_reset = true;
  }
  odom_.add(t, p);  // an equal time is a duplicate and ignored
  if (yaw_variance >= 0.0 && std::isfinite(yaw_variance)) yaw_var_.add(t, Pose2D{yaw_variance, 0.0, 0.0});
  return was_reset;
}

bool SlamPipeline::addScan(const Scan& s, const Pose2D& scan_in_base, Time now) {
  ++counters_.scans_in;
  bool was_reset = false;
  const Time newest = pending_.empty() ? last_scan_stamp_ : pending_.back().scan.stamp;
  if (s.stamp < newest) {
    reset("scan time went backwards from " + std::to_string(newest) + " to " + std::to_string(s.stamp));
    was_reset = true;
  } else if (s.stamp == newest) {
    drop("duplicate_stamp");
    return false;
  }
  pending_.push_back({s, scan_in_base, now});
  while (pending_.size() > options_.pipeline.max_pending) {
    pending_.pop_front();
    drop("queue_full");
  }
  return was_reset;
}

size_t SlamPipeline::process(Time now) {
  size_t fed = 0;
  while (!pending_.empty()) {
    Pending& p = pending_.front();
    UniformScan u;
    DeskewResult r = convertScan(p.scan, odom_, p.scan_in_base, options_.deskew, &u);
    Pose2D at_stamp;
    if (r == DeskewResult::kOk && !odom_.at(p.scan.stamp, at_stamp)) {
      // timing-blind mode still needs the odometry at the stamp for the action
      r = (odom_.empty() || odom_.latest() < p.scan.stamp) ? DeskewResult::kOdometryNotYet
                                                           : DeskewResult::kOdometryTooOld;
    }
    if (r == DeskewResult::kOdometryNotYet) {
      if (now - p.arrival <= options_.pipeline.odom_wait_tolerance) break;  // wait
      drop("odometry_timeout");
    } else if (r != DeskewResult::kOk) {
      drop(toString(r));
    } else {
      Pose2D var;
      engine_->addScan(u, at_stamp, yaw_var_.at(p.scan.stamp, var) ? var.x : -1.0);
      last_scan_stamp_ = p.scan.stamp;
      ++counters_.scans_used;
      ++fed;
    }
    pending_.pop_front();
  }
  return fed;
}

void SlamPipeline::finish() {
  process(1e300);  // everything still waiting is either covered now or dropped
  engine_->finish();
}

}  // namespace slam
}  // namespace radar_slam
