// Simulator benchmarks: five garage laps (about 250 s of data) end to end
// (world, radar and odometry models, CAN encoding, candump text and labels,
// into memory), and one radar unit cycle. Target: five laps in <= 10 s on one core.
#include <benchmark/benchmark.h>

#include <sstream>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"
#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/simulator.h"

using namespace radar_slam;

namespace {
struct Fixture {
  VehicleConfig vehicle = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(vehicle.dbc_file, vehicle.mapping_file);
  sim::SimSetup setup = sim::loadSetup(std::string(CONFIG_DIR) + "/worlds", "garage_cars1_reflectors_low", vehicle, 1);
};
Fixture& fixture() {
  static Fixture f;
  return f;
}
}  // namespace

static void BM_SimulateFiveGarageLaps(benchmark::State& state) {
  Fixture& f = fixture();
  uint64_t detections = 0;
  double data_seconds = 0;
  for (auto _ : state) {
    sim::SimulatorOptions o;
    o.laps = 5;
    sim::Simulator s(f.setup, f.vehicle, f.protocol, o);
    std::ostringstream can, labels;
    const sim::SimulationSummary sum = s.run(&can, &labels);
    detections = sum.detections;
    data_seconds = sum.end - sum.start;
    benchmark::DoNotOptimize(can.str().size());
  }
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["data_s"] = data_seconds;
}
BENCHMARK(BM_SimulateFiveGarageLaps)->Unit(benchmark::kMillisecond)->Iterations(1);

static void BM_RadarUnitCycle(benchmark::State& state) {
  Fixture& f = fixture();
  sim::RadarModel radar(f.setup.world, f.setup.radar);
  sim::Rng rng(1, 1);
  std::vector<sim::SimDetection> out;
  const sim::SensorState s = sim::sensorState({30.0, 9.0, 0.0}, 2.5, 0.0, f.vehicle.units[0].mount.x,
                                              f.vehicle.units[0].mount.y, f.vehicle.units[0].mount.yaw);
  for (auto _ : state) {
    radar.cycle(s, rng, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["detections"] = static_cast<double>(out.size());
}
BENCHMARK(BM_RadarUnitCycle)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
