#include "radar_slam/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "radar_slam/package_paths.h"
#include "radar_slam/sim/trajectory.h"
#include "radar_slam/yaml_reader.h"

namespace radar_slam {
namespace sim {

namespace {

std::string dirOf(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? std::string(".") : path.substr(0, p);
}
std::string resolve(const std::string& dir, const std::string& p) { return (p.empty() || p[0] == '/') ? p : dir + "/" + p; }

Point2D point(const YamlReader& r, const YAML::Node& n, const std::string& field) {
  if (!n || !n.IsSequence() || n.size() != 2) throw ConfigError(r.file(), field, "must be [x, y] in metres");
  try {
    return {n[0].as<double>(), n[1].as<double>()};
  } catch (const YAML::Exception&) {
    throw ConfigError(r.file(), field, "must be [x, y] in metres");
  }
}

double finiteOrNone(const YamlReader& r, const YAML::Node& m, const std::string& key, const std::string& field) {
  const YAML::Node v = m[key];
  if (!v) throw ConfigError(r.file(), field, "missing (a number, or ~ for none)");
  if (v.IsNull()) return Material::kNone;
  return r.get<double>(m, key, field);
}

std::vector<Material> loadMaterials(const std::string& path) {
  const YAML::Node root = YamlReader::loadFile(path);
  YamlReader r(path);
  const YAML::Node ms = root["materials"];
  if (!ms || !ms.IsMap() || ms.size() == 0) throw ConfigError(path, "materials", "missing or empty");
  std::vector<Material> out;
  for (const auto& kv : ms) {
    Material m;
    m.name = kv.first.as<std::string>();
    const std::string f = "materials." + m.name;
    const YAML::Node n = kv.second;
    if (!n || !n.IsMap() || n.size() == 0) throw ConfigError(path, f, "has no parameters");
    m.rcs_mean_dbsm = r.get<double>(n, "rcs_mean_dbsm", f + ".rcs_mean_dbsm");
    m.rcs_sigma_db = r.get<double>(n, "rcs_sigma_db", f + ".rcs_sigma_db");
    m.angle_exponent = r.get<double>(n, "angle_exponent", f + ".angle_exponent");
    m.scatterer_spacing = r.get<double>(n, "scatterer_spacing", f + ".scatterer_spacing");
    m.corner_rcs_dbsm = finiteOrNone(r, n, "corner_rcs_dbsm", f + ".corner_rcs_dbsm");
    m.specular_rcs_dbsm = finiteOrNone(r, n, "specular_rcs_dbsm", f + ".specular_rcs_dbsm");
    m.reflection_loss_db = r.get<double>(n, "reflection_loss_db", f + ".reflection_loss_db");
    if (!(m.scatterer_spacing > 0.0)) throw ConfigError(path, f + ".scatterer_spacing", "must be > 0 m");
    if (m.rcs_sigma_db < 0.0) throw ConfigError(path, f + ".rcs_sigma_db", "must be >= 0 dB");
    if (m.angle_exponent < 0.0) throw ConfigError(path, f + ".angle_exponent", "must be >= 0");
    if (m.reflection_loss_db < 0.0) throw ConfigError(path, f + ".reflection_loss_db", "must be >= 0 dB");
    out.push_back(m);
  }
  return out;
}

ObjectKind kindOf(const std::string& s) {
  static const std::map<std::string, ObjectKind> k = {
      {"wall", ObjectKind::kWall},       {"corrugated_wall", ObjectKind::kCorrugatedWall},
      {"door", ObjectKind::kDoor},       {"column", ObjectKind::kColumn},
      {"car", ObjectKind::kCar},         {"snow_bank", ObjectKind::kSnowBank},
      {"pole", ObjectKind::kPole},       {"pedestrian", ObjectKind::kPedestrian}};
  const auto it = k.find(s);
  return it == k.end() ? ObjectKind::kNone : it->second;
}

struct WorldBuilder {
  World& w;
  const YamlReader& r;
  uint64_t seed;
  std::set<std::string> names;

