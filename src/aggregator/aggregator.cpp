#include "radar_slam/aggregator/aggregator.h"

#include <cmath>

namespace radar_slam {

const char* rejectName(Reject r) {
  switch (r) {
    case Reject::kUnknownId: return "unknown_id";
    case Reject::kWrongDlc: return "wrong_dlc";
    case Reject::kOutOfRange: return "signal_out_of_range";
    case Reject::kUnitNotConfigured: return "unit_not_configured";
    case Reject::kWrongInterface: return "wrong_interface";
    case Reject::kNoCycle: return "detection_without_cycle";
    case Reject::kExtraDetection: return "more_detections_than_announced";
    case Reject::kDuplicateDetection: return "duplicate_detection";
    case Reject::kOutOfOrderDetection: return "out_of_order_detection";
    case Reject::kQualityWithoutDetection: return "quality_without_detection";
    case Reject::kYawWithoutSpeed: return "yaw_rate_without_speed";
    case Reject::kTimeBackwards: return "time_backwards";
    case Reject::kCanFrameType: return "wrong_frame_type";
    case Reject::kDuplicateFrame: return "duplicate_frame";
    case Reject::kObjectList: return "object_list_frame";
    case Reject::kVehicleCopyIgnored: return "vehicle_copy_ignored";
    case Reject::kLateQuality: return "quality_after_cycle_closed";
    case Reject::kCount: break;
  }
  return "unknown";
}

bool isError(Reject r) { return r != Reject::kUnknownId && r != Reject::kVehicleCopyIgnored; }

bool isFrameReject(Reject r) { return r != Reject::kTimeBackwards; }

Aggregator::Aggregator(const VehicleConfig& config, const can::RadarProtocol& protocol,
                       const AggregatorOptions& options)
    : config_(config), protocol_(protocol), options_(options) {
  if (!(options_.rate > 0.0)) throw std::invalid_argument("aggregator rate must be > 0");
  if (!(options_.cycle_timeout > 0.0)) throw std::invalid_argument("aggregator cycle_timeout must be > 0");
  open_.resize(config_.units.size());
  stats_.units.resize(config_.units.size());
  pending_has_unit_.assign(config_.units.size(), false);
  for (const auto& u : config_.units) {
    UnitGeom g;
    g.c = std::cos(u.mount.yaw);
    g.s = std::sin(u.mount.yaw);
    g.x = u.mount.x;
    g.y = u.mount.y;
    g.z = u.mount.z;
    geom_.push_back(g);
  }
}

template <class Detail>
void Aggregator::reject(Reject why, int unit_pos, const can::Received& r, const Detail& detail) {
  ++stats_.rejected[static_cast<size_t>(why)];
  if (unit_pos >= 0) ++stats_.units[static_cast<size_t>(unit_pos)].rejected[static_cast<size_t>(why)];
  if (hook_) hook_(why, r, detail());  // the detail is built only when someone listens
}

int Aggregator::unitPosition(const can::Received& r, int sensor_id) {
  int other_iface = -1;
  for (size_t i = 0; i < config_.units.size(); ++i) {
    const auto& u = config_.units[i];
    if (u.sensor_id != sensor_id) continue;
    if (u.can_interface == r.iface) return static_cast<int>(i);
    other_iface = static_cast<int>(i);
  }
  char id[16];
  std::snprintf(id, sizeof(id), "0x%03X", r.frame.id);
  if (other_iface >= 0) {
    reject(Reject::kWrongInterface, other_iface, r, [&] {
      return std::string("CAN id ") + id + " (sensor " + std::to_string(sensor_id) + ") on " + r.iface + ", unit " +
             config_.units[static_cast<size_t>(other_iface)].name + " is configured on " +
             config_.units[static_cast<size_t>(other_iface)].can_interface;
    });
  } else {
    reject(Reject::kUnitNotConfigured, -1, r, [&] {
      return std::string("CAN id ") + id + ": sensor id " + std::to_string(sensor_id) + " on " + r.iface +
             " is not a configured unit";
    });
  }
  return -1;
}

void Aggregator::rejectHeldQuality(int pos, const char* why) {
  const OpenCycle& oc = open_[static_cast<size_t>(pos)];
  for (size_t k = 0; k < oc.early_quality.size(); ++k)
    reject(Reject::kQualityWithoutDetection, pos, oc.early_frames[k], [&] {
      return config_.units[static_cast<size_t>(pos)].name + " quality for detection id " +
             std::to_string(oc.early_quality[k].id) + why;
    });
}

void Aggregator::reset() {
  // A quality frame held for its detection is neither used nor rejected yet:
  // count it now, or the books would lose it.
  for (size_t i = 0; i < open_.size(); ++i) rejectHeldQuality(static_cast<int>(i), " (assembly reset)");
  for (auto& o : open_) o = OpenCycle();
  pending_ = Cloud();
  pending_point_time_.clear();
  pending_has_unit_.assign(config_.units.size(), false);
  pending_first_ = -1.0;
  last_speed_stamp_ = -1.0;
  vehicle_copy_ = -1;
  same_time_us_ = -1;
  same_time_.clear();
  ++stats_.resets;
}

bool Aggregator::duplicateFrame(const can::Received& r) {
  if (r.stamp_us != same_time_us_) {
    same_time_us_ = r.stamp_us;
    same_time_.clear();
  }
  for (const auto& o : same_time_) {
    if (o.iface == r.iface && o.frame == r.frame) return true;
  }
  same_time_.push_back(r);
  return false;
}

bool Aggregator::decodedOrRejected(can::DecodeStatus st, int pos, const can::Received& r, const std::string& why) {
  if (st == can::DecodeStatus::kOk) return true;
  reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, pos, r, [&] { return why; });
  return false;
}

