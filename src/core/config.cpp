#include "radar_slam/config.h"

#include "radar_slam/yaml_reader.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace radar_slam {

namespace {

std::string dirOf(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? std::string(".") : path.substr(0, p);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return base_dir + "/" + p;
}

}  // namespace

YamlReader::YamlReader(const std::string& file) : file_(file) {}

YAML::Node YamlReader::loadFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError(path, "(file)", "cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return loadText(ss.str(), path);
}

YAML::Node YamlReader::loadText(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
}

const UnitConfig* VehicleConfig::unitByIndex(int index) const {
  for (const auto& u : units)
    if (u.index == index) return &u;
  return nullptr;
}

VehicleConfig parseVehicleConfig(const std::string& yaml_text, const std::string& source,
                                 const std::string& base_dir) {
  const YAML::Node root = YamlReader::loadText(yaml_text, source);
  if (!root.IsMap()) throw ConfigError(source, "(top level)", "must be a mapping");
  YamlReader r(source);
  VehicleConfig c;
  c.source = source;
  if (root["frames"]) {
    c.base_frame = r.getOr<std::string>(root["frames"], "base_link", "frames.base_link", c.base_frame);
    c.odom_frame = r.getOr<std::string>(root["frames"], "odom", "frames.odom", c.odom_frame);
    c.map_frame = r.getOr<std::string>(root["frames"], "map", "frames.map", c.map_frame);
  }
  const YAML::Node proto = root["protocol"];
  if (!proto) throw ConfigError(source, "protocol", "missing");
  c.dbc_file = resolve(base_dir, r.get<std::string>(proto, "dbc", "protocol.dbc"));
  c.mapping_file = resolve(base_dir, r.get<std::string>(proto, "mapping", "protocol.mapping"));

  r.readSection(root["aggregation"], "aggregation", AggregatorOptions::table(), c.aggregation);
  try {
    c.aggregation.validate();
  } catch (const OptionError& e) {  // "aggregation.quality_wait: must be below cycle_timeout"
    const std::string w = e.what();
    const auto colon = w.find(": ");
    throw ConfigError(source, w.substr(0, colon), colon == std::string::npos ? w : w.substr(colon + 2));
  }

  const YAML::Node units = root["units"];
  if (!units || !units.IsSequence() || units.size() == 0)
    throw ConfigError(source, "units", "missing or empty (a list of radar units)");
  std::set<std::string> names, frames;
  std::set<int> indices;
  std::set<std::pair<std::string, int>> addresses;
  for (size_t i = 0; i < units.size(); ++i) {
    const YAML::Node u = units[i];
    const std::string f = "units[" + std::to_string(i) + "]";
    UnitConfig uc;
    uc.name = r.get<std::string>(u, "name", f + ".name");
    const std::string fu = "units[" + uc.name + "]";
    uc.index = r.get<int>(u, "index", fu + ".index");
    uc.frame_id = r.get<std::string>(u, "frame_id", fu + ".frame_id");
    uc.can_interface = r.get<std::string>(u, "can_interface", fu + ".can_interface");
    uc.sensor_id = r.get<int>(u, "sensor_id", fu + ".sensor_id");
    uc.latency = r.get<double>(u, "latency", fu + ".latency");
    const YAML::Node v = u["vcs_ned"];
    if (!v) throw ConfigError(source, fu + ".vcs_ned", "missing (Table 4.1 mounting)");
    uc.vcs_ned.x = r.get<double>(v, "x", fu + ".vcs_ned.x");
    uc.vcs_ned.y = r.get<double>(v, "y", fu + ".vcs_ned.y");
    uc.vcs_ned.z = r.get<double>(v, "z", fu + ".vcs_ned.z");
    uc.vcs_ned.pitch_deg = r.get<double>(v, "pitch_deg", fu + ".vcs_ned.pitch_deg");
    uc.vcs_ned.roll_deg = r.get<double>(v, "roll_deg", fu + ".vcs_ned.roll_deg");
    uc.vcs_ned.yaw_deg = r.get<double>(v, "yaw_deg", fu + ".vcs_ned.yaw_deg");
    const std::pair<const char*, double> mount[] = {{"x", uc.vcs_ned.x}, {"y", uc.vcs_ned.y}, {"z", uc.vcs_ned.z},
                                                    {"yaw_deg", uc.vcs_ned.yaw_deg}};
    for (const auto& m : mount)
      if (!std::isfinite(m.second) || std::fabs(m.second) > 1000.0)
        throw ConfigError(source, fu + ".vcs_ned." + m.first, "must be a finite number (|value| <= 1000)");
    if (uc.vcs_ned.pitch_deg != 180.0 || uc.vcs_ned.roll_deg != 0.0)
      throw ConfigError(source, fu + ".vcs_ned.pitch_deg",
                        "only the Table 4.1 mounting (pitch 180, roll 0: z-up sensor in the z-down VCS) is supported");
    uc.mount = nedToFlu(uc.vcs_ned);
    if (uc.sensor_id < 0 || uc.sensor_id > 7) throw ConfigError(source, fu + ".sensor_id", "must be 0..7");
    if (uc.index < 0 || uc.index > 255) throw ConfigError(source, fu + ".index", "must be 0..255");
    if (!(uc.latency >= 0.0 && uc.latency <= 1.0)) throw ConfigError(source, fu + ".latency", "must be in [0, 1] s");
    if (!names.insert(uc.name).second) throw ConfigError(source, fu + ".name", "duplicate unit name");
    if (!frames.insert(uc.frame_id).second) throw ConfigError(source, fu + ".frame_id", "duplicate frame id");
    if (!indices.insert(uc.index).second) throw ConfigError(source, fu + ".index", "duplicate unit index");
    if (!addresses.insert({uc.can_interface, uc.sensor_id}).second)
      throw ConfigError(source, fu + ".sensor_id", "another unit uses this sensor id on " + uc.can_interface);
    c.units.push_back(uc);
  }
  return c;
}

VehicleConfig loadVehicleConfig(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError(path, "(file)", "cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return parseVehicleConfig(ss.str(), path, dirOf(path));
}

}  // namespace radar_slam