  int material(const YAML::Node& n, const std::string& field, const std::string& dflt) {
    const std::string name = r.getOr<std::string>(n, "material", field, dflt);
    if (name.empty()) throw ConfigError(r.file(), field, "missing");
    for (size_t i = 0; i < w.materials.size(); ++i)
      if (w.materials[i].name == name) return static_cast<int>(i);
    throw ConfigError(r.file(), field, "unknown material '" + name + "' (not in the materials file)");
  }

  void object(const YAML::Node& n, const std::string& f, const std::string& dflt_kind, const std::string& dflt_mat) {
    if (!n.IsMap()) throw ConfigError(r.file(), f, "must be a mapping");
    WorldObject o;
    o.name = r.get<std::string>(n, "name", f + ".name");
    if (!names.insert(o.name).second) throw ConfigError(r.file(), f + ".name", "duplicate object name '" + o.name + "'");
    const std::string kind = r.getOr<std::string>(n, "kind", f + ".kind", dflt_kind);
    o.kind = kindOf(kind);
    if (o.kind == ObjectKind::kNone) throw ConfigError(r.file(), f + ".kind", "unknown kind '" + kind + "'");
    o.material = material(n, f + ".material", dflt_mat);
    o.z = r.getOr<double>(n, "z", f + ".z", 0.64);
    const bool polygon = o.kind == ObjectKind::kColumn || o.kind == ObjectKind::kCar ||
                         o.kind == ObjectKind::kSnowBank || o.kind == ObjectKind::kPole;
    o.mirrored = o.kind == ObjectKind::kColumn || o.kind == ObjectKind::kCar || o.kind == ObjectKind::kPole;
    if (n["center"]) {
      const Point2D c = point(r, n["center"], f + ".center");
      const YAML::Node sz = n["size"];
      const Point2D s = point(r, sz, f + ".size");
      if (!(s.x > 0.0 && s.y > 0.0)) throw ConfigError(r.file(), f + ".size", "must be > 0 m");
      const double yaw = deg2rad(r.getOr<double>(n, "yaw_deg", f + ".yaw_deg", 0.0));
      const Pose2D p{c.x, c.y, yaw};
      const double hx = 0.5 * s.x, hy = 0.5 * s.y;
      o.outline = {transform(p, -hx, -hy), transform(p, hx, -hy), transform(p, hx, hy), transform(p, -hx, hy)};
      o.closed = true;
    } else {
      const YAML::Node pts = n["points"];
      if (!pts || !pts.IsSequence() || pts.size() < 2)
        throw ConfigError(r.file(), f + ".points", "missing (a list of at least two [x, y], or center and size)");
      for (size_t i = 0; i < pts.size(); ++i)
        o.outline.push_back(point(r, pts[i], f + ".points[" + std::to_string(i) + "]"));
      o.closed = r.getOr<bool>(n, "closed", f + ".closed", polygon);
      if (o.closed && o.outline.size() < 3) throw ConfigError(r.file(), f + ".points", "a closed outline needs 3 points");
    }
    for (size_t i = 0; i + 1 < o.outline.size() + (o.closed ? 1 : 0); ++i) {
      const Point2D& a = o.outline[i];
      const Point2D& b = o.outline[(i + 1) % o.outline.size()];
      if (std::hypot(b.x - a.x, b.y - a.y) < 1e-6) throw ConfigError(r.file(), f + ".points", "two equal consecutive points");
    }
    o.thickness = r.getOr<double>(n, "thickness", f + ".thickness", 0.1);
    if (o.kind == ObjectKind::kCorrugatedWall) {
      const YAML::Node pr = n["profile"];
      if (!pr) throw ConfigError(r.file(), f + ".profile", "missing (square wave: period and depth in metres)");
      const double period = r.get<double>(pr, "period", f + ".profile.period");
      const double depth = r.get<double>(pr, "depth", f + ".profile.depth");
      if (!(period > 0.0) || !(depth > 0.0)) throw ConfigError(r.file(), f + ".profile", "period and depth must be > 0 m");
      o.spacing = 0.5 * period;  // the edges of the square wave are its scattering centres
      o.thickness = depth;
    }
    addObject(w, o, seed);
  }
};

RoutePiece piece(const YamlReader& r, const YAML::Node& n, const std::string& f) {
  RoutePiece p;
  if (n["straight"]) {
    p.straight = r.get<double>(n, "straight", f + ".straight");
  } else if (n["turn_deg"]) {
    p.turn = deg2rad(r.get<double>(n, "turn_deg", f + ".turn_deg"));
    p.radius = r.get<double>(n, "radius", f + ".radius");
    p.transition = r.getOr<double>(n, "transition", f + ".transition", 0.0);
    if (p.turn == 0.0) throw ConfigError(r.file(), f + ".turn_deg", "must not be 0");
  } else {
    throw ConfigError(r.file(), f, "must be {straight: m} or {turn_deg: deg, radius: m, transition: m}");
  }
  return p;
}

void loadRoute(World& w, const YamlReader& r, const YAML::Node& n) {
  if (!n) throw ConfigError(r.file(), "route", "missing");
  const YAML::Node st = n["start"];
  w.route.start = {r.get<double>(st, "x", "route.start.x"), r.get<double>(st, "y", "route.start.y"),
                   deg2rad(r.get<double>(st, "yaw_deg", "route.start.yaw_deg"))};
  const YAML::Node ps = n["pieces"];
  if (!ps || !ps.IsSequence() || ps.size() == 0) throw ConfigError(r.file(), "route.pieces", "missing or empty");
  for (size_t i = 0; i < ps.size(); ++i) w.route.pieces.push_back(piece(r, ps[i], "route.pieces[" + std::to_string(i) + "]"));
  w.route.clearance = r.get<double>(n, "clearance", "route.clearance");
  const YAML::Node sp = n["speed"];
  SpeedLimits& L = w.route.speed;
  L.cruise = r.get<double>(sp, "cruise", "route.speed.cruise");
  L.max_lateral_accel = r.get<double>(sp, "max_lateral_accel", "route.speed.max_lateral_accel");
  L.max_accel = r.get<double>(sp, "max_accel", "route.speed.max_accel");
  L.max_decel = r.get<double>(sp, "max_decel", "route.speed.max_decel");
  L.standstill_before = r.get<double>(sp, "standstill_before", "route.speed.standstill_before");
  L.standstill_after = r.get<double>(sp, "standstill_after", "route.speed.standstill_after");
  if (!(L.cruise > 0 && L.max_lateral_accel > 0 && L.max_accel > 0 && L.max_decel > 0))
    throw ConfigError(r.file(), "route.speed", "speeds and accelerations must be > 0");
  try {
    checkLoopCloses(sampleLap(w.route, 0.01));
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();  // "route.pieces[i].field: reason"
    const auto c = m.find(": ");
    throw ConfigError(r.file(), m.substr(0, c), c == std::string::npos ? m : m.substr(c + 2));
  }
}

// The moving objects of one set: {name, kind (car | pedestrian), material,
// size: [length, width], z, speed, path: [[x, y], ...], loop, start_delay}.
void loadMovers(WorldBuilder& b, const YAML::Node& root, const std::string& set) {
  if (set.empty()) return;
  const YamlReader& r = b.r;
  const YAML::Node all = root["movers"];
  if (!all || !all[set]) throw ConfigError(r.file(), "movers." + set, "no such moving-object set");
  const YAML::Node list = all[set];
  if (!list.IsSequence() || list.size() == 0) throw ConfigError(r.file(), "movers." + set, "must be a non-empty list");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string f = "movers." + set + "[" + std::to_string(i) + "]";
    const YAML::Node n = list[i];
    if (!n.IsMap()) throw ConfigError(r.file(), f, "must be a mapping");
    WorldObject o;
    o.name = r.get<std::string>(n, "name", f + ".name");
    if (!b.names.insert(o.name).second) throw ConfigError(r.file(), f + ".name", "duplicate object name '" + o.name + "'");
    const std::string kind = r.getOr<std::string>(n, "kind", f + ".kind", "car");
    o.kind = kindOf(kind);
    if (o.kind != ObjectKind::kCar && o.kind != ObjectKind::kPedestrian)
      throw ConfigError(r.file(), f + ".kind", "must be car or pedestrian (not '" + kind + "')");
    o.material = b.material(n, f + ".material", kind == "car" ? "car" : "");
    o.z = r.getOr<double>(n, "z", f + ".z", 0.64);
    const Point2D size = point(r, n["size"], f + ".size");
    if (!(size.x > 0.0 && size.y > 0.0 && size.x < 20.0 && size.y < 20.0))
      throw ConfigError(r.file(), f + ".size", "must be in (0, 20) m");
    const double hx = 0.5 * size.x, hy = 0.5 * size.y;
    o.outline = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
    const double speed = r.get<double>(n, "speed", f + ".speed");
    if (!(speed > 0.0 && speed <= 20.0)) throw ConfigError(r.file(), f + ".speed", "must be in (0, 20] m/s");
    const YAML::Node pts = n["path"];
    if (!pts || !pts.IsSequence() || pts.size() < 2)
      throw ConfigError(r.file(), f + ".path", "missing (a list of at least two [x, y])");
    std::vector<Point2D> path;
    for (size_t k = 0; k < pts.size(); ++k) {
      path.push_back(point(r, pts[k], f + ".path[" + std::to_string(k) + "]"));
      if (k > 0 && std::hypot(path[k].x - path[k - 1].x, path[k].y - path[k - 1].y) < 0.1)
        throw ConfigError(r.file(), f + ".path[" + std::to_string(k) + "]", "less than 0.1 m from the point before");
    }
    const bool loop = r.getOr<bool>(n, "loop", f + ".loop", false);
    if (loop && std::hypot(path.back().x - path.front().x, path.back().y - path.front().y) < 0.1)
      throw ConfigError(r.file(), f + ".path", "a loop must not repeat its first point at the end");
    const double delay = r.getOr<double>(n, "start_delay", f + ".start_delay", 0.0);
    if (!(delay >= 0.0 && delay < 1e6)) throw ConfigError(r.file(), f + ".start_delay", "must be >= 0 s");
    addMover(b.w, o, path, speed, loop, delay, b.seed);
  }
}

void loadClutter(World& w, const YamlReader& r, const YAML::Node& n) {
  if (!n) return;
  if (!n.IsSequence()) throw ConfigError(r.file(), "clutter", "must be a list");
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string f = "clutter[" + std::to_string(i) + "]";
    ClutterModel c;
    c.name = r.get<std::string>(n[i], "name", f + ".name");
    c.rate_per_cycle = r.get<double>(n[i], "rate_per_cycle", f + ".rate_per_cycle");
    c.min_range = r.get<double>(n[i], "min_range", f + ".min_range");
    c.max_range = r.get<double>(n[i], "max_range", f + ".max_range");
    c.mean_range = r.getOr<double>(n[i], "mean_range", f + ".mean_range", 0.0);
    c.rcs_mean_dbsm = r.get<double>(n[i], "rcs_mean_dbsm", f + ".rcs_mean_dbsm");
    c.rcs_sigma_db = r.get<double>(n[i], "rcs_sigma_db", f + ".rcs_sigma_db");
    c.range_rate_sigma = r.get<double>(n[i], "range_rate_sigma", f + ".range_rate_sigma");
    if (c.rate_per_cycle < 0.0) throw ConfigError(r.file(), f + ".rate_per_cycle", "must be >= 0");
    if (!(c.min_range >= 0.0 && c.max_range > c.min_range)) throw ConfigError(r.file(), f + ".max_range", "must exceed min_range");
    w.clutter.push_back(c);
  }
}

void loadSensors(SimSetup& s, const std::string& path, const VehicleConfig& vehicle) {
  const YAML::Node root = YamlReader::loadFile(path);
  YamlReader r(path);
  const YAML::Node rd = root["radar"];
  if (!rd) throw ConfigError(path, "radar", "missing");
  RadarModelOptions& o = s.radar;
  auto g = [&](const char* key) { return r.get<double>(rd, key, std::string("radar.") + key); };
  s.cycle = g("cycle");
  s.frame_spacing = g("frame_spacing");
  s.burst_max = g("burst_max");
  s.state_period = r.getOr<double>(rd, "state_period", "radar.state_period", 0.0);
  s.pad_dlc8 = r.getOr<bool>(rd, "pad_dlc8", "radar.pad_dlc8", false);
  const bool default_quality = r.getOr<bool>(rd, "send_quality", "radar.send_quality", false);
  if (!(s.state_period >= 0.0)) throw ConfigError(path, "radar.state_period", "must be >= 0 s (0: no RadarState)");
  o.fov = deg2rad(g("fov_deg"));
  o.max_range = g("max_range");
  o.min_range = g("min_range");
  o.ref_snr_db = g("ref_snr_db");
  o.ref_rcs_dbsm = g("ref_rcs_dbsm");
  o.ref_range = g("ref_range");
  o.threshold_db = g("threshold_db");
  o.edge_loss_db = g("edge_loss_db");
  o.elevation_half_width = deg2rad(g("elevation_half_width_deg"));
  o.radar_height = g("radar_height");
  o.range_cell = g("range_cell");
  o.azimuth_cell = deg2rad(g("azimuth_cell_deg"));
  o.max_clusters = r.get<unsigned>(rd, "max_clusters", "radar.max_clusters");
  o.peak_detection = r.get<bool>(rd, "peak_detection", "radar.peak_detection");
  o.range_sigma = g("range_sigma");
  o.azimuth_sigma_boresight = deg2rad(g("azimuth_sigma_boresight_deg"));
  o.azimuth_sigma_edge = deg2rad(g("azimuth_sigma_edge_deg"));
  o.range_rate_sigma = g("range_rate_sigma");
  o.rcs_sigma_db = g("rcs_sigma_db");
  o.max_order = r.get<int>(rd, "max_order", "radar.max_order");
  o.vehicle_loss_db = g("vehicle_loss_db");
  o.ghost_azimuth_spread = deg2rad(g("ghost_azimuth_spread_deg"));
  o.ghosts_per_order = g("ghosts_per_order");
  o.mirror_max_loss_db = g("mirror_max_loss_db");
  if (!(s.cycle > 0.0 && s.cycle <= 1.0)) throw ConfigError(path, "radar.cycle", "must be in (0, 1] s");
  if (!(o.fov > 0.0 && o.fov < kPi)) throw ConfigError(path, "radar.fov_deg", "must be in (0, 180)");
  if (!(o.range_cell > 0.0 && o.azimuth_cell > 0.0)) throw ConfigError(path, "radar.range_cell", "cells must be > 0");
  if (o.max_clusters == 0 || o.max_clusters > 255) throw ConfigError(path, "radar.max_clusters", "must be 1..255");
  if (!(s.frame_spacing > 0.0)) throw ConfigError(path, "radar.frame_spacing", "must be > 0 s");
  if (!(s.burst_max > 0.0 && s.burst_max < vehicle.aggregation.cycle_timeout))
    throw ConfigError(path, "radar.burst_max", "must be > 0 and below the aggregator's cycle_timeout (" + vehicle.source + ")");

  const YAML::Node units = rd["units"];
  if (!units || !units.IsSequence()) throw ConfigError(path, "radar.units", "missing (name and phase_offset per unit)");
  s.phase_offset.assign(vehicle.units.size(), -1.0);
  s.unit_cycle.assign(vehicle.units.size(), s.cycle);
  s.send_quality.assign(vehicle.units.size(), default_quality ? 1 : 0);
  std::set<std::string> seen;
  for (size_t i = 0; i < units.size(); ++i) {
    const std::string f = "radar.units[" + std::to_string(i) + "]";
    const std::string name = r.get<std::string>(units[i], "name", f + ".name");
    if (!seen.insert(name).second) throw ConfigError(path, f + ".name", "duplicate unit name '" + name + "'");
    size_t pos = vehicle.units.size();
    for (size_t k = 0; k < vehicle.units.size(); ++k)
      if (vehicle.units[k].name == name) pos = k;
    if (pos == vehicle.units.size())
      throw ConfigError(path, f + ".name", "unit '" + name + "' is not in the vehicle configuration " + vehicle.source);
    const double ph = r.get<double>(units[i], "phase_offset", f + ".phase_offset");
    const double cyc = r.getOr<double>(units[i], "cycle", f + ".cycle", s.cycle);
    if (!(cyc > 0.0 && cyc <= 1.0)) throw ConfigError(path, f + ".cycle", "must be in (0, 1] s");
    if (!(ph >= 0.0 && ph < cyc)) throw ConfigError(path, f + ".phase_offset", "must be in [0, cycle)");
    s.phase_offset[pos] = ph;
    s.unit_cycle[pos] = cyc;
    s.send_quality[pos] = r.getOr<bool>(units[i], "send_quality", f + ".send_quality", default_quality) ? 1 : 0;
  }
  for (size_t k = 0; k < vehicle.units.size(); ++k)
    if (s.phase_offset[k] < 0.0) throw ConfigError(path, "radar.units", "no entry for unit '" + vehicle.units[k].name + "'");

  const YAML::Node od = root["odometry"];
  if (!od) throw ConfigError(path, "odometry", "missing");
  auto go = [&](const char* key) { return r.get<double>(od, key, std::string("odometry.") + key); };
  OdometryModelOptions& q = s.odometry;
  q.rate = go("rate");
  q.phase = go("phase");
  q.speed_scale_error = go("speed_scale_error");
  q.speed_noise_sigma = go("speed_noise_sigma");
  q.gyro_scale_error = go("gyro_scale_error");
  q.gyro_bias = deg2rad(go("gyro_bias_deg_s"));
  q.gyro_bias_walk = deg2rad(go("gyro_bias_walk_deg_s_sqrt_s"));
  q.gyro_noise_sigma = deg2rad(go("gyro_noise_sigma_deg_s"));
  if (!(q.rate > 0.0 && q.rate <= 1000.0)) throw ConfigError(path, "odometry.rate", "must be in (0, 1000] Hz");
  if (!(q.phase >= 0.0 && q.phase < 1.0 / q.rate)) throw ConfigError(path, "odometry.phase", "must be in [0, 1/rate)");
}

}  // namespace

