#include <gtest/gtest.h>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"

using namespace radar_slam;

TEST(Config, Table41ConvertsToRep103Boresights) {
  const VehicleConfig c = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  ASSERT_EQ(c.units.size(), 4u);
  const double expected_yaw_deg[] = {51.0, -50.5, 161.5, -164.0};
  const double expected_y[] = {0.45, -0.45, 0.37, -0.37};
  const double expected_x[] = {-0.24, -0.24, -2.11, -2.11};
  const char* names[] = {"FL", "FR", "RL", "RR"};
  for (size_t i = 0; i < 4; ++i) {
    const UnitConfig& u = c.units[i];
    EXPECT_EQ(u.name, names[i]);
    EXPECT_EQ(u.index, static_cast<int>(i));
    EXPECT_NEAR(rad2deg(u.mount.yaw), expected_yaw_deg[i], 1e-9) << u.name;
    EXPECT_NEAR(u.mount.x, expected_x[i], 1e-12);
    EXPECT_NEAR(u.mount.y, expected_y[i], 1e-12);
    EXPECT_NEAR(u.mount.z, 0.64, 1e-12);
  }
  // Table 4.1 itself is kept verbatim.
  EXPECT_DOUBLE_EQ(c.units[0].vcs_ned.yaw_deg, 309.0);
  EXPECT_DOUBLE_EQ(c.units[0].vcs_ned.y, -0.45);
  EXPECT_DOUBLE_EQ(c.aggregation.rate, 20.0);
  EXPECT_DOUBLE_EQ(c.aggregation.cycle_timeout, 0.060);
  EXPECT_EQ(c.aggregation.vehicle_sensor_id, -1);  // auto
}

TEST(Config, FrontUnitsLookForwardAndRearUnitsBackward) {
  const VehicleConfig c = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  EXPECT_GT(std::cos(c.units[0].mount.yaw), 0.0);  // FL forward...
  EXPECT_GT(std::sin(c.units[0].mount.yaw), 0.0);  // ...and left
  EXPECT_GT(std::cos(c.units[1].mount.yaw), 0.0);
  EXPECT_LT(std::sin(c.units[1].mount.yaw), 0.0);  // FR right
  EXPECT_LT(std::cos(c.units[2].mount.yaw), 0.0);  // RL backward, left
  EXPECT_GT(std::sin(c.units[2].mount.yaw), 0.0);
  EXPECT_LT(std::cos(c.units[3].mount.yaw), 0.0);  // RR backward, right
  EXPECT_LT(std::sin(c.units[3].mount.yaw), 0.0);
}

TEST(Config, ErrorsNameTheFileAndField) {
  const std::string base =
      "protocol: {dbc: a.dbc, mapping: m.yaml}\n"
      "units:\n"
      "  - {name: FL, index: 0, frame_id: radar_fl, can_interface: can0, sensor_id: 0,\n"
      "     vcs_ned: {x: 0, y: 0, z: 0, pitch_deg: 180, roll_deg: 0, yaw_deg: 0}}\n";
  try {
    parseVehicleConfig(base, "cfg.yaml", ".");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "cfg.yaml: units[FL].latency: missing");
  }
  EXPECT_THROW(parseVehicleConfig("units: []\nprotocol: {dbc: a, mapping: b}\n", "c.yaml", "."), ConfigError);
  try {
    parseVehicleConfig("protocol: {dbc: a, mapping: b}\nunits: [\n", "broken.yaml", ".");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.yaml: line"), std::string::npos) << e.what();
  }
  try {
    loadVehicleConfig("/nonexistent/tuktuk.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/tuktuk.yaml"), std::string::npos);
  }
}

TEST(Config, MappingAgainstADbcWithoutTheSignalsFails) {
  const can::Database db = can::parseDbc(
      "BO_ 1536 Cluster_0_Status: 5 R\n"
      " SG_ Cluster_NofClustersNear : 7|8@0+ (1,0) [0|255] \"\" V\n",
      "tiny.dbc");
  const std::string mapping =
      "cycle_start: {message: Cluster_0_Status, count_signals: [Cluster_NofClustersNear]}\n"
      "detection: {message: Cluster_1_General, id_signal: Cluster_ID}\n";
  try {
    can::RadarProtocol p(db, mapping, "map.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("map.yaml: detection.message: message 'Cluster_1_General' is not in the DBC tiny.dbc"),
              std::string::npos)
        << e.what();
  }
}