void Aggregator::countPadding(can::FrameKind kind, int pos, const can::Received& r) {
  if (r.frame.len <= protocol_.dbcLength(kind)) return;
  ++stats_.padded;
  if (pos >= 0) ++stats_.units[static_cast<size_t>(pos)].padded_frames;
}

void Aggregator::accept(can::FrameKind kind, int pos, const can::Received& r) {
  ++stats_.used;
  countPadding(kind, pos, r);
}

void Aggregator::noteTime(const can::Received& r, Time t, Output& out) {
  if (last_stamp_ >= 0.0 && t < last_stamp_ - options_.backwards_tolerance) {
    char d[96];
    std::snprintf(d, sizeof(d), "time jumped back %.3f s; assembly reset", last_stamp_ - t);
    reject(Reject::kTimeBackwards, -1, r, [&] { return std::string(d); });
    // What was assembled before the jump is published, not dropped: each open
    // cycle is closed (as short when it was; a quality frame still held for
    // its detection counted as the reset's), then the pending cloud goes out.
    closeAll(" (assembly reset)", out);
    reset();
    last_stamp_ = t;
  }
  if (t > last_stamp_) last_stamp_ = t;
  expire(t, out);
}

bool Aggregator::rejectedUnmapped(const can::Classified& cls, const can::Received& r) {
  if (cls.kind != can::FrameKind::kUnknown) return false;
  if (r.frame.rtr || r.frame.error || r.frame.fd) {
    // A classic data frame's id could still be mapped: say so by name.
    can::Frame plain = r.frame;
    plain.rtr = plain.error = plain.fd = false;
    if (protocol_.classify(plain).kind != can::FrameKind::kUnknown) {
      reject(Reject::kCanFrameType, -1, r, [&] {
        return std::string("RTR, error or CAN FD frame on a mapped classic id");
      });
      return true;
    }
  }
  reject(Reject::kUnknownId, -1, r, [] { return std::string(); });
  return true;
}

bool Aggregator::rejectedDuplicate(const can::Received& r) {
  if (!duplicateFrame(r)) return false;
  char id[16];
  std::snprintf(id, sizeof(id), "0x%03X", r.frame.id);
  reject(Reject::kDuplicateFrame, -1, r, [&] {
    return std::string("CAN id ") + id + " on " + r.iface + ": same payload at the same time again";
  });
  return true;
}