std::string defaultWorldsDir() { return configDir() + "/worlds"; }

std::vector<Scenario> loadScenarios(const std::string& dir) {
  const std::string path = dir + "/scenarios.yaml";
  const YAML::Node root = YamlReader::loadFile(path);
  YamlReader r(path);
  const YAML::Node list = root["scenarios"];
  if (!list || !list.IsSequence() || list.size() == 0) throw ConfigError(path, "scenarios", "missing or empty");
  std::vector<Scenario> out;
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string f = "scenarios[" + std::to_string(i) + "]";
    Scenario s;
    s.name = r.get<std::string>(list[i], "name", f + ".name");
    if (!names.insert(s.name).second) throw ConfigError(path, f + ".name", "duplicate scenario '" + s.name + "'");
    s.description = r.getOr<std::string>(list[i], "description", f + ".description", "");
    s.world_file = resolve(dir, r.get<std::string>(list[i], "world", f + ".world"));
    s.cars = r.get<std::string>(list[i], "cars", f + ".cars");
    s.reflectors = r.get<std::string>(list[i], "reflectors", f + ".reflectors");
    s.movers = r.getOr<std::string>(list[i], "movers", f + ".movers", "");
    out.push_back(s);
  }
  return out;
}

void checkMovers(const World& w, const std::string& set) {
  if (w.movers.empty()) return;
  const std::vector<PathSample> lap = sampleLap(w.route, 0.25);
  auto segDist = [](const Point2D& p, const Point2D& a, const Point2D& b) {
    const double sx = b.x - a.x, sy = b.y - a.y, l2 = sx * sx + sy * sy;
    double t = l2 > 0.0 ? ((p.x - a.x) * sx + (p.y - a.y) * sy) / l2 : 0.0;
    t = std::max(0.0, std::min(1.0, t));
    return std::hypot(a.x + t * sx - p.x, a.y + t * sy - p.y);
  };
  for (size_t i = 0; i < w.movers.size(); ++i) {
    const Mover& m = w.movers[i];
    const std::string f = "movers." + set + "[" + std::to_string(i) + "]";
    // The outline's points every 0.25 m, in the mover's frame.
    std::vector<Point2D> body;
    for (const Segment& g : m.segments) {
      const int k = std::max(1, static_cast<int>(std::ceil(g.length / 0.25)));
      for (int j = 0; j < k; ++j) body.push_back({g.a.x + (g.b.x - g.a.x) * j / k, g.a.y + (g.b.y - g.a.y) * j / k});
    }
    // Poses along one period of its motion, every 0.25 m of travel.
    double length = 0.0;
    for (size_t k = 0; k + 1 < m.path.size(); ++k)
      length += std::hypot(m.path[k + 1].x - m.path[k].x, m.path[k + 1].y - m.path[k].y);
    if (m.loop) length += std::hypot(m.path.front().x - m.path.back().x, m.path.front().y - m.path.back().y);
    const double period = (m.loop ? length : 2.0 * length) / m.speed;
    const int steps = static_cast<int>(std::ceil(period * m.speed / 0.25));
    for (int k = 0; k <= steps; ++k) {
      const MoverState st = moverState(m, m.start_delay + period * k / steps + 1e-9);
      for (const Point2D& q : body) {
        const Point2D p = transform(st.pose, q.x, q.y);
        auto fail = [&](const std::string& what, double d) {
          char buf[160];
          std::snprintf(buf, sizeof(buf), "its outline passes %.2f m from %s at (%.2f, %.2f)", d, what.c_str(), p.x, p.y);
          throw ConfigError(w.source, f, buf);
        };
        for (const Segment& s : w.segments) {
          const double d = segDist(p, s.a, s.b);
          if (d < 0.2) fail("'" + w.object(s.object).name + "' (0.20 m needed)", d);
        }
        for (const PathSample& ps : lap) {
          const double d = std::hypot(ps.pose.x - p.x, ps.pose.y - p.y);
          if (d < w.route.clearance) fail("the route (its clearance, " + std::to_string(w.route.clearance).substr(0, 4) + " m)", d);
        }
      }
    }
  }
}