namespace {
const char* kOneUnit =
    "protocol: {dbc: a.dbc, mapping: m.yaml}\n"
    "units:\n"
    "  - {name: FL, index: 0, frame_id: radar_fl, can_interface: can0, sensor_id: 0, latency: 0.01,\n"
    "     vcs_ned: {x: 0, y: 0, z: 0, pitch_deg: 180, roll_deg: 0, yaw_deg: 0}}\n";

std::string refusal(const std::string& aggregation) {
  try {
    parseVehicleConfig(std::string(kOneUnit) + "aggregation:\n" + aggregation, "cfg.yaml", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// The aggregation: section is AggregatorOptions, read through its key table:
// the struct's initialisers are the only defaults.
TEST(Config, AggregationSectionDefaultsAreTheOptionsStruct) {
  const VehicleConfig c = parseVehicleConfig(kOneUnit, "cfg.yaml", ".");
  const AggregatorOptions d;
  EXPECT_EQ(c.aggregation.rate, d.rate);
  EXPECT_EQ(c.aggregation.cycle_timeout, d.cycle_timeout);
  EXPECT_EQ(c.aggregation.silent_after, d.silent_after);
  EXPECT_EQ(c.aggregation.vehicle_speed_timeout, d.vehicle_speed_timeout);
  EXPECT_EQ(c.aggregation.backwards_tolerance, d.backwards_tolerance);
  EXPECT_EQ(c.aggregation.vehicle_sensor_id, d.vehicle_sensor_id);
  EXPECT_EQ(c.aggregation.quality_wait, d.quality_wait);
  // Every key of the table is read, backwards_tolerance too (it had no YAML key before).
  const VehicleConfig s = parseVehicleConfig(std::string(kOneUnit) +
                                                 "aggregation: {rate: 14, cycle_timeout: 0.08, silent_after: 2,\n"
                                                 "  vehicle_speed_timeout: 0.3, backwards_tolerance: 1.5,\n"
                                                 "  vehicle_sensor_id: 3, quality_wait: 0.02}\n",
                                             "cfg.yaml", ".");
  EXPECT_EQ(s.aggregation.rate, 14.0);
  EXPECT_EQ(s.aggregation.cycle_timeout, 0.08);
  EXPECT_EQ(s.aggregation.silent_after, 2.0);
  EXPECT_EQ(s.aggregation.vehicle_speed_timeout, 0.3);
  EXPECT_EQ(s.aggregation.backwards_tolerance, 1.5);
  EXPECT_EQ(s.aggregation.vehicle_sensor_id, 3);
  EXPECT_EQ(s.aggregation.quality_wait, 0.02);
  EXPECT_EQ(parseVehicleConfig(std::string(kOneUnit) + "aggregation: {vehicle_sensor_id: auto}\n", "c", ".")
                .aggregation.vehicle_sensor_id,
            -1);
  EXPECT_EQ(AggregatorOptions::table().names(),
            "rate, cycle_timeout, silent_after, vehicle_speed_timeout, backwards_tolerance, vehicle_sensor_id, "
            "quality_wait");
}

TEST(Config, AggregationSectionIsStrictAndNamesTheKey) {
  EXPECT_EQ(refusal("  rate: 0\n"), "cfg.yaml: aggregation.rate: 0 is outside (0, 1000] Hz");
  EXPECT_EQ(refusal("  rate: 20Hz\n"), "cfg.yaml: aggregation.rate: '20Hz' is not a number");
  EXPECT_EQ(refusal("  rate: 1e400\n"), "cfg.yaml: aggregation.rate: '1e400' is not a number");
  EXPECT_EQ(refusal("  rate: [20]\n"), "cfg.yaml: aggregation.rate: must be a single value");
  EXPECT_EQ(refusal("  vehicle_sensor_id: 8\n"), "cfg.yaml: aggregation.vehicle_sensor_id: 8 is outside [-1, 7]");
  EXPECT_EQ(refusal("  vehicle_sensor_id: automatic\n"),
            "cfg.yaml: aggregation.vehicle_sensor_id: 'automatic' is not an integer or auto");
  EXPECT_EQ(refusal("  cycle_timeout: 0.05\n  quality_wait: 0.05\n"),
            "cfg.yaml: aggregation.quality_wait: must be below cycle_timeout");
  EXPECT_EQ(refusal("  silent_after: nan\n"), "cfg.yaml: aggregation.silent_after: nan is outside (0, 3600] s");
  // A misspelt key was silently ignored before the table; now it stops the load, listing the keys.
  const std::string e = refusal("  cycle_timout: 0.05\n");
  EXPECT_EQ(e.rfind("cfg.yaml: aggregation.cycle_timout: unknown key (rate, cycle_timeout", 0), 0u) << e;
  EXPECT_EQ(refusal("  - rate\n"), "cfg.yaml: aggregation: must be a mapping");
}