void Aggregator::push(const can::Received& r, Output& out) {
  ++stats_.frames;
  const Time t = can::toSeconds(r.stamp_us);
  noteTime(r, t, out);
  const can::Classified cls = protocol_.classify(r.frame);
  if (rejectedUnmapped(cls, r) || rejectedDuplicate(r)) return;
  if (cls.kind == can::FrameKind::kSpeed || cls.kind == can::FrameKind::kYawRate) return pushVehicle(cls, r, t, out);
  const int pos = unitPosition(r, cls.sensor_id);
  if (pos < 0) return;
  switch (cls.kind) {
    case can::FrameKind::kRadarState:
    case can::FrameKind::kVersion:
    case can::FrameKind::kObjectList: return pushUnitInfo(cls, pos, r, t);
    case can::FrameKind::kCycleStart: return pushStatus(pos, r, t, out);
    case can::FrameKind::kDetection: return pushDetection(pos, r, t, out);
    case can::FrameKind::kQuality: return pushQuality(pos, r, t, out);
    default: return;
  }
}

void Aggregator::pushStatus(int pos, const can::Received& r, Time t, Output& out) {
  can::StatusFields sf;
  std::string bad;
  if (!decodedOrRejected(protocol_.decodeStatus(r.frame, sf, hook_ ? &bad : nullptr), pos, r, bad)) return;
  accept(can::FrameKind::kCycleStart, pos, r);
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  const UnitConfig& unit = config_.units[static_cast<size_t>(pos)];
  if (oc.open) closeCycle(pos, false, out);  // the next status came first (short if detections are missing)
  oc.open = true;
  oc.last_id = -1;
  oc.seen.fill(0);
  oc.with_quality = 0;
  oc.last_detection = t;
  oc.early_quality.clear();
  oc.early_frames.clear();
  oc.cycle = UnitCycle();
  oc.cycle.unit = unit.index;
  oc.cycle.status_stamp = t;
  oc.cycle.meas_time = t - unit.latency;
  oc.cycle.announced = sf.count;
  oc.cycle.counter = sf.counter;
  oc.cycle.detections.reserve(sf.count);
  maybeClose(pos, out);
}

void Aggregator::pushDetection(int pos, const can::Received& r, Time t, Output& out) {
  can::DetectionFields df;
  std::string bad;
  if (!decodedOrRejected(protocol_.decodeDetection(r.frame, df, hook_ ? &bad : nullptr), pos, r, bad)) return;
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  const UnitConfig& unit = config_.units[static_cast<size_t>(pos)];
  UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  if (!oc.open) {
    const bool extra = oc.last_closed_complete && t - oc.last_closed_status <= options_.cycle_timeout;
    reject(extra ? Reject::kExtraDetection : Reject::kNoCycle, pos, r, [&] {
      return unit.name + " detection id " + std::to_string(df.id);
    });
    return;
  }
  const unsigned id = df.id & 0xFFu;
  if (oc.seen[id / 64] & (1ull << (id % 64))) {
    reject(Reject::kDuplicateDetection, pos, r, [&] { return unit.name + " detection id " + std::to_string(df.id); });
    return;
  }
  if (static_cast<int>(df.id) < oc.last_id) {
    reject(Reject::kOutOfOrderDetection, pos, r, [&] {
      return unit.name + " detection id " + std::to_string(df.id) + " after " + std::to_string(oc.last_id);
    });
    return;
  }
  if (oc.cycle.detections.size() >= oc.cycle.announced) {
    reject(Reject::kExtraDetection, pos, r, [&] { return unit.name + " detection id " + std::to_string(df.id); });
    return;
  }
  accept(can::FrameKind::kDetection, pos, r);
  oc.seen[id / 64] |= 1ull << (id % 64);
  oc.last_id = static_cast<int>(df.id);
  Detection d;
  d.fields = df;
  for (size_t k = 0; k < oc.early_quality.size(); ++k) {
    if (oc.early_quality[k].id == df.id) {
      d.has_quality = true;
      d.quality = oc.early_quality[k];
      ++oc.with_quality;
      ++us.quality_frames;
      ++stats_.used;  // the held quality frame is used now
      oc.early_quality.erase(oc.early_quality.begin() + static_cast<long>(k));
      oc.early_frames.erase(oc.early_frames.begin() + static_cast<long>(k));
      break;
    }
  }
  oc.cycle.detections.push_back(d);
  oc.last_detection = t;
  maybeClose(pos, out);
}

