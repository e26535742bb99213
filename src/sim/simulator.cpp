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

namespace {
double cruiseSpeed(const SimSetup& s, const SimulatorOptions& o) {
  const double v = o.speed > 0.0 ? o.speed : s.world.route.speed.cruise;
  if (v > o.max_speed) throw std::invalid_argument("--speed: at most " + std::to_string(o.max_speed).substr(0, 3) + " m/s");
  return v;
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
  const int64_t period_us = static_cast<int64_t>(std::llround(setup_.cycle * 1e6));
  const int64_t spacing_us = std::max<int64_t>(1, std::llround(setup_.frame_spacing * 1e6));
  const int64_t burst_us = std::llround(setup_.burst_max * 1e6);
  const int64_t end_us = static_cast<int64_t>(std::llround(traj_.endTime() * 1e6));  // relative
  const double odo_period = 1.0 / setup_.odometry.rate;
  const int64_t odo_phase_us = std::llround(setup_.odometry.phase * 1e6);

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
  auto push = [&](int64_t rel_us, const can::Frame& f) { buf.push_back({t0_us + rel_us, seq++, f}); };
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

  std::vector<int64_t> latency_us(n_units), phase_us(n_units);
  for (size_t u = 0; u < n_units; ++u) {
    latency_us[u] = std::llround(vehicle_.units[u].latency * 1e6);
    phase_us[u] = std::llround(setup_.phase_offset[u] * 1e6);
  }
  std::vector<SimDetection> dets;
  std::vector<can::Frame> frames;
  char line[160], stamp[32];
  int64_t next_odo = 0;  // index of the next odometry sample
  const int64_t n_periods = end_us / period_us + 1;
  can::Frame f;
  for (int64_t k = 0; k < n_periods; ++k) {
    const int64_t p0 = k * period_us;
    // Odometry frames of this period.
    while (true) {
      const int64_t ts = std::llround(static_cast<double>(next_odo) * odo_period * 1e6) + odo_phase_us;
      if (ts >= p0 + period_us || ts > end_us) break;
      ++next_odo;
      const int64_t ty = ts + 300;  // the yaw-rate frame follows the speed frame
      const MotionState m = traj_.at(static_cast<double>(ts) * 1e-6);
      double v = 0.0, w = 0.0;
      odo.measure(static_cast<double>(ts) * 1e-6, m.speed, m.yaw_rate, v, w);
      if (!protocol_.encodeSpeed(v, f)) throw std::runtime_error("cannot encode the speed " + std::to_string(v));
      push(ts, f);
      if (!protocol_.encodeYawRate(w, f)) throw std::runtime_error("cannot encode the yaw rate " + std::to_string(w));
      push(ty, f);
      sum.odometry_frames += 2;
      sum.max_speed = std::max(sum.max_speed, m.speed);
      if (odom) odom->push_back({static_cast<double>(t0_us + ty) * 1e-6, m.speed, m.yaw_rate, v, w});
    }
    // Radar cycles of this period; the radars start one period after the
    // odometry, so that odom -> base_link covers the first cloud.
    for (size_t u = 0; u < n_units && k > 0; ++u) {
      const int64_t tm = p0 + phase_us[u];
      if (tm > end_us) continue;
      const UnitConfig& uc = vehicle_.units[u];
      const double t = static_cast<double>(tm) * 1e-6;
      const MotionState m = traj_.at(t);
      const SensorState s = sensorState(m.pose, m.speed, m.yaw_rate, uc.mount.x, uc.mount.y, uc.mount.yaw);
      radar.cycle(s, unit_rng[u], dets);
      if (hook) hook(static_cast<int>(u), static_cast<double>(t0_us + tm) * 1e-6, s, dets);
      frames.clear();
      const unsigned counter = static_cast<unsigned>(k & 0xFFFF);
      const int64_t ts = tm + latency_us[u];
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
      const int64_t step = std::max<int64_t>(1, std::min<int64_t>(spacing_us, burst_us / static_cast<int64_t>(frames.size() + 1)));
      for (size_t i = 0; i < frames.size(); ++i) push(ts + static_cast<int64_t>(i + 1) * step, frames[i]);
      sum.detections += frames.size();
      sum.unit_detections[u] += frames.size();
      sum.max_per_cycle = std::max(sum.max_per_cycle, static_cast<unsigned>(frames.size()));
      ++sum.unit_cycles;
    }
    flush(t0_us + p0 + period_us);  // every later frame is at or after the next period
    if (progress && (k % 50) == 0) progress(static_cast<double>(k) / static_cast<double>(n_periods));
  }
  flush(INT64_MAX);
  sum.end = static_cast<double>(t0_us + end_us) * 1e-6;
  sum.final_gyro_bias = odo.bias();
  if (progress) progress(1.0);
  return sum;
}

}  // namespace sim
}  // namespace radar_slam
