// Calibration against the thesis (§5.1, Fig. 5.1 and 5.5a): five garage laps
// at the default speed give 470,000 +- 15 % raw detections in laps of
// 50 s +- 10 %, one outdoor lap about 194,000 (+- 15 %); ghosts and clutter
// are a substantial share; dead reckoning over five laps drifts by metres.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump.h"
#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/ekf/dead_reckoning_ekf.h"
#include "radar_slam/sim/outputs.h"
#include "radar_slam/sim/simulator.h"

using namespace radar_slam;
using namespace radar_slam::sim;

namespace {
struct SimRun {
  SimulationSummary sum;
  std::vector<OdometrySample> odo;
  double ate = 0, final_error = 0;
};

const VehicleConfig& vehicle() {
  static const VehicleConfig v = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  return v;
}

SimRun simulate(const std::string& scenario, int laps) {
  const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle().dbc_file, vehicle().mapping_file);
  const SimSetup setup = loadSetup(defaultWorldsDir(), scenario, vehicle(), 1);
  SimulatorOptions o;
  o.laps = laps;
  Simulator sim(setup, vehicle(), protocol, o);
  SimRun r;
  r.sum = sim.run(nullptr, nullptr, &r.odo);
  // Dead reckoning exactly as candump_to_bag runs it: the EKF on the values
  // the bus carries (after the DBC's quantisation).
  DeadReckoningEkf ekf{EkfOptions()};
  double se = 0;
  size_t n = 0;
  for (const OdometrySample& s : r.odo) {
    can::Frame f;
    double v = 0, w = 0;
    EXPECT_TRUE(protocol.encodeSpeed(s.speed_meas, f));
    EXPECT_EQ(protocol.decodeSpeed(f, v), can::DecodeStatus::kOk);
    EXPECT_TRUE(protocol.encodeYawRate(s.yaw_rate_meas, f));
    EXPECT_EQ(protocol.decodeYawRate(f, w), can::DecodeStatus::kOk);
    ekf.update(s.t, v, w, 0.05 * 0.05, 0.005 * 0.005);
    const Pose2D gt = toGroundTruthFrame(sim.trajectory(), sim.trajectory().at(s.t - o.start_time).pose);
    const Pose2D est = ekf.state().pose();
    const double e2 = (gt.x - est.x) * (gt.x - est.x) + (gt.y - est.y) * (gt.y - est.y);
    se += e2;
    ++n;
    r.final_error = std::sqrt(e2);
  }
  r.ate = std::sqrt(se / static_cast<double>(n));
  return r;
}

void report(const std::string& name, const SimRun& r) {
  std::cout << name << ": " << r.sum.detections << " detections (direct " << r.sum.by_class[0] << ", multibounce "
            << r.sum.by_class[1] << ", mirror " << r.sum.by_class[2] << ", clutter " << r.sum.by_class[3] << "), "
            << static_cast<double>(r.sum.detections) / r.sum.unit_cycles << " per unit cycle, max " << r.sum.max_per_cycle
            << "; laps";
  for (double t : r.sum.lap_times) std::cout << " " << t;
  std::cout << " s; dead-reckoning ATE " << r.ate << " m, final error " << r.final_error << " m\n";
}
}  // namespace