void Aggregator::pushQuality(int pos, const can::Received& r, Time t, Output& out) {
  can::QualityFields q;
  std::string bad;
  if (!decodedOrRejected(protocol_.decodeQuality(r.frame, q, hook_ ? &bad : nullptr), pos, r, bad)) return;
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  const UnitConfig& unit = config_.units[static_cast<size_t>(pos)];
  UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  if (oc.open) {
    for (auto& d : oc.cycle.detections) {
      if (d.fields.id != q.id) continue;
      if (d.has_quality) {
        reject(Reject::kQualityWithoutDetection, pos, r, [&] {
          return unit.name + " second quality frame for detection id " + std::to_string(q.id);
        });
        return;
      }
      accept(can::FrameKind::kQuality, pos, r);
      d.has_quality = true;
      d.quality = q;
      ++oc.with_quality;
      ++us.quality_frames;
      maybeClose(pos, out);
      return;
    }
    if (oc.cycle.detections.size() < oc.cycle.announced) {
      // Its detection may still come: hold it (counted when matched or rejected at close).
      countPadding(can::FrameKind::kQuality, pos, r);
      oc.early_quality.push_back(q);
      oc.early_frames.push_back(r);
      return;
    }
  } else {
    const unsigned id = q.id & 0xFFu;
    const bool of_last = (oc.last_closed_ids[id / 64] >> (id % 64)) & 1u;
    if (of_last && t - oc.last_closed_status <= options_.cycle_timeout) {
      us.sends_quality = 1;  // learned: the next cycle waits for its quality frames
      reject(Reject::kLateQuality, pos, r, [&] {
        return unit.name + " quality for detection id " + std::to_string(q.id) + " after its cycle closed";
      });
      return;
    }
  }
  reject(Reject::kQualityWithoutDetection, pos, r, [&] {
    return unit.name + " quality for detection id " + std::to_string(q.id);
  });
}

void Aggregator::pushVehicle(const can::Classified& cls, const can::Received& r, Time t, Output& out) {
  std::string bad;
  const bool speed = cls.kind == can::FrameKind::kSpeed;
  if (cls.sensor_id >= 0) {
    // One copy per sensor id: read one of them.
    int want = options_.vehicle_sensor_id;
    if (want < 0) {
      const bool trusted_alive =
          vehicle_copy_ >= 0 && last_speed_stamp_ >= 0.0 && t - last_speed_stamp_ <= options_.vehicle_speed_timeout;
      if (!trusted_alive && (speed || vehicle_copy_ < 0)) vehicle_copy_ = cls.sensor_id;  // auto: take this copy
      want = vehicle_copy_;
    }
    if (cls.sensor_id != want) {
      char id[16];
      std::snprintf(id, sizeof(id), "0x%03X", r.frame.id);
      reject(Reject::kVehicleCopyIgnored, -1, r, [&] {
        return std::string("CAN id ") + id + ": the copy for sensor " + std::to_string(cls.sensor_id) +
               (want >= 0 ? "; reading sensor " + std::to_string(want) + "'s" : "; no speed frame yet");
      });
      return;
    }
  }
  if (speed) {
    double v = 0.0;
    if (!decodedOrRejected(protocol_.decodeSpeed(r.frame, v, hook_ ? &bad : nullptr), -1, r, bad)) return;
    accept(cls.kind, -1, r);
    last_speed_ = v;
    last_speed_stamp_ = t;
    return;
  }
  double w = 0.0;
  if (!decodedOrRejected(protocol_.decodeYawRate(r.frame, w, hook_ ? &bad : nullptr), -1, r, bad)) return;
  if (last_speed_stamp_ < 0.0 || t - last_speed_stamp_ > options_.vehicle_speed_timeout) {
    reject(Reject::kYawWithoutSpeed, -1, r, [&] {
      return "no speed frame in the last " + std::to_string(options_.vehicle_speed_timeout) + " s";
    });
    return;
  }
  accept(cls.kind, -1, r);
  out.twists.push_back({t, last_speed_, w});
  ++stats_.twists;
}

