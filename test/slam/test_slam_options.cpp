// The SLAM core's key table: one name per option for `--set slam.KEY` and
// the node's rosparams, strict parsing, bounds that keep MRPT out of trouble.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "radar_slam/offline/slam_sink.h"
#include "radar_slam/slam/slam_options.h"

using radar_slam::OptionError;
using radar_slam::slam::SlamOptions;

namespace {
std::string refusal(const std::string& key, const std::string& value) {
  SlamOptions s;
  try {
    radar_slam::applySlamSetting(s, key, value);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SlamOptions, SetWritesTheRightMember) {
  SlamOptions s;
  radar_slam::applySlamSetting(s, "nrd", "CICPCriteriaNRD");
  radar_slam::applySlamSetting(s, "map_margin", "20");
  radar_slam::applySlamSetting(s, "max_join_steps", "4");
  radar_slam::applySlamSetting(s, "deskew", "false");
  radar_slam::applySlamSetting(s, "map_scan_decimation", "3");
  radar_slam::applySlamSetting(s, "map_min_scans", "3");
  radar_slam::applySlamSetting(s, "map_support_radius", "0.25");
  radar_slam::applySlamSetting(s, "full_optimization_min_residual_yaw_deg", "2");
  EXPECT_EQ(s.engine.nrd, "CICPCriteriaNRD");
  EXPECT_EQ(s.engine.map_margin, 20.0);
  EXPECT_EQ(s.deskew.max_join_steps, 4.0);
  EXPECT_FALSE(s.deskew.deskew);
  EXPECT_EQ(s.engine.map_scan_decimation, 3);
  EXPECT_EQ(s.engine.map_min_scans, 3);
  EXPECT_EQ(s.engine.map_support_radius, 0.25);
  EXPECT_NEAR(s.engine.full_optimization_min_residual_yaw, 2.0 * M_PI / 180.0, 1e-15);
  EXPECT_NO_THROW(radar_slam::slam::validate(s));
}

TEST(SlamOptions, BadValuesAreRefusedByName) {
  for (const auto& kv : std::vector<std::pair<std::string, std::string>>{
           {"map_resolution", "1e-5"},  // crashed inside MRPT at the end of a run
           {"map_resolution", "0"},     // a multi-line MRPT exception
           {"odom_wait_tolerance", "-1"},
           {"odom_wait_tolerance", "nan"},
           {"odom_wait_tolerance", "0"},
           {"map_update_certainty", "0.2"},
           {"map_scan_decimation", "-1"},
           {"map_scan_decimation", "4294967297"},
           {"map_min_scans", "0"},
           {"map_support_radius", "-0.1"},
           {"map_support_radius", "nan"},
           {"deskew", "yes"},
           {"nrd", "CRadarNDR"},
           {"full_optimization_min_residual_yaw_deg", "inf"}}) {
    const std::string e = refusal(kv.first, kv.second);
    EXPECT_NE(e.find("--set slam." + kv.first), std::string::npos) << kv.first << "=" << kv.second << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  EXPECT_NE(refusal("map_resolutoin", "0.1").find("unknown key"), std::string::npos);
}

TEST(SlamOptions, ValidateNamesTheOptionAndTheCellCount) {
  SlamOptions s;
  s.engine.map_resolution = 0.01;
  s.engine.map_margin = 250.0;  // each in bounds, 25000 cells: fine
  EXPECT_NO_THROW(radar_slam::slam::validate(s));
  s.engine.map_margin = 250.0;
  s.engine.map_resolution = 0.004;  // below the table's bound
  try {
    radar_slam::slam::validate(s);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("'map_resolution'"), std::string::npos) << e.what();
  }
  s = SlamOptions();
  s.engine.nrd = "nonsense";
  try {
    radar_slam::slam::validate(s);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("'deciders_optimizers/NRD'"), std::string::npos) << e.what();
  }
}

TEST(SlamOptions, DefaultsInTheTableAreTheStructs) {
  const SlamOptions d;
  for (const auto& doc : radar_slam::slam::slamOptionsTable().docs(false)) {
    if (doc.name == "map_resolution") EXPECT_EQ(doc.value, "0.05");
    if (doc.name == "odom_wait_tolerance") EXPECT_EQ(doc.value, "0.5");
    if (doc.name == "nrd") EXPECT_EQ(doc.value, d.engine.nrd);
  }
  const auto ros = radar_slam::slam::slamOptionsTable().docs(true);
  bool nrd = false;
  for (const auto& doc : ros) nrd |= doc.name == "deciders_optimizers/NRD";
  EXPECT_TRUE(nrd);
}