TEST(SimCalibration, FiveGarageLapsMatchTheThesis) {
  const SimRun r = simulate("garage_cars1_reflectors_low", 5);
  report("garage_cars1_reflectors_low x5", r);
  EXPECT_GE(r.sum.detections, 0.85 * 470000);
  EXPECT_LE(r.sum.detections, 1.15 * 470000);
  ASSERT_EQ(r.sum.lap_times.size(), 5u);
  double total = 0;
  for (double t : r.sum.lap_times) {
    EXPECT_GE(t, 45.0);
    EXPECT_LE(t, 55.0);
    total += t;
  }
  EXPECT_NEAR(total / 5.0, 50.0, 5.0);
  EXPECT_NEAR(r.sum.lap_length, 120.0, 6.0);
  // Every unit on the documented ~72 ms cluster cycle (the shipped default),
  // so the thesis's count over five laps is this many detections a unit cycle.
  const SimSetup setup = loadSetup(defaultWorldsDir(), "garage_cars1_reflectors_low", vehicle(), 1);
  EXPECT_DOUBLE_EQ(setup.cycle, 0.072);
  const double duration = r.sum.end - r.sum.start;
  EXPECT_NEAR(static_cast<double>(r.sum.unit_cycles), 4.0 * duration / setup.cycle, 8.0);
  const double per_cycle = static_cast<double>(r.sum.detections) / r.sum.unit_cycles;
  const double thesis_per_cycle = 470000.0 * setup.cycle / (4.0 * duration);
  EXPECT_NEAR(per_cycle, thesis_per_cycle, thesis_per_cycle * 0.15);
  EXPECT_LE(r.sum.max_per_cycle, 250u);
  // Ghosts and clutter: a substantial share, each class present.
  const double ghosts = static_cast<double>(r.sum.by_class[1] + r.sum.by_class[2] + r.sum.by_class[3]);
  EXPECT_GE(ghosts / r.sum.detections, 0.15);
  for (int c = 1; c <= static_cast<int>(DetectionClass::kClutter); ++c)
    EXPECT_GE(static_cast<double>(r.sum.by_class[c]) / r.sum.detections, 0.02) << c;
  EXPECT_EQ(r.sum.by_class[static_cast<int>(DetectionClass::kMoving)], 0u);  // a static world
  // Dead reckoning drifts by metres over five laps: SLAM has to earn its result.
  EXPECT_GT(r.ate, 1.0);
  EXPECT_GT(r.final_error, 1.0);
  EXPECT_LT(r.ate, 30.0);
}

TEST(SimCalibration, OneOutdoorLapMatchesTheThesis) {
  const SimRun r = simulate("parking_lot_snow", 1);
  report("parking_lot_snow x1", r);
  EXPECT_GE(r.sum.detections, 0.85 * 194000);
  EXPECT_LE(r.sum.detections, 1.15 * 194000);
  // Outdoors the snow, not multipath, makes the noise.
  EXPECT_GT(r.sum.by_class[3], r.sum.by_class[1] + r.sum.by_class[2]);
}

// The larger open lot (issue 13) is the open-space case: along its route far
// less structure is within reach than in the snowy parking lot, and the snow
// clutter outnumbers the direct returns several times over.
TEST(SimCalibration, OpenLotHasLittleStructureInReach) {
  const SimRun open = simulate("open_lot_snow", 1), lot = simulate("parking_lot_snow", 1);
  report("open_lot_snow x1", open);
  const double open_direct_per_m = static_cast<double>(open.sum.by_class[0]) / open.sum.distance;
  const double lot_direct_per_m = static_cast<double>(lot.sum.by_class[0]) / lot.sum.distance;
  EXPECT_GT(open.sum.lap_length, 1.5 * lot.sum.lap_length);  // larger
  EXPECT_LT(open_direct_per_m, 0.35 * lot_direct_per_m) << open_direct_per_m << " vs " << lot_direct_per_m;
  EXPECT_GT(open.sum.by_class[3], 4 * open.sum.by_class[0]);
  EXPECT_EQ(open.sum.by_class[1] + open.sum.by_class[2], 0u);  // nothing to bounce off
}

// --speed up to 8 m/s: turns are taken slower, with yaw rates a small vehicle reaches.
TEST(SimCalibration, HighSpeedKeepsRealisticYawRates) {
  const SimSetup setup = loadSetup(defaultWorldsDir(), "garage_cars1_reflectors_low", vehicle(), 1);
  const Trajectory slow(setup.world.route, 1, 2.5, 0.0), fast(setup.world.route, 1, 8.0, 0.0);
  double vmax = 0;
  for (double t = 0; t < fast.endTime(); t += 0.01) vmax = std::max(vmax, fast.at(t).speed);
  // The straights are too short to reach 8 m/s at the route's 1 m/s^2, but
  // the vehicle gets well past the default and never beyond the request.
  EXPECT_GT(vmax, 6.0);
  EXPECT_LE(vmax, 8.0 + 1e-9);
  EXPECT_LT(fast.lapTimes()[0], 0.75 * slow.lapTimes()[0]);
  // v^2 kappa <= the route's lateral acceleration limit.
  EXPECT_LE(fast.maxYawRate(), std::sqrt(setup.world.route.speed.max_lateral_accel / 3.5) + 1e-6);
  EXPECT_GT(fast.maxYawRate(), slow.maxYawRate());
  EXPECT_LT(fast.maxYawRate(), deg2rad(60.0));
}