void Aggregator::pushUnitInfo(const can::Classified& cls, int pos, const can::Received& r, Time t) {
  UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  const UnitConfig& unit = config_.units[static_cast<size_t>(pos)];
  std::string bad;
  if (cls.kind == can::FrameKind::kObjectList) {
    reject(Reject::kObjectList, pos, r, [&] {
      return unit.name + " sends its object list, not clusters: set its output type to clusters " +
             "(radar_configure --unit " + unit.name + " --output-type clusters)";
    });
    return;
  }
  if (cls.kind == can::FrameKind::kRadarState) {
    can::RadarStateFields f;
    if (!decodedOrRejected(protocol_.decodeRadarState(r.frame, f, hook_ ? &bad : nullptr), pos, r, bad)) return;
    accept(cls.kind, pos, r);
    us.state = f;
    us.state_stamp = t;
    ++us.state_frames;
    return;
  }
  can::VersionFields v;
  if (!decodedOrRejected(protocol_.decodeVersion(r.frame, v, hook_ ? &bad : nullptr), pos, r, bad)) return;
  accept(cls.kind, pos, r);
  us.version = v;
  ++us.version_frames;
}

bool Aggregator::qualityUnknown(int pos) const {
  if (!protocol_.hasQuality() || protocol_.qualityExpect() != can::RadarProtocol::QualityExpect::kAuto) return false;
  const OpenCycle& oc = open_[static_cast<size_t>(pos)];
  const UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  return oc.with_quality == 0 && oc.early_quality.empty() && us.sends_quality < 0 &&
         !(us.state_frames > 0 && us.state.send_quality >= 0);
}

bool Aggregator::expectQuality(int pos) const {
  if (!protocol_.hasQuality()) return false;
  switch (protocol_.qualityExpect()) {
    case can::RadarProtocol::QualityExpect::kAlways: return true;
    case can::RadarProtocol::QualityExpect::kNever: return false;
    case can::RadarProtocol::QualityExpect::kAuto: break;
  }
  const OpenCycle& oc = open_[static_cast<size_t>(pos)];
  if (oc.with_quality > 0 || !oc.early_quality.empty()) return true;  // this cycle carries quality
  const UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  if (us.sends_quality == 1) return true;
  if (us.state_frames > 0 && us.state.send_quality >= 0) return us.state.send_quality == 1;
  return us.sends_quality < 0;  // not known yet: wait to find out
}

void Aggregator::maybeClose(int pos, Output& out) {
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  if (!oc.open) return;
  const size_t n = oc.cycle.detections.size();
  if (n < oc.cycle.announced) return;
  if (n > 0 && expectQuality(pos) && oc.with_quality < n) return;
  closeCycle(pos, false, out);
}

void Aggregator::closeCycle(int pos, bool short_cycle, Output& out, const char* held_quality_why) {
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  if (!oc.open) return;
  oc.open = false;
  UnitCycle& c = oc.cycle;
  c.short_cycle = short_cycle || c.detections.size() < c.announced;
  UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  rejectHeldQuality(pos, held_quality_why);
  const bool carried = oc.with_quality > 0 || !oc.early_quality.empty();
  const bool expected = expectQuality(pos) && !qualityUnknown(pos);
  oc.early_quality.clear();
  oc.early_frames.clear();
  if (!c.detections.empty()) {
    if (expected && oc.with_quality < c.detections.size() && !c.short_cycle) ++us.cycles_missing_quality;
    if (!c.short_cycle || carried) us.sends_quality = carried ? 1 : 0;
  }
  ++us.cycles;
  if (c.short_cycle) ++us.short_cycles;
  us.detections += c.detections.size();
  us.last_cycle = c.meas_time;
  oc.last_closed_complete = !c.short_cycle;
  oc.last_closed_status = c.status_stamp;
  oc.last_closed_ids = oc.seen;
  addToCloud(pos, c, out);
  out.cycles.push_back(std::move(c));
  oc.cycle = UnitCycle();
}

