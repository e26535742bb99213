#include "radar_slam/can/radar_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "radar_slam/yaml_reader.h"

namespace radar_slam {
namespace can {

RadarProtocol RadarProtocol::load(const std::string& dbc_path, const std::string& mapping_path) {
  const Database db = loadDbc(dbc_path);
  std::ifstream f(mapping_path);
  if (!f) throw ConfigError(mapping_path, "(file)", "cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return RadarProtocol(db, ss.str(), mapping_path);
}

RadarProtocol::Msg RadarProtocol::bindMessage(const Database& db, const std::string& name, const std::string& field,
                                              const std::string& source) const {
  const Message* m = db.message(name);
  if (!m) throw ConfigError(source, field, "message '" + name + "' is not in the DBC " + db.source);
  Msg out;
  out.present = true;
  out.base_id = m->id;
  out.extended = m->extended;
  out.dlc = m->length;
  for (const Signal& sig : m->signals) out.need = std::max(out.need, SignalCodec(sig).needBytes());
  out.name = name;
  return out;
}

RadarProtocol::Sig RadarProtocol::bind(const Database& db, const Msg& m, const std::string& signal,
                                       const std::string& field, const std::string& source, bool required) const {
  Sig s;
  if (signal.empty()) {
    if (required) throw ConfigError(source, field, "missing");
    return s;
  }
  const Message* msg = db.message(m.name);
  const Signal* sig = msg ? msg->signal(signal) : nullptr;
  if (!sig)
    throw ConfigError(source, field, "signal '" + signal + "' is not in message '" + m.name + "' of the DBC " + db.source);
  s.present = true;
  s.codec = SignalCodec(*sig);
  return s;
}

void RadarProtocol::addId(uint32_t id, bool extended, Classified c, const std::string& source) {
  if (!extended) {
    if (id > kSffMask) throw ConfigError(source, "sensor_id_shift", "sensor ids push message ids beyond 0x7FF");
    if (sff_[id].kind != FrameKind::kUnknown)
      throw ConfigError(source, "(messages)", "two mapped messages share CAN id " + std::to_string(id));
    sff_[id] = c;
  } else {
    if (!eff_.emplace(id, c).second)
      throw ConfigError(source, "(messages)", "two mapped messages share CAN id " + std::to_string(id));
  }
}

RadarProtocol::RadarProtocol(const Database& db, const std::string& mapping_yaml, const std::string& source) {
  const YAML::Node root = YamlReader::loadText(mapping_yaml, source);
  if (!root.IsMap()) throw ConfigError(source, "(top level)", "must be a mapping");
  YamlReader r(source);
  sensor_shift_ = r.getOr<unsigned>(root, "sensor_id_shift", "sensor_id_shift", 4u);
  sensor_bits_ = r.getOr<unsigned>(root, "sensor_id_bits", "sensor_id_bits", 3u);
  if (sensor_bits_ > 4 || sensor_shift_ > 24) throw ConfigError(source, "sensor_id_bits", "out of range");

  const YAML::Node cs = root["cycle_start"];
  status_ = bindMessage(db, r.get<std::string>(cs, "message", "cycle_start.message"), "cycle_start.message", source);
  const YAML::Node counts = cs["count_signals"];
  if (!counts || !counts.IsSequence() || counts.size() == 0)
    throw ConfigError(source, "cycle_start.count_signals", "missing (a list of signals whose sum is the detection count)");
  for (size_t i = 0; i < counts.size(); ++i)
    count_sigs_.push_back(bind(db, status_, counts[i].as<std::string>(), "cycle_start.count_signals", source, true));
  counter_sig_ = bind(db, status_, r.getOr<std::string>(cs, "counter_signal", "cycle_start.counter_signal", ""),
                      "cycle_start.counter_signal", source, false);

  const YAML::Node d = root["detection"];
  detection_ = bindMessage(db, r.get<std::string>(d, "message", "detection.message"), "detection.message", source);
  det_id_ = bind(db, detection_, r.get<std::string>(d, "id_signal", "detection.id_signal"), "detection.id_signal", source, true);
  const std::string pos = r.getOr<std::string>(d, "position", "detection.position", "cartesian");
  if (pos == "cartesian") {
    det_x_ = bind(db, detection_, r.get<std::string>(d, "x", "detection.x"), "detection.x", source, true);
    det_y_ = bind(db, detection_, r.get<std::string>(d, "y", "detection.y"), "detection.y", source, true);
  } else if (pos == "polar") {
    polar_ = true;
    det_range_ = bind(db, detection_, r.get<std::string>(d, "range", "detection.range"), "detection.range", source, true);
    det_azimuth_ =
        bind(db, detection_, r.get<std::string>(d, "azimuth", "detection.azimuth"), "detection.azimuth", source, true);
    azimuth_scale_ = r.getOr<double>(d, "azimuth_scale", "detection.azimuth_scale", azimuth_scale_);
  } else {
    throw ConfigError(source, "detection.position", "must be 'cartesian' or 'polar'");
  }
  if (d["range_rate"]) {
    radial_ = true;
    det_rr_ = bind(db, detection_, r.get<std::string>(d, "range_rate", "detection.range_rate"), "detection.range_rate",
                   source, true);
  } else {
    det_vx_ = bind(db, detection_, r.get<std::string>(d, "velocity_x", "detection.velocity_x"), "detection.velocity_x",
                   source, true);
    det_vy_ = bind(db, detection_, r.get<std::string>(d, "velocity_y", "detection.velocity_y"), "detection.velocity_y",
                   source, true);
  }
  det_rcs_ = bind(db, detection_, r.get<std::string>(d, "rcs", "detection.rcs"), "detection.rcs", source, true);
  det_dyn_ = bind(db, detection_, r.getOr<std::string>(d, "dyn_prop", "detection.dyn_prop", ""), "detection.dyn_prop",
                  source, false);

  const YAML::Node q = root["quality"];
  if (q) {
    quality_ = bindMessage(db, r.get<std::string>(q, "message", "quality.message"), "quality.message", source);
    q_id_ = bind(db, quality_, r.get<std::string>(q, "id_signal", "quality.id_signal"), "quality.id_signal", source, true);
    const std::string expect = r.getOr<std::string>(q, "expect", "quality.expect", "auto");
    if (expect == "auto") quality_expect_ = QualityExpect::kAuto;
    else if (expect == "always") quality_expect_ = QualityExpect::kAlways;
    else if (expect == "never") quality_expect_ = QualityExpect::kNever;
    else throw ConfigError(source, "quality.expect", "must be auto, always or never (got '" + expect + "')");
    if (q["per_cycle"])
      throw ConfigError(source, "quality.per_cycle",
                        "replaced by quality.expect (auto: learned per unit from the bus and RadarState)");
    auto opt = [&](const char* key) {
      return bind(db, quality_, r.getOr<std::string>(q, key, std::string("quality.") + key, ""),
                  std::string("quality.") + key, source, false);
    };
    q_dlong_ = opt("dist_long_rms");
    q_dlat_ = opt("dist_lat_rms");
    q_vlong_ = opt("vrel_long_rms");
    q_vlat_ = opt("vrel_lat_rms");
    q_pdh0_ = opt("pdh0");
    q_ambig_ = opt("ambig_state");
    q_invalid_ = opt("invalid_state");
  }

  const YAML::Node v = root["vehicle"];
  if (v) {
    vehicle_per_sensor_ = r.getOr<bool>(v, "per_sensor", "vehicle.per_sensor", false);
    const YAML::Node sp = v["speed"];
    if (sp) {
      speed_msg_ = bindMessage(db, r.get<std::string>(sp, "message", "vehicle.speed.message"), "vehicle.speed.message", source);
      speed_ = bind(db, speed_msg_, r.get<std::string>(sp, "signal", "vehicle.speed.signal"), "vehicle.speed.signal", source, true);
      speed_dir_ = bind(db, speed_msg_, r.getOr<std::string>(sp, "direction_signal", "vehicle.speed.direction_signal", ""),
                        "vehicle.speed.direction_signal", source, false);
      backward_value_ = r.getOr<int>(sp, "backward_value", "vehicle.speed.backward_value", backward_value_);
      speed_scale_ = r.getOr<double>(sp, "scale", "vehicle.speed.scale", speed_scale_);
    }
    const YAML::Node yr = v["yaw_rate"];
    if (yr) {
      yaw_msg_ = bindMessage(db, r.get<std::string>(yr, "message", "vehicle.yaw_rate.message"), "vehicle.yaw_rate.message", source);
      yaw_ = bind(db, yaw_msg_, r.get<std::string>(yr, "signal", "vehicle.yaw_rate.signal"), "vehicle.yaw_rate.signal", source, true);
      yaw_scale_ = r.getOr<double>(yr, "scale", "vehicle.yaw_rate.scale", yaw_scale_);
    }
  }

  // RadarState, VersionID, RadarConfiguration: signals by field name.
  auto bindFields = [&](const char* section, Msg& msg, std::vector<std::pair<std::string, Sig>>& out,
                        const std::vector<std::string>& known) {
    const YAML::Node n = root[section];
    if (!n) return;
    const std::string sec(section);
    msg = bindMessage(db, r.get<std::string>(n, "message", sec + ".message"), sec + ".message", source);
    const YAML::Node sigs = n["signals"];
    if (!sigs || !sigs.IsMap()) throw ConfigError(source, sec + ".signals", "missing (a map of field: DBC signal)");
    for (const auto& kv : sigs) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        throw ConfigError(source, sec + ".signals." + key, "unknown field (known: " + list + ")");
      }
      out.push_back({key, bind(db, msg, kv.second.as<std::string>(), sec + ".signals." + key, source, true)});
    }
  };
  bindFields("radar_state", state_, state_sigs_,
             {"output_type", "send_quality", "send_ext_info", "max_distance", "sensor_id", "motion_rx", "sort_index",
              "radar_power", "rcs_threshold", "ctrl_relay", "nvm_read", "nvm_write", "persistent_error", "interference",
              "temperature_error", "temporary_error", "voltage_error"});
  if (root["radar_state"])
    cluster_output_type_ =
        r.getOr<int>(root["radar_state"], "cluster_output_type", "radar_state.cluster_output_type", cluster_output_type_);
  bindFields("version", version_, version_sigs_, {"major", "minor", "patch", "extended_range", "country_code"});
  {
    std::vector<std::string> known;
    for (const char* k : {"sensor_id", "output_type", "send_quality", "send_ext_info", "max_distance", "rcs_threshold",
                          "radar_power", "sort_index", "store_in_nvm"}) {
      known.push_back(k);
      known.push_back(std::string(k) + "_valid");
    }
    bindFields("configuration", config_msg_, config_sigs_, known);
  }
  if (const YAML::Node ol = root["object_list"]) {
    const YAML::Node ms = ol["messages"];
    if (!ms || !ms.IsSequence()) throw ConfigError(source, "object_list.messages", "missing (a list of DBC messages)");
    for (size_t i = 0; i < ms.size(); ++i)
      object_msgs_.push_back(bindMessage(db, ms[i].as<std::string>(), "object_list.messages", source));
  }

