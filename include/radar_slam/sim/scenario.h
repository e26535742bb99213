// Loading a scenario from the data files in config/worlds/:
//   scenarios.yaml  the scenario names: a world file plus the car
//                   configuration and reflector setting they select;
//   <world>.yaml    objects, car configurations, reflector placements and
//                   heights, route, speed limits, clutter;
//   materials.yaml  backscatter and reflection per material;
//   sensors.yaml    the radar model, the per-unit phase offsets inside the
//                   cycle and the odometry error model.
// Every error is a ConfigError "<file>: <field>: <reason>", including a route
// that passes through (or too close to) an object.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/config.h"
#include "radar_slam/sim/odometry_model.h"
#include "radar_slam/sim/radar_model.h"
#include "radar_slam/sim/world.h"

namespace radar_slam {
namespace sim {

struct Scenario {
  std::string name, description;
  std::string world_file;  // absolute path
  std::string cars;        // the car configuration
  std::string reflectors;  // the reflector setting
  std::string movers;      // the moving-object set of the world file ("": none)
};

struct SimSetup {
  Scenario scenario;
  World world;
  RadarModelOptions radar;
  OdometryModelOptions odometry;
  double cycle = 0.072;            // s, the default radar cycle of a unit (the documented ARS408 cluster cycle)
  double frame_spacing = 0.00025;  // s between frames of a burst on the bus
  double burst_max = 0.027;        // s: longer bursts are sent faster (fit the aggregator's timeout)
  std::vector<double> phase_offset;  // s, by position in VehicleConfig::units
  std::vector<double> unit_cycle;    // s, each unit's own cycle (default: cycle)
  std::vector<int> send_quality;     // 1: the unit sends Cluster_2_Quality after the general frames
  double state_period = 0.0;         // s between RadarState + VersionID frames of a unit (0: none)
  bool pad_dlc8 = false;             // pad every frame to DLC 8, as some gateways and loggers do
  std::string sensors_file, materials_file;
};

std::vector<Scenario> loadScenarios(const std::string& worlds_dir);

// Throws ConfigError for an unknown scenario and for any bad file.
SimSetup loadSetup(const std::string& worlds_dir, const std::string& scenario, const VehicleConfig& vehicle,
                   uint64_t seed);

// Throws ConfigError(world file, "route.pieces[i]", ...) when the route
// passes closer than its clearance to an occluding segment or a reflector.
void checkRoute(const World& w);

// Throws ConfigError(world file, "movers.SET[i]", ...) when a moving object's
// outline, anywhere on its path, comes within 0.2 m of a static surface or
// within the route's clearance of the route.
void checkMovers(const World& w, const std::string& set);

std::string defaultWorldsDir();

}  // namespace sim
}  // namespace radar_slam
