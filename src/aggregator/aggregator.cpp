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
    case Reject::kCount: break;
  }
  return "unknown";
}

AggregatorOptions AggregatorOptions::fromConfig(const VehicleConfig& c) {
  AggregatorOptions o;
  o.rate = c.aggregation.rate;
  o.cycle_timeout = c.aggregation.cycle_timeout;
  o.vehicle_speed_timeout = c.aggregation.vehicle_speed_timeout;
  return o;
}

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

void Aggregator::reject(Reject why, int unit_pos, const can::Received& r, const std::string& detail) {
  ++stats_.rejected[static_cast<size_t>(why)];
  if (unit_pos >= 0) ++stats_.units[static_cast<size_t>(unit_pos)].rejected[static_cast<size_t>(why)];
  if (hook_) hook_(why, r, detail);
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
    reject(Reject::kWrongInterface, other_iface, r,
           std::string("CAN id ") + id + " (sensor " + std::to_string(sensor_id) + ") on " + r.iface + ", unit " +
               config_.units[static_cast<size_t>(other_iface)].name + " is configured on " +
               config_.units[static_cast<size_t>(other_iface)].can_interface);
  } else {
    reject(Reject::kUnitNotConfigured, -1, r,
           std::string("CAN id ") + id + ": sensor id " + std::to_string(sensor_id) + " on " + r.iface +
               " is not a configured unit");
  }
  return -1;
}

void Aggregator::reset() {
  for (auto& o : open_) o = OpenCycle();
  pending_ = Cloud();
  pending_point_time_.clear();
  pending_has_unit_.assign(config_.units.size(), false);
  pending_first_ = -1.0;
  last_speed_stamp_ = -1.0;
  ++stats_.resets;
}