// The simulator's bus as the ARS408 documentation describes it (each unit on
// its own 72 ms cycle, quality on for two units, RadarState + VersionID at
// 1 Hz, vehicle frames at every sensor id, padded to DLC 8): the aggregator
// assembles every unit cycle whole and rejects no valid frame.
TEST(SimBus, TheDocumentedBusAssemblesWhole) {
  const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle().dbc_file, vehicle().mapping_file);
  SimSetup setup = loadSetup(defaultWorldsDir(), "garage_cars1_reflectors_low", vehicle(), 1);
  setup.unit_cycle = {0.072, 0.0715, 0.0725, 0.072};
  setup.phase_offset = {0.0, 0.018, 0.036, 0.054};
  setup.send_quality = {1, 0, 1, 0};
  setup.state_period = 1.0;
  setup.pad_dlc8 = true;
  setup.burst_max = 0.040;
  SimulatorOptions o;
  o.laps = 1;
  o.speed = 5.0;
  Simulator sim(setup, vehicle(), protocol, o);
  std::stringstream log;
  std::vector<OdometrySample> odo;
  const SimulationSummary sum = sim.run(&log, nullptr, &odo);
  Aggregator agg(vehicle(), protocol, vehicle().aggregation);
  Aggregator::Output out;
  can::CandumpReader rd(log);
  can::Received r;
  std::vector<uint64_t> with_q(4, 0), dets(4, 0);
  uint64_t twists = 0, state_and_version = 0;
  while (rd.next(r) == can::CandumpReader::Status::kFrame) {
    EXPECT_EQ(r.frame.len, 8u);
    const auto k = protocol.classify(r.frame).kind;
    state_and_version += k == can::FrameKind::kRadarState || k == can::FrameKind::kVersion;
    agg.push(r, out);
    for (const auto& c : out.cycles)
      for (const auto& d : c.detections) {
        ++dets[static_cast<size_t>(c.unit)];
        with_q[static_cast<size_t>(c.unit)] += d.has_quality;
      }
    twists += out.twists.size();
    out.clear();
  }
  agg.finish(out);
  for (const auto& c : out.cycles)
    for (const auto& d : c.detections) {
      ++dets[static_cast<size_t>(c.unit)];
      with_q[static_cast<size_t>(c.unit)] += d.has_quality;
    }
  const AggregatorStats& st = agg.stats();
  EXPECT_EQ(st.frames, sum.frames);
  EXPECT_EQ(st.used + st.rejected[static_cast<size_t>(Reject::kVehicleCopyIgnored)], st.frames);
  EXPECT_EQ(st.rejected[static_cast<size_t>(Reject::kVehicleCopyIgnored)], 3 * 2 * odo.size());
  EXPECT_EQ(twists, odo.size());
  EXPECT_GT(state_and_version, 0u);
  uint64_t cycles = 0;
  for (size_t u = 0; u < 4; ++u) {
    const UnitStats& us = st.units[u];
    cycles += us.cycles;
    EXPECT_EQ(us.short_cycles, 0u) << u;
    EXPECT_EQ(us.detections, sum.unit_detections[u]) << u;
    EXPECT_EQ(dets[u], sum.unit_detections[u]) << u;
    EXPECT_EQ(with_q[u], setup.send_quality[u] ? dets[u] : 0u) << u;
    EXPECT_EQ(us.sends_quality, setup.send_quality[u]) << u;
    EXPECT_EQ(us.state.send_quality, setup.send_quality[u]) << u;
    EXPECT_EQ(us.version.major, 1) << u;
    EXPECT_GT(us.padded_frames, 0u) << u;
    // Each unit on its own cycle.
    EXPECT_NEAR(static_cast<double>(us.cycles), (sum.end - sum.start) / setup.unit_cycle[u], 2.0) << u;
  }
  EXPECT_EQ(cycles, sum.unit_cycles);
}
