// The vehicle configuration (config/tuktuk.yaml): radar units with their
// Table 4.1 mounting, CAN addressing and latency, the aggregation timing and
// the protocol files. Loaded once; errors name the file and the field.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "radar_slam/aggregator/options.h"
#include "radar_slam/conventions.h"

namespace radar_slam {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& field, const std::string& what)
      : std::runtime_error(file + ": " + field + ": " + what) {}
};

struct UnitConfig {
  std::string name;           // FL, FR, RL, RR
  int index = 0;              // the `unit` field of radar/points (0 FL, 1 FR, 2 RL, 3 RR)
  std::string frame_id;       // radar_fl ...
  std::string can_interface;  // can0 ...
  int sensor_id = 0;          // 0..7, CAN-id bits 4-6
  double latency = 0.0;       // s, subtracted from the status frame's receive time
  VcsNedMount vcs_ned;        // Table 4.1 verbatim
  Mount mount;                // the same in base_link (derived with nedToFlu)
};

struct VehicleConfig {
  std::string source;  // the file it came from
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string map_frame = "map";
  std::string dbc_file;      // absolute path
  std::string mapping_file;  // absolute path
  AggregatorOptions aggregation;  // the `aggregation:` section (aggregator/options.h)
  std::vector<UnitConfig> units;

  const UnitConfig* unitByIndex(int index) const;
};

// Throws ConfigError("<file>: <field>: <reason>").
VehicleConfig loadVehicleConfig(const std::string& path);
VehicleConfig parseVehicleConfig(const std::string& yaml_text, const std::string& source,
                                 const std::string& base_dir);

}  // namespace radar_slam