void checkRoute(const World& w) {
  const std::vector<PathSample> lap = sampleLap(w.route, 0.05);
  for (const PathSample& p : lap) {
    auto fail = [&](const std::string& what, double d) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.2f m", d);
      throw ConfigError(w.source, "route.pieces[" + std::to_string(p.piece) + "]",
                        "passes " + std::string(buf) + " from '" + what + "' (clearance " +
                            std::to_string(w.route.clearance).substr(0, 4) + " m) at (" +
                            std::to_string(p.pose.x).substr(0, 6) + ", " + std::to_string(p.pose.y).substr(0, 6) + ")");
    };
    for (const Segment& s : w.segments) {
      const double sx = s.b.x - s.a.x, sy = s.b.y - s.a.y;
      double t = ((p.pose.x - s.a.x) * sx + (p.pose.y - s.a.y) * sy) / (s.length * s.length);
      t = std::max(0.0, std::min(1.0, t));
      const double d = std::hypot(s.a.x + t * sx - p.pose.x, s.a.y + t * sy - p.pose.y);
      if (d < w.route.clearance) fail(w.object(s.object).name, d);
    }
    for (const Scatterer& sc : w.scatterers) {
      if (sc.type != ScattererType::kReflector) continue;
      const double d = std::hypot(sc.p.x - p.pose.x, sc.p.y - p.pose.y);
      if (d < w.route.clearance) fail(w.object(sc.object).name, d);
    }
  }
}