void Aggregator::addToCloud(int pos, const UnitCycle& c, Output& out) {
  if (pending_has_unit_[static_cast<size_t>(pos)]) publishPending(out);  // unit came round again
  if (pending_first_ < 0.0) pending_first_ = c.status_stamp;
  pending_has_unit_[static_cast<size_t>(pos)] = true;
  pending_.units.push_back(c.unit);
  pending_.unit_times.push_back(c.meas_time);
  if (c.short_cycle) ++pending_.short_cycles;
  const UnitGeom& g = geom_[static_cast<size_t>(pos)];
  for (const auto& d : c.detections) {
    RadarPoint p;
    const double sx = d.fields.x, sy = d.fields.y;
    p.x = static_cast<float>(g.x + g.c * sx - g.s * sy);
    p.y = static_cast<float>(g.y + g.s * sx + g.c * sy);
    p.z = static_cast<float>(g.z);
    p.rcs = static_cast<float>(d.fields.rcs);
    p.range_rate = static_cast<float>(d.fields.range_rate);
    p.unit = static_cast<uint8_t>(c.unit);
    pending_.points.push_back(p);
    pending_point_time_.push_back(c.meas_time);
  }
  bool all = true;
  for (bool h : pending_has_unit_) all = all && h;
  if (all) publishPending(out);
}

void Aggregator::publishPending(Output& out) {
  if (pending_.units.empty()) return;
  Time stamp = pending_.unit_times.front();
  for (Time ut : pending_.unit_times) stamp = std::min(stamp, ut);
  pending_.stamp = stamp;
  for (size_t i = 0; i < pending_.points.size(); ++i)
    pending_.points[i].t = static_cast<float>(pending_point_time_[i] - stamp);
  for (size_t i = 0; i < pending_has_unit_.size(); ++i)
    if (!pending_has_unit_[i]) ++stats_.units[i].missing_in_cloud;
  ++stats_.clouds;
  out.clouds.push_back(std::move(pending_));
  pending_ = Cloud();
  pending_point_time_.clear();
  pending_has_unit_.assign(config_.units.size(), false);
  pending_first_ = -1.0;
}

void Aggregator::expire(Time now, Output& out) {
  for (size_t i = 0; i < open_.size(); ++i) {
    const OpenCycle& oc = open_[i];
    if (!oc.open) continue;
    const bool whole = oc.cycle.detections.size() >= oc.cycle.announced;
    if (now - oc.cycle.status_stamp > options_.cycle_timeout ||
        (whole && now - oc.last_detection > options_.quality_wait && qualityUnknown(static_cast<int>(i))))
      closeCycle(static_cast<int>(i), false, out);
  }
  if (pending_first_ >= 0.0 && now - pending_first_ > 1.0 / options_.rate + options_.cycle_timeout) {
    // Do not cut off a unit whose cycle is still arriving.
    bool any_open = false;
    for (size_t i = 0; i < open_.size(); ++i) any_open = any_open || (open_[i].open && !pending_has_unit_[i]);
    if (!any_open) publishPending(out);
  }
}

void Aggregator::restart() {
  reset();
  --stats_.resets;  // deliberate: not a time jump
  last_stamp_ = -1.0;
}

void Aggregator::flush(Time now, Output& out) { expire(now, out); }

void Aggregator::finish(Output& out) { closeAll(kNoSuchDetection, out); }

void Aggregator::closeAll(const char* held_quality_why, Output& out) {
  for (size_t i = 0; i < open_.size(); ++i)
    if (open_[i].open) closeCycle(static_cast<int>(i), false, out, held_quality_why);
  publishPending(out);
}

}  // namespace radar_slam
