// The simulator's files besides the bus log: ground truth in TUM format, the
// floor plan in map_server format and the summary JSON. All of them are in
// the ground-truth frame: the odom origin at the start pose of base_link.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "radar_slam/sim/simulator.h"

namespace radar_slam {
namespace sim {

// World frame -> ground-truth (odom) frame.
inline Pose2D toGroundTruthFrame(const Trajectory& t, const Pose2D& world) { return between(t.startPose(), world); }

// The true motion at one odometry sample: what /ground_truth/odom carries.
struct GroundTruthSample {
  double t = 0;     // s since the epoch: the odometry sample's (the twist stamp)
  Pose2D pose;      // base_link in the ground-truth frame
  double speed = 0, yaw_rate = 0;  // true, m/s and rad/s
};

// The ground truth at each odometry sample's time (`odometry` as Simulator::run
// returns it, `start_time` the run's SimulatorOptions::start_time), in order.
std::vector<GroundTruthSample> groundTruthAt(const Trajectory& traj, const std::vector<OdometrySample>& odometry,
                                             double start_time);

// "t x y z qx qy qz qw" of base_link at `rate` Hz over the whole run.
void writeTum(const Trajectory& traj, double start_time, double rate, std::ostream& out);

struct FloorplanOptions {
  double resolution = 0.05;  // m per cell
  double margin = 2.0;       // m around the geometry
};

// Writes DIR/NAME.floorplan.pgm (binary P5: 0 occupied, 254 free) and returns
// the YAML text for NAME.floorplan.yaml (image given as `image_name`).
std::string writeFloorplan(const World& w, const Trajectory& traj, const FloorplanOptions& o, std::ostream& pgm,
                           const std::string& image_name);

// The summary JSON: scenario, seed, speed, counts by class and unit, lap
// times, distance, and the object table (id -> name, kind).
void writeSummaryJson(const SimSetup& s, const VehicleConfig& v, const SimulatorOptions& o, const SimulationSummary& sum,
                      std::ostream& out);

}  // namespace sim
}  // namespace radar_slam