  // The id table: radar messages once per possible sensor id, vehicle messages
  // once (or per sensor id too when `vehicle.per_sensor`).
  const unsigned n_sensors = 1u << sensor_bits_;
  const uint32_t sensor_mask = (n_sensors - 1u) << sensor_shift_;
  std::vector<const Msg*> radar_msgs = {&status_, &detection_, &quality_, &state_, &version_, &config_msg_};
  for (const Msg& m : object_msgs_) radar_msgs.push_back(&m);
  if (vehicle_per_sensor_) {
    radar_msgs.push_back(&speed_msg_);
    radar_msgs.push_back(&yaw_msg_);
  }
  for (const Msg* m : radar_msgs) {
    if (!m->present) continue;
    if (m->base_id & sensor_mask)
      throw ConfigError(source, "sensor_id_shift", "message '" + m->name + "' already has bits in the sensor-id field");
  }
  for (unsigned s = 0; s < n_sensors; ++s) {
    const uint32_t off = static_cast<uint32_t>(s) << sensor_shift_;
    addId(status_.base_id + off, status_.extended, {FrameKind::kCycleStart, static_cast<int>(s)}, source);
    addId(detection_.base_id + off, detection_.extended, {FrameKind::kDetection, static_cast<int>(s)}, source);
    const int sid = static_cast<int>(s);
    if (quality_.present) addId(quality_.base_id + off, quality_.extended, {FrameKind::kQuality, sid}, source);
    if (state_.present) addId(state_.base_id + off, state_.extended, {FrameKind::kRadarState, sid}, source);
    if (version_.present) addId(version_.base_id + off, version_.extended, {FrameKind::kVersion, sid}, source);
    for (const Msg& m : object_msgs_) addId(m.base_id + off, m.extended, {FrameKind::kObjectList, sid}, source);
    if (vehicle_per_sensor_) {
      if (speed_msg_.present) addId(speed_msg_.base_id + off, speed_msg_.extended, {FrameKind::kSpeed, sid}, source);
      if (yaw_msg_.present) addId(yaw_msg_.base_id + off, yaw_msg_.extended, {FrameKind::kYawRate, sid}, source);
    }
  }
  if (!vehicle_per_sensor_) {
    if (speed_msg_.present) addId(speed_msg_.base_id, speed_msg_.extended, {FrameKind::kSpeed, -1}, source);
    if (yaw_msg_.present) addId(yaw_msg_.base_id, yaw_msg_.extended, {FrameKind::kYawRate, -1}, source);
  }
  // RadarConfiguration is sent to the units, never read: it is not in the id
  // table (a frame at its id is an unknown id, like any other message we send).
  by_kind_[static_cast<size_t>(FrameKind::kCycleStart)] = &status_;
  by_kind_[static_cast<size_t>(FrameKind::kDetection)] = &detection_;
  by_kind_[static_cast<size_t>(FrameKind::kQuality)] = &quality_;
  by_kind_[static_cast<size_t>(FrameKind::kSpeed)] = &speed_msg_;
  by_kind_[static_cast<size_t>(FrameKind::kYawRate)] = &yaw_msg_;
  by_kind_[static_cast<size_t>(FrameKind::kRadarState)] = &state_;
  by_kind_[static_cast<size_t>(FrameKind::kVersion)] = &version_;
}

unsigned RadarProtocol::dbcLength(FrameKind k) const {
  const Msg* m = by_kind_[static_cast<size_t>(k)];
  return m && m->present ? m->dlc : 0u;
}

unsigned RadarProtocol::neededLength(FrameKind k) const {
  const Msg* m = by_kind_[static_cast<size_t>(k)];
  return m && m->present ? m->need : 0u;
}

const RadarProtocol::Sig* RadarProtocol::field(const std::vector<std::pair<std::string, Sig>>& v,
                                               const char* name) const {
  for (const auto& kv : v)
    if (kv.first == name) return &kv.second;
  return nullptr;
}

uint32_t RadarProtocol::radarId(const std::string& kind, int sensor_id) const {
  const Msg& m = kind == "status"          ? status_
                 : kind == "quality"       ? quality_
                 : kind == "state"         ? state_
                 : kind == "version"       ? version_
                 : kind == "configuration" ? config_msg_
                                           : detection_;
  return m.base_id + (static_cast<uint32_t>(sensor_id) << sensor_shift_);
}

double RadarProtocol::positionStep() const {
  if (polar_) return std::fabs(det_range_.codec.factor());
  return std::fabs(det_x_.codec.factor());
}

DecodeStatus RadarProtocol::check(const Msg& m, const Frame& f, std::string* bad) const {
  if (f.len < m.need) {
    if (bad) {
      char id[16];
      std::snprintf(id, sizeof(id), "0x%03X", f.id);
      *bad = std::string("CAN id ") + id + " " + m.name + " DLC " + std::to_string(f.len) + " (its signals need " +
             std::to_string(m.need) + " bytes)";
    }
    return DecodeStatus::kWrongDlc;
  }
  return DecodeStatus::kOk;
}

bool RadarProtocol::value(const Sig& s, const Frame& f, double& v, std::string* bad, bool& ok) const {
  v = s.codec.decode(f);
  if (!s.codec.inRange(v)) {
    if (ok && bad) *bad = s.codec.name() + " = " + std::to_string(v);
    ok = false;
  }
  return ok;
}

DecodeStatus RadarProtocol::decodeStatus(const Frame& f, StatusFields& out, std::string* bad) const {
  if (check(status_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  double total = 0.0, v = 0.0;
  for (const auto& s : count_sigs_) {
    value(s, f, v, bad, ok);
    total += v;
  }
  out.count = static_cast<unsigned>(std::lround(total));
  out.counter = 0;
  if (counter_sig_.present) {
    value(counter_sig_, f, v, bad, ok);
    out.counter = static_cast<unsigned>(std::lround(v));
  }
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeDetection(const Frame& f, DetectionFields& out, std::string* bad) const {
  if (check(detection_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  double v = 0.0;
  value(det_id_, f, v, bad, ok);
  out.id = static_cast<unsigned>(std::lround(v));
  if (polar_) {
    value(det_range_, f, out.range, bad, ok);
    value(det_azimuth_, f, out.azimuth, bad, ok);
    out.azimuth *= azimuth_scale_;
    out.x = out.range * std::cos(out.azimuth);
    out.y = out.range * std::sin(out.azimuth);
  } else {
    value(det_x_, f, out.x, bad, ok);
    value(det_y_, f, out.y, bad, ok);
    out.range = std::hypot(out.x, out.y);
    out.azimuth = std::atan2(out.y, out.x);
  }
  if (radial_) {
    value(det_rr_, f, out.range_rate, bad, ok);
    out.vx = out.vy = 0.0;
  } else {
    value(det_vx_, f, out.vx, bad, ok);
    value(det_vy_, f, out.vy, bad, ok);
    out.range_rate = out.range > 1e-6 ? (out.x * out.vx + out.y * out.vy) / out.range : 0.0;
  }
  value(det_rcs_, f, out.rcs, bad, ok);
  out.dyn_prop = -1;
  if (det_dyn_.present) {
    value(det_dyn_, f, v, bad, ok);
    out.dyn_prop = static_cast<int>(std::lround(v));
  }
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeQuality(const Frame& f, QualityFields& out, std::string* bad) const {
  if (check(quality_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  double v = 0.0;
  value(q_id_, f, v, bad, ok);
  out.id = static_cast<unsigned>(std::lround(v));
  auto opt = [&](const Sig& s, double& dst) {
    if (s.present) value(s, f, dst, bad, ok);
  };
  auto opti = [&](const Sig& s, int& dst) {
    if (!s.present) return;
    double x = 0.0;
    value(s, f, x, bad, ok);
    dst = static_cast<int>(std::lround(x));
  };
  opt(q_dlong_, out.dist_long_rms);
  opt(q_dlat_, out.dist_lat_rms);
  opt(q_vlong_, out.vrel_long_rms);
  opt(q_vlat_, out.vrel_lat_rms);
  opti(q_pdh0_, out.pdh0);
  opti(q_ambig_, out.ambig_state);
  opti(q_invalid_, out.invalid_state);
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeSpeed(const Frame& f, double& speed, std::string* bad) const {
  if (check(speed_msg_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  value(speed_, f, speed, bad, ok);
  speed *= speed_scale_;
  if (speed_dir_.present) {
    double dir = 0.0;
    value(speed_dir_, f, dir, bad, ok);
    if (std::lround(dir) == backward_value_) speed = -speed;
  }
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeYawRate(const Frame& f, double& yaw_rate, std::string* bad) const {
  if (check(yaw_msg_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  value(yaw_, f, yaw_rate, bad, ok);
  yaw_rate *= yaw_scale_;
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeRadarState(const Frame& f, RadarStateFields& out, std::string* bad) const {
  if (check(state_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  out = RadarStateFields();
  for (const auto& kv : state_sigs_) {
    double v = 0.0;
    value(kv.second, f, v, bad, ok);
    const int i = static_cast<int>(std::lround(v));
    const std::string& k = kv.first;
    if (k == "output_type") out.output_type = i;
    else if (k == "send_quality") out.send_quality = i;
    else if (k == "send_ext_info") out.send_ext_info = i;
    else if (k == "max_distance") out.max_distance = v;
    else if (k == "sensor_id") out.sensor_id = i;
    else if (k == "motion_rx") out.motion_rx = i;
    else if (k == "sort_index") out.sort_index = i;
    else if (k == "radar_power") out.radar_power = i;
    else if (k == "rcs_threshold") out.rcs_threshold = i;
    else if (k == "ctrl_relay") out.ctrl_relay = i;
    else if (k == "nvm_read") out.nvm_read = i;
    else if (k == "nvm_write") out.nvm_write = i;
    else if (k == "persistent_error") out.persistent_error = i;
    else if (k == "interference") out.interference = i;
    else if (k == "temperature_error") out.temperature_error = i;
    else if (k == "temporary_error") out.temporary_error = i;
    else if (k == "voltage_error") out.voltage_error = i;
  }
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

DecodeStatus RadarProtocol::decodeVersion(const Frame& f, VersionFields& out, std::string* bad) const {
  if (check(version_, f, bad) != DecodeStatus::kOk) return DecodeStatus::kWrongDlc;
  bool ok = true;
  out = VersionFields();
  for (const auto& kv : version_sigs_) {
    double v = 0.0;
    value(kv.second, f, v, bad, ok);
    const int i = static_cast<int>(std::lround(v));
    if (kv.first == "major") out.major = i;
    else if (kv.first == "minor") out.minor = i;
    else if (kv.first == "patch") out.patch = i;
    else if (kv.first == "extended_range") out.extended_range = i;
    else if (kv.first == "country_code") out.country_code = i;
  }
  return ok ? DecodeStatus::kOk : DecodeStatus::kOutOfRange;
}

namespace {
Frame blank(uint32_t id, bool extended, unsigned dlc) {
  Frame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<uint8_t>(dlc);
  return f;
}
}  // namespace

bool RadarProtocol::encodeStatus(int sensor_id, unsigned count, unsigned counter, Frame& out) const {
  out = blank(radarId("status", sensor_id), status_.extended, status_.dlc);
  // Fill the count signals in order, each up to its maximum.
  unsigned left = count;
  for (const auto& s : count_sigs_) {
    const unsigned cap = static_cast<unsigned>((1ull << std::min(31u, s.codec.length())) - 1ull);
    const unsigned take = std::min(left, cap);
    if (!s.codec.encode(take, out.data.data(), out.len)) return false;
    left -= take;
  }
  if (left != 0) return false;
  if (counter_sig_.present) {
    const unsigned wrap = static_cast<unsigned>(1ull << std::min(31u, counter_sig_.codec.length()));
    if (!counter_sig_.codec.encode(counter % wrap, out.data.data(), out.len)) return false;
  }
  return true;
}

bool RadarProtocol::encodeDetection(int sensor_id, const DetectionFields& d, Frame& out) const {
  out = blank(radarId("detection", sensor_id), detection_.extended, detection_.dlc);
  uint8_t* p = out.data.data();
  const unsigned n = out.len;
  bool ok = det_id_.codec.encode(d.id, p, n);
  if (polar_) {
    ok = ok && det_range_.codec.encode(d.range, p, n) && det_azimuth_.codec.encode(d.azimuth / azimuth_scale_, p, n);
  } else {
    ok = ok && det_x_.codec.encode(d.x, p, n) && det_y_.codec.encode(d.y, p, n);
  }
  if (radial_) {
    ok = ok && det_rr_.codec.encode(d.range_rate, p, n);
  } else {
    ok = ok && det_vx_.codec.encode(d.vx, p, n) && det_vy_.codec.encode(d.vy, p, n);
  }
  ok = ok && det_rcs_.codec.encode(d.rcs, p, n);
  if (det_dyn_.present) ok = ok && det_dyn_.codec.encode(d.dyn_prop < 0 ? 1 : d.dyn_prop, p, n);
  return ok;
}

bool RadarProtocol::encodeQuality(int sensor_id, const QualityFields& q, Frame& out) const {
  if (!quality_.present) return false;
  out = blank(radarId("quality", sensor_id), quality_.extended, quality_.dlc);
  uint8_t* p = out.data.data();
  const unsigned n = out.len;
  bool ok = q_id_.codec.encode(q.id, p, n);
  auto put = [&](const Sig& s, double v) {
    if (s.present && v >= 0.0) ok = ok && s.codec.encode(v, p, n);
  };
  put(q_dlong_, q.dist_long_rms);
  put(q_dlat_, q.dist_lat_rms);
  put(q_vlong_, q.vrel_long_rms);
  put(q_vlat_, q.vrel_lat_rms);
  put(q_pdh0_, q.pdh0);
  put(q_ambig_, q.ambig_state);
  put(q_invalid_, q.invalid_state);
  return ok;
}

bool RadarProtocol::encodeSpeed(double speed, Frame& out, int sensor_id) const {
  const uint32_t off = vehicle_per_sensor_ ? static_cast<uint32_t>(sensor_id) << sensor_shift_ : 0u;
  out = blank(speed_msg_.base_id + off, speed_msg_.extended, speed_msg_.dlc);
  bool ok = speed_.codec.encode(std::fabs(speed) / speed_scale_, out.data.data(), out.len);
  if (speed_dir_.present) {
    const int dir = speed < 0.0 ? backward_value_ : (std::fabs(speed) < 1e-9 ? 0 : 1);
    ok = ok && speed_dir_.codec.encode(dir, out.data.data(), out.len);
  }
  return ok;
}

bool RadarProtocol::encodeYawRate(double yaw_rate, Frame& out, int sensor_id) const {
  const uint32_t off = vehicle_per_sensor_ ? static_cast<uint32_t>(sensor_id) << sensor_shift_ : 0u;
  out = blank(yaw_msg_.base_id + off, yaw_msg_.extended, yaw_msg_.dlc);
  return yaw_.codec.encode(yaw_rate / yaw_scale_, out.data.data(), out.len);
}

bool RadarProtocol::encodeRadarState(int sensor_id, const RadarStateFields& st, Frame& out) const {
  if (!state_.present) return false;
  out = blank(radarId("state", sensor_id), state_.extended, state_.dlc);
  bool ok = true;
  auto put = [&](const char* name, double v) {
    const Sig* s = field(state_sigs_, name);
    if (s && v >= 0.0) ok = ok && s->codec.encode(v, out.data.data(), out.len);
  };
  put("output_type", st.output_type);
  put("send_quality", st.send_quality);
  put("send_ext_info", st.send_ext_info);
  put("max_distance", st.max_distance);
  put("sensor_id", st.sensor_id);
  put("motion_rx", st.motion_rx);
  put("sort_index", st.sort_index);
  put("radar_power", st.radar_power);
  put("rcs_threshold", st.rcs_threshold);
  put("ctrl_relay", st.ctrl_relay);
  put("nvm_read", st.nvm_read);
  put("nvm_write", st.nvm_write);
  put("persistent_error", st.persistent_error);
  put("interference", st.interference);
  put("temperature_error", st.temperature_error);
  put("temporary_error", st.temporary_error);
  put("voltage_error", st.voltage_error);
  return ok;
}

bool RadarProtocol::encodeVersion(int sensor_id, const VersionFields& vf, Frame& out) const {
  if (!version_.present) return false;
  out = blank(radarId("version", sensor_id), version_.extended, version_.dlc);
  bool ok = true;
  auto put = [&](const char* name, int v) {
    const Sig* s = field(version_sigs_, name);
    if (s && v >= 0) ok = ok && s->codec.encode(v, out.data.data(), out.len);
  };
  put("major", vf.major);
  put("minor", vf.minor);
  put("patch", vf.patch);
  put("extended_range", vf.extended_range);
  put("country_code", vf.country_code);
  return ok;
}

bool RadarProtocol::encodeConfiguration(int sensor_id, const RadarConfigRequest& rq, Frame& out,
                                        std::string* why) const {
  if (!config_msg_.present) {
    if (why) *why = "the protocol mapping has no configuration message";
    return false;
  }
  out = blank(radarId("configuration", sensor_id), config_msg_.extended, config_msg_.dlc);
  auto put = [&](const char* name, double v) {
    if (v < 0.0) return true;
    const Sig* s = field(config_sigs_, name);
    const Sig* valid = field(config_sigs_, (std::string(name) + "_valid").c_str());
    if (!s) {
      if (why) *why = std::string("the configuration mapping has no signal for ") + name;
      return false;
    }
    if (!s->codec.inRange(v) || !s->codec.encode(v, out.data.data(), out.len)) {
      if (why) *why = std::string(name) + " = " + std::to_string(v) + " does not fit " + s->codec.name();
      return false;
    }
    if (valid && !valid->codec.encode(1.0, out.data.data(), out.len)) return false;
    return true;
  };
  return put("sensor_id", rq.sensor_id) && put("output_type", rq.output_type) && put("send_quality", rq.send_quality) &&
         put("send_ext_info", rq.send_ext_info) && put("max_distance", rq.max_distance) &&
         put("rcs_threshold", rq.rcs_threshold) && put("radar_power", rq.radar_power) &&
         put("sort_index", rq.sort_index) && put("store_in_nvm", rq.store_in_nvm);
}

}  // namespace can
}  // namespace radar_slam