void Aggregator::push(const can::Received& r, Output& out) {
  ++stats_.frames;
  const Time t = can::toSeconds(r.stamp_us);
  if (last_stamp_ >= 0.0 && t < last_stamp_ - options_.backwards_tolerance) {
    char d[96];
    std::snprintf(d, sizeof(d), "time jumped back %.3f s; assembly reset", last_stamp_ - t);
    reject(Reject::kTimeBackwards, -1, r, d);
    reset();
    last_stamp_ = t;
  }
  if (t > last_stamp_) last_stamp_ = t;
  expire(t, out);

  const can::Classified cls = protocol_.classify(r.frame);
  if (cls.kind == can::FrameKind::kUnknown) {
    const bool special = r.frame.rtr || r.frame.error || r.frame.fd;
    if (special) {
      // A classic data frame's id could still be mapped: say so by name.
      can::Frame plain = r.frame;
      plain.rtr = plain.error = plain.fd = false;
      if (protocol_.classify(plain).kind != can::FrameKind::kUnknown) {
        reject(Reject::kCanFrameType, -1, r, "RTR, error or CAN FD frame on a mapped classic id");
        return;
      }
    }
    reject(Reject::kUnknownId, -1, r, "");
    return;
  }
  std::string bad;
  switch (cls.kind) {
    case can::FrameKind::kSpeed: {
      double v = 0.0;
      const auto st = protocol_.decodeSpeed(r.frame, v, &bad);
      if (st != can::DecodeStatus::kOk) {
        reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, -1, r, bad);
        return;
      }
      last_speed_ = v;
      last_speed_stamp_ = t;
      return;
    }
    case can::FrameKind::kYawRate: {
      double w = 0.0;
      const auto st = protocol_.decodeYawRate(r.frame, w, &bad);
      if (st != can::DecodeStatus::kOk) {
        reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, -1, r, bad);
        return;
      }
      if (last_speed_stamp_ < 0.0 || t - last_speed_stamp_ > options_.vehicle_speed_timeout) {
        reject(Reject::kYawWithoutSpeed, -1, r, "no speed frame in the last " +
                                                   std::to_string(options_.vehicle_speed_timeout) + " s");
        return;
      }
      out.twists.push_back({t, last_speed_, w});
      ++stats_.twists;
      return;
    }
    default:
      break;
  }

  const int pos = unitPosition(r, cls.sensor_id);
  if (pos < 0) return;
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  const UnitConfig& unit = config_.units[static_cast<size_t>(pos)];

  if (cls.kind == can::FrameKind::kCycleStart) {
    can::StatusFields sf;
    const auto st = protocol_.decodeStatus(r.frame, sf, &bad);
    if (st != can::DecodeStatus::kOk) {
      reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, pos, r, bad);
      return;
    }
    if (oc.open) closeCycle(pos, true, out);  // the next status came first: short
    oc.open = true;
    oc.last_id = -1;
    oc.seen.fill(0);
    oc.cycle = UnitCycle();
    oc.cycle.unit = unit.index;
    oc.cycle.status_stamp = t;
    oc.cycle.meas_time = t - unit.latency;
    oc.cycle.announced = sf.count;
    oc.cycle.counter = sf.counter;
    oc.cycle.detections.reserve(sf.count);
    if (sf.count == 0 && !protocol_.qualityPerCycle()) closeCycle(pos, false, out);
    return;
  }

  if (cls.kind == can::FrameKind::kDetection) {
    can::DetectionFields df;
    const auto st = protocol_.decodeDetection(r.frame, df, &bad);
    if (st != can::DecodeStatus::kOk) {
      reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, pos, r, bad);
      return;
    }
    if (!oc.open) {
      const bool extra = oc.last_closed_complete && t - oc.last_closed_status <= options_.cycle_timeout;
      reject(extra ? Reject::kExtraDetection : Reject::kNoCycle, pos, r,
             unit.name + " detection id " + std::to_string(df.id));
      return;
    }
    const unsigned id = df.id & 0xFFu;
    if (oc.seen[id / 64] & (1ull << (id % 64))) {
      reject(Reject::kDuplicateDetection, pos, r, unit.name + " detection id " + std::to_string(df.id));
      return;
    }
    if (static_cast<int>(df.id) < oc.last_id) {
      reject(Reject::kOutOfOrderDetection, pos, r,
             unit.name + " detection id " + std::to_string(df.id) + " after " + std::to_string(oc.last_id));
      return;
    }
    oc.seen[id / 64] |= 1ull << (id % 64);
    oc.last_id = static_cast<int>(df.id);
    Detection d;
    d.fields = df;
    oc.cycle.detections.push_back(d);
    if (oc.cycle.detections.size() >= oc.cycle.announced && !protocol_.qualityPerCycle()) closeCycle(pos, false, out);
    return;
  }

  if (cls.kind == can::FrameKind::kQuality) {
    can::QualityFields q;
    const auto st = protocol_.decodeQuality(r.frame, q, &bad);
    if (st != can::DecodeStatus::kOk) {
      reject(st == can::DecodeStatus::kWrongDlc ? Reject::kWrongDlc : Reject::kOutOfRange, pos, r, bad);
      return;
    }
    if (oc.open) {
      for (auto& d : oc.cycle.detections) {
        if (d.fields.id == q.id && !d.has_quality) {
          d.has_quality = true;
          d.quality = q;
          if (protocol_.qualityPerCycle()) {
            size_t with_q = 0;
            for (const auto& e : oc.cycle.detections) with_q += e.has_quality ? 1 : 0;
            if (with_q >= oc.cycle.announced) closeCycle(pos, false, out);
          }
          return;
        }
      }
    }
    reject(Reject::kQualityWithoutDetection, pos, r, unit.name + " quality for detection id " + std::to_string(q.id));
  }
}

void Aggregator::closeCycle(int pos, bool short_cycle, Output& out) {
  OpenCycle& oc = open_[static_cast<size_t>(pos)];
  if (!oc.open) return;
  oc.open = false;
  UnitCycle& c = oc.cycle;
  c.short_cycle = short_cycle || c.detections.size() < c.announced;
  UnitStats& us = stats_.units[static_cast<size_t>(pos)];
  ++us.cycles;
  if (c.short_cycle) ++us.short_cycles;
  us.detections += c.detections.size();
  us.last_cycle = c.meas_time;
  oc.last_closed_complete = !c.short_cycle;
  oc.last_closed_status = c.status_stamp;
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
    if (open_[i].open && now - open_[i].cycle.status_stamp > options_.cycle_timeout)
      closeCycle(static_cast<int>(i), true, out);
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

void Aggregator::finish(Output& out) {
  for (size_t i = 0; i < open_.size(); ++i)
    if (open_[i].open) closeCycle(static_cast<int>(i), true, out);
  publishPending(out);
}

}  // namespace radar_slam
