#include "radar_slam/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "radar_slam/can/candump.h"
#include "radar_slam/sim/odometry_model.h"

namespace radar_slam {
namespace sim {

const OptionTable<SimulatorOptions>& SimulatorOptions::table() {
  using O = SimulatorOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.integer("laps", [](O& o) -> int& { return o.laps; }, 1, 1000, "laps", "laps of the route");
    // --speed 0.001 once wrote ~33 h of data without a word.
    t.real("speed", [](O& o) -> double& { return o.speed; }, 0.2, 8.0, "m/s",
           "cruise speed; route: the route's own (2.5 in the garages)")
        .word("route", 0);
    t.integer("seed", [](O& o) -> int& { return o.seed; }, 0, std::numeric_limits<int>::max(), "",
              "random seed (the same seed gives byte-identical files)");
    t.real("start_time", [](O& o) -> double& { return o.start_time; }, 1.0, 4e9, "s",
           "time of the first sample, since the epoch");
    return t;
  }();
  return t;
}

namespace {
// The options' bounds hold the route's own cruise speed too (a world file's).
double cruiseSpeed(const SimSetup& s, const SimulatorOptions& o) {
  const OptionTable<SimulatorOptions>& t = SimulatorOptions::table();
  t.checkBounds(o, "simulator option ");
  if (o.speed > 0.0) return o.speed;
  SimulatorOptions route = o;
  route.speed = s.world.route.speed.cruise;
  try {
    t.checkBounds(route, "");
  } catch (const OptionError& e) {
    throw OptionError(s.world.source + ": route.speed.cruise: " + std::to_string(route.speed) +
                      " m/s is outside the simulator's speed bounds");
  }
  return route.speed;
}

struct Pending {
  int64_t stamp_us;
  uint64_t seq;
  can::Frame frame;
};

void formatStamp(char* buf, size_t n, int64_t us) {
  std::snprintf(buf, n, "%lld.%06lld", static_cast<long long>(us / 1000000), static_cast<long long>(us % 1000000));
}
}  // namespace

Simulator::Simulator(const SimSetup& setup, const VehicleConfig& vehicle, const can::RadarProtocol& protocol,
                     const SimulatorOptions& o)
    : setup_(setup),
      vehicle_(vehicle),
      protocol_(protocol),
      o_(o),
      traj_(setup.world.route, o.laps, cruiseSpeed(setup, o), 0.0) {}

SimulationSummary Simulator::run(std::ostream* candump, std::ostream* labels, std::vector<OdometrySample>* odom,
                                 const std::function<void(double)>& progress, const CycleHook& hook) {
  const size_t n_units = vehicle_.units.size();
  RadarModel radar(setup_.world, setup_.radar);
  OdometryModel odo(setup_.odometry, o_.seed);
  std::vector<Rng> unit_rng;
  for (size_t u = 0; u < n_units; ++u) unit_rng.emplace_back(o_.seed, 100 + u);

  const int64_t t0_us = static_cast<int64_t>(std::llround(o_.start_time * 1e6));
  const int64_t spacing_us = std::max<int64_t>(1, std::llround(setup_.frame_spacing * 1e6));
  const int64_t burst_us = std::llround(setup_.burst_max * 1e6);
  const int64_t end_us = static_cast<int64_t>(std::llround(traj_.endTime() * 1e6));  // relative
  const double odo_period = 1.0 / setup_.odometry.rate;
  const int64_t odo_phase_us = std::llround(setup_.odometry.phase * 1e6);
  const int64_t state_us = std::llround(setup_.state_period * 1e6);
  const bool states = state_us > 0 && protocol_.hasRadarState();

  SimulationSummary sum;
  sum.unit_detections.assign(n_units, 0);
  sum.start = o_.start_time;
  sum.lap_times = traj_.lapTimes();
  sum.distance = traj_.distance();
  sum.lap_length = traj_.lapLength();
  sum.max_yaw_rate = traj_.maxYawRate();

  std::vector<Pending> buf;
  uint64_t seq = 0;
  can::CandumpWriter writer(candump ? *candump : std::cout);
  can::Received rec;
  rec.iface = vehicle_.units.empty() ? "can0" : vehicle_.units.front().can_interface;
  auto push = [&](int64_t rel_us, can::Frame f) {
    if (setup_.pad_dlc8 && !f.fd && f.len < 8) f.len = 8;  // the payload beyond the message is zero
    buf.push_back({t0_us + rel_us, seq++, f});
  };
  auto flush = [&](int64_t before_abs_us) {
    std::sort(buf.begin(), buf.end(), [](const Pending& a, const Pending& b) {
      return a.stamp_us != b.stamp_us ? a.stamp_us < b.stamp_us : a.seq < b.seq;
    });
    size_t k = 0;
    for (; k < buf.size() && buf[k].stamp_us < before_abs_us; ++k) {
      if (candump) {
        rec.stamp_us = buf[k].stamp_us;
        rec.frame = buf[k].frame;
        writer.write(rec);
      }
      ++sum.frames;
    }
    buf.erase(buf.begin(), buf.begin() + static_cast<long>(k));
  };

  // Each unit cycles on its own clock (the units are not synchronised); the
  // radars start one cycle after the odometry, so that odom -> base_link
  // covers the first cloud. RadarState + VersionID every state_period.
  struct UnitClock {
    int64_t cycle_us = 0, phase_us = 0, latency_us = 0, next_tm = 0, next_state = 0;
    uint64_t j = 1;
  };
  std::vector<UnitClock> clk(n_units);
  for (size_t u = 0; u < n_units; ++u) {
    clk[u].cycle_us = std::max<int64_t>(1, std::llround(setup_.unit_cycle[u] * 1e6));
    clk[u].phase_us = std::llround(setup_.phase_offset[u] * 1e6);
    clk[u].latency_us = std::llround(vehicle_.units[u].latency * 1e6);
    clk[u].next_tm = clk[u].cycle_us + clk[u].phase_us;
    clk[u].next_state = states ? clk[u].phase_us + clk[u].cycle_us / 2 : INT64_MAX;
  }
  // The vehicle sends its frames to every unit's sensor id when the protocol has per-sensor copies.
  std::vector<int> vehicle_ids = {vehicle_.units.empty() ? 0 : vehicle_.units.front().sensor_id};
  if (protocol_.vehiclePerSensor()) {
    vehicle_ids.clear();
    for (const auto& u : vehicle_.units) vehicle_ids.push_back(u.sensor_id);
  }
  auto quality_code = [](double sigma) {  // the ARS408 rms table: 0.005 m (or m/s) x 1.2885^code
    if (!(sigma > 0.005)) return 0.0;
    return std::min(30.0, std::ceil(std::log(sigma / 0.005) / std::log(1.2885)));
  };
  const double dlong_code = quality_code(setup_.radar.range_sigma);
  const double vrel_code = quality_code(setup_.radar.range_rate_sigma);

  std::vector<SimDetection> dets;
  std::vector<can::Frame> frames, quality;
  char line[160], stamp[32];
  int64_t next_odo = 0;  // index of the next odometry sample
  auto odoTime = [&](int64_t n) { return std::llround(static_cast<double>(n) * odo_period * 1e6) + odo_phase_us; };
  can::Frame f;
  const double total_us = static_cast<double>(std::max<int64_t>(1, end_us));
  uint64_t events = 0;
  while (true) {
    // The earliest pending event: odometry first on a tie, then the units in order.
    const int64_t t_odo = odoTime(next_odo) <= end_us ? odoTime(next_odo) : INT64_MAX;
    int64_t t_next = t_odo;
    int who = -1;  // -1 odometry, u unit cycle, n_units + u unit state
    for (size_t u = 0; u < n_units; ++u) {
      if (clk[u].next_tm <= end_us && clk[u].next_tm < t_next) {
        t_next = clk[u].next_tm;
        who = static_cast<int>(u);
      }
    }
    for (size_t u = 0; u < n_units; ++u) {
      if (clk[u].next_state <= end_us && clk[u].next_state < t_next) {
        t_next = clk[u].next_state;
        who = static_cast<int>(n_units + u);
      }
    }
    if (t_next == INT64_MAX) break;
    if (who < 0) {
      const int64_t ts = t_odo;
      ++next_odo;
      const int64_t ty = ts + 300;  // the yaw-rate frame follows the speed frame
      const MotionState m = traj_.at(static_cast<double>(ts) * 1e-6);
      double v = 0.0, w = 0.0;
      odo.measure(static_cast<double>(ts) * 1e-6, m.speed, m.yaw_rate, v, w);
      for (size_t c = 0; c < vehicle_ids.size(); ++c) {
        const int64_t dt = static_cast<int64_t>(600 * c);
        if (!protocol_.encodeSpeed(v, f, vehicle_ids[c]))
          throw std::runtime_error("cannot encode the speed " + std::to_string(v));
        push(ts + dt, f);
        if (!protocol_.encodeYawRate(w, f, vehicle_ids[c]))
          throw std::runtime_error("cannot encode the yaw rate " + std::to_string(w));
        push(ty + dt, f);
        sum.odometry_frames += 2;
      }
      sum.max_speed = std::max(sum.max_speed, m.speed);
      if (odom) odom->push_back({static_cast<double>(t0_us + ty) * 1e-6, m.speed, m.yaw_rate, v, w});
    } else if (static_cast<size_t>(who) >= n_units) {
      const size_t u = static_cast<size_t>(who) - n_units;
      const UnitConfig& uc = vehicle_.units[u];
      can::RadarStateFields st;
      st.output_type = protocol_.clusterOutputType();
      st.send_quality = setup_.send_quality[u];
      st.send_ext_info = 0;
      st.max_distance = 196;
      st.sensor_id = uc.sensor_id;
      st.motion_rx = 0;
      st.sort_index = 1;  // sorted by range, as the model sorts its clusters
      st.radar_power = 0;
      st.rcs_threshold = 0;
      st.nvm_read = 1;
      st.nvm_write = 0;
      st.persistent_error = st.interference = st.temperature_error = st.temporary_error = st.voltage_error = 0;
      if (!protocol_.encodeRadarState(uc.sensor_id, st, f))
        throw std::runtime_error("cannot encode the RadarState of unit " + uc.name);
      push(clk[u].next_state, f);
      can::VersionFields ver;
      ver.major = 1;  // the simulator's "firmware"
      ver.minor = ver.patch = ver.extended_range = ver.country_code = 0;
      if (protocol_.encodeVersion(uc.sensor_id, ver, f)) push(clk[u].next_state + spacing_us, f);
      clk[u].next_state += state_us;
    } else {
      const size_t u = static_cast<size_t>(who);
      UnitClock& ck = clk[u];
      const int64_t tm = ck.next_tm;
      const unsigned counter = static_cast<unsigned>(ck.j & 0xFFFF);
      ++ck.j;
      ck.next_tm += ck.cycle_us;
      const UnitConfig& uc = vehicle_.units[u];
      const double t = static_cast<double>(tm) * 1e-6;
      const MotionState m = traj_.at(t);
      const SensorState s = sensorState(m.pose, m.speed, m.yaw_rate, uc.mount.x, uc.mount.y, uc.mount.yaw);
      radar.moveTo(t);  // the moving objects at this unit's measurement time
      radar.cycle(s, unit_rng[u], dets);
      if (hook) hook(static_cast<int>(u), static_cast<double>(t0_us + tm) * 1e-6, s, dets);
      frames.clear();
      quality.clear();
      const int64_t ts = tm + ck.latency_us;
      formatStamp(stamp, sizeof(stamp), t0_us + tm);
      for (const SimDetection& d : dets) {
        can::DetectionFields df;
        df.id = static_cast<unsigned>(frames.size());
        df.x = d.range * std::cos(d.azimuth);
        df.y = d.range * std::sin(d.azimuth);
        df.range = d.range;
        df.azimuth = d.azimuth;
        // Radial relative velocity: its projection on the line of sight is the range rate.
        df.vx = d.range_rate * std::cos(d.azimuth);
        df.vy = d.range_rate * std::sin(d.azimuth);
        df.range_rate = d.range_rate;
        df.rcs = std::max(-64.0, std::min(63.5, d.rcs));
        df.dyn_prop = 1;  // stationary
        if (!protocol_.encodeDetection(uc.sensor_id, df, f)) {
          ++sum.unencodable;
          continue;
        }
        frames.push_back(f);
        if (setup_.send_quality[u]) {
          can::QualityFields q;
          q.id = df.id;
          q.dist_long_rms = dlong_code;
          q.dist_lat_rms = quality_code(d.range * setup_.radar.azimuth_sigma_boresight);
          q.vrel_long_rms = q.vrel_lat_rms = vrel_code;
          q.pdh0 = 1;
          q.ambig_state = 3;  // unambiguous
          q.invalid_state = 0;
          if (!protocol_.encodeQuality(uc.sensor_id, q, f))
            throw std::runtime_error("cannot encode a quality frame of unit " + uc.name);
          quality.push_back(f);
        }
        ++sum.by_class[static_cast<int>(d.cls)];
        if (labels) {
          const int n = std::snprintf(line, sizeof(line), "%s,%d,%u,%u,%s,%d\n", stamp, uc.index, counter, df.id,
                                      className(d.cls), d.object);
          labels->write(line, n);
        }
      }
      if (!protocol_.encodeStatus(uc.sensor_id, static_cast<unsigned>(frames.size()), counter, f))
        throw std::runtime_error("cannot encode the status frame of unit " + uc.name);
      push(ts, f);
      // The documented order: status, all general frames, then all quality frames.
      const int64_t n_frames = static_cast<int64_t>(frames.size() + quality.size());
      const int64_t step = std::max<int64_t>(1, std::min<int64_t>(spacing_us, burst_us / (n_frames + 1)));
      for (size_t i = 0; i < frames.size(); ++i) push(ts + static_cast<int64_t>(i + 1) * step, frames[i]);
      for (size_t i = 0; i < quality.size(); ++i)
        push(ts + static_cast<int64_t>(frames.size() + i + 1) * step, quality[i]);
      sum.detections += frames.size();
      sum.unit_detections[u] += frames.size();
      sum.max_per_cycle = std::max(sum.max_per_cycle, static_cast<unsigned>(frames.size()));
      ++sum.unit_cycles;
    }
    // Every later frame is at or after the next event.
    int64_t t_after = odoTime(next_odo);
    for (const auto& ck : clk) t_after = std::min(t_after, std::min(ck.next_tm, ck.next_state));
    flush(t0_us + t_after);
    if (progress && (++events % 500) == 0) progress(std::min(1.0, static_cast<double>(t_next) / total_us));
  }
  flush(INT64_MAX);
  sum.end = static_cast<double>(t0_us + end_us) * 1e-6;
  sum.final_gyro_bias = odo.bias();
  if (progress) progress(1.0);
  return sum;
}

}  // namespace sim
}  // namespace radar_slam