SimSetup loadSetup(const std::string& dir, const std::string& name, const VehicleConfig& vehicle, uint64_t seed) {
  SimSetup s;
  const std::vector<Scenario> all = loadScenarios(dir);
  bool found = false;
  std::string names;
  for (const auto& sc : all) {
    names += (names.empty() ? "" : ", ") + sc.name;
    if (sc.name == name) {
      s.scenario = sc;
      found = true;
    }
  }
  if (!found) throw ConfigError(dir + "/scenarios.yaml", "scenarios", "unknown scenario '" + name + "' (known: " + names + ")");

  const std::string wf = s.scenario.world_file;
  const YAML::Node root = YamlReader::loadFile(wf);
  if (!root.IsMap()) throw ConfigError(wf, "(top level)", "must be a mapping");
  YamlReader r(wf);
  const std::string wdir = dirOf(wf);
  s.materials_file = resolve(wdir, r.get<std::string>(root, "materials", "materials"));
  s.sensors_file = resolve(wdir, r.get<std::string>(root, "sensors", "sensors"));
  World& w = s.world;
  w.scenario = name;
  w.source = wf;
  w.description = r.getOr<std::string>(root, "description", "description", "");
  w.materials = loadMaterials(s.materials_file);
  loadSensors(s, s.sensors_file, vehicle);

  WorldBuilder b{w, r, seed, {}};
  const YAML::Node objs = root["objects"];
  if (!objs || !objs.IsSequence() || objs.size() == 0) throw ConfigError(wf, "objects", "missing or empty");
  for (size_t i = 0; i < objs.size(); ++i) b.object(objs[i], "objects[" + std::to_string(i) + "]", "", "");

  const YAML::Node cars = root["cars"];
  if (!cars || !cars[s.scenario.cars])
    throw ConfigError(wf, "cars." + s.scenario.cars, "no such car configuration (scenario '" + name + "')");
  const YAML::Node cl = cars[s.scenario.cars];
  if (!cl.IsSequence()) throw ConfigError(wf, "cars." + s.scenario.cars, "must be a list of cars");
  for (size_t i = 0; i < cl.size(); ++i)
    b.object(cl[i], "cars." + s.scenario.cars + "[" + std::to_string(i) + "]", "car", "car");

  const YAML::Node rf = root["reflectors"];
  if (!rf) throw ConfigError(wf, "reflectors", "missing (placements and settings)");
  const YAML::Node settings = rf["settings"];
  if (!settings || !settings[s.scenario.reflectors])
    throw ConfigError(wf, "reflectors.settings." + s.scenario.reflectors, "no such reflector setting (scenario '" + name + "')");
  const YAML::Node height = settings[s.scenario.reflectors];
  if (!height.IsNull()) {
    const double z = r.get<double>(settings, s.scenario.reflectors, "reflectors.settings." + s.scenario.reflectors);
    const double hw = deg2rad(r.get<double>(rf, "pattern_half_width_deg", "reflectors.pattern_half_width_deg"));
    const YAML::Node pl = rf["placements"];
    if (!pl || !pl.IsSequence()) throw ConfigError(wf, "reflectors.placements", "missing");
    int mat = b.material(rf, "reflectors.material", "");
    for (size_t i = 0; i < pl.size(); ++i) {
      const std::string f = "reflectors.placements[" + std::to_string(i) + "]";
      WorldObject o;
      o.name = r.get<std::string>(pl[i], "name", f + ".name");
      if (!b.names.insert(o.name).second) throw ConfigError(wf, f + ".name", "duplicate object name '" + o.name + "'");
      o.kind = ObjectKind::kReflector;
      o.material = mat;
      o.z = z;
      o.mirrored = true;
      o.outline = {point(r, pl[i]["position"], f + ".position")};
      o.yaw = deg2rad(r.get<double>(pl[i], "yaw_deg", f + ".yaw_deg"));
      o.edge = r.get<double>(pl[i], "edge", f + ".edge");
      if (!(o.edge > 0.0 && o.edge < 2.0)) throw ConfigError(wf, f + ".edge", "must be in (0, 2) m");
      o.pattern_half_width = hw;
      addObject(w, o, seed);
    }
  }
  loadMovers(b, root, s.scenario.movers);
  loadRoute(w, r, root["route"]);
  loadClutter(w, r, root["clutter"]);
  checkRoute(w);
  checkMovers(w, s.scenario.movers);
  return s;
}

}  // namespace sim
}  // namespace radar_slam
