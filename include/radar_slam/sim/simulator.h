// The simulation run (ROS-free): the true trajectory, the four radar units
// cycling at 20 Hz with their phase offsets, the wheel-speed and yaw-rate
// frames at 50 Hz, all encoded with RadarProtocol into one candump log of
// the bus (can0), time ordered, plus one label row per detection.
//
// Bus timing: a unit's status frame is received `latency` (config/tuktuk.yaml)
// after its measurement time, so the aggregator's measurement time (status
// receive time - latency) is the true one; its cluster frames follow
// `frame_spacing` apart. All times are integer microseconds from
// `start_time`, so a run is reproducible to the byte.
//
// Labels: "stamp,unit,cycle,id,class,object": stamp is the unit's measurement
// time (= radar/points header.stamp + t, and radar/detections header.stamp),
// cycle the unit's measurement counter (radar/detections meas_counter), id the
// cluster id (0..N-1, sorted by range; the rank of the point among the unit's
// points in its cloud), object the id of the world object (0: clutter).
#pragma once

#include <functional>
#include <ostream>
#include <vector>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"
#include "radar_slam/options_table.h"
#include "radar_slam/sim/radar_model.h"
#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/trajectory.h"

namespace radar_slam {
namespace sim {

// The run's options; table() is the one list of their names, bounds and
// meanings (simulate_garage's --laps/--speed/--seed/--start-time and
// --set sim.KEY=VALUE, its --help and the README's table).
struct SimulatorOptions {
  int laps = 1;
  double speed = 0.0;               // m/s cruise; 0 ("route"): the route's own
  int seed = 1;
  double start_time = 1700000000.0; // s since the epoch of the first sample

  static const OptionTable<SimulatorOptions>& table();
};

struct SimulationSummary {
  uint64_t detections = 0;
  uint64_t by_class[kDetectionClasses] = {};
  std::vector<uint64_t> unit_detections;  // by unit position
  uint64_t unit_cycles = 0;
  unsigned max_per_cycle = 0;
  uint64_t frames = 0;
  uint64_t unencodable = 0;   // detections outside the protocol's signal ranges (dropped)
  uint64_t odometry_frames = 0;
  double start = 0, end = 0;  // s since the epoch
  std::vector<double> lap_times;
  double distance = 0, lap_length = 0, max_yaw_rate = 0, max_speed = 0;
  double final_gyro_bias = 0;
};

struct OdometrySample {
  double t = 0;  // s since the epoch (the yaw-rate frame: the twist stamp)
  double speed = 0, yaw_rate = 0;            // true
  double speed_meas = 0, yaw_rate_meas = 0;  // as sent (before quantisation)
};

class Simulator {
 public:
  Simulator(const SimSetup& setup, const VehicleConfig& vehicle, const can::RadarProtocol& protocol,
            const SimulatorOptions& o);

  using CycleHook = std::function<void(int unit_pos, double t, const SensorState&, const std::vector<SimDetection>&)>;

  // Writes the bus log and the labels (either may be null). Throws
  // std::runtime_error if a frame cannot be encoded.
  SimulationSummary run(std::ostream* candump, std::ostream* labels, std::vector<OdometrySample>* odometry = nullptr,
                        const std::function<void(double)>& progress = {}, const CycleHook& hook = {});

  const Trajectory& trajectory() const { return traj_; }
  double startTime() const { return o_.start_time; }

 private:
  const SimSetup& setup_;
  const VehicleConfig& vehicle_;
  const can::RadarProtocol& protocol_;
  SimulatorOptions o_;
  Trajectory traj_;
};

}  // namespace sim
}  // namespace radar_slam
