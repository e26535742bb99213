// The deciders' .ini loaders: a key that is not given leaves the struct's
// default (the only default, no literal of the loader's own), and an angle
// given in degrees is stored in radians.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "radar_erd.h"
#include "radar_nrd.h"

using namespace radar_slam::slam;

namespace {
const double kDeg = M_PI / 180.0;

std::string writeIni(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// CRadarERD refuses `key = value` with a message holding `needle`.
void expectErdRefuses(const std::string& key, const std::string& value, const std::string& needle) {
  CRadarERD erd;
  const std::string ini = writeIni(key + "_bad.ini", "[EdgeRegistrationDeciderParameters]\n" + key + " = " + value + "\n");
  try {
    erd.loadParams(ini);
    ADD_FAILURE() << key << " = " << value << " accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(DeciderParams, KeysNotGivenKeepTheStructDefaults) {
  const std::string ini = writeIni("decider_defaults.ini",
                                   "[NodeRegistrationDeciderParameters]\nquery_scans = 3\n"
                                   "[EdgeRegistrationDeciderParameters]\nmin_support = 2\n");
  const CRadarERD::Params erd_default;
  CRadarERD erd;
  erd.loadParams(ini);
  EXPECT_EQ(erd.params.gate_yaw, erd_default.gate_yaw);
  EXPECT_EQ(erd.params.consistency_yaw, erd_default.consistency_yaw);
  EXPECT_EQ(erd.params.sigma_yaw, erd_default.sigma_yaw);
  EXPECT_EQ(erd.params.gate_yaw_max, erd_default.gate_yaw_max);
  EXPECT_EQ(erd.params.match.max_dist, erd_default.match.max_dist);
  // The documented defaults: 10, 3, 0.2 and 45 degrees; ICP from 1.5 m.
  EXPECT_DOUBLE_EQ(erd_default.gate_yaw, 10.0 * kDeg);
  EXPECT_DOUBLE_EQ(erd_default.consistency_yaw, 3.0 * kDeg);
  EXPECT_DOUBLE_EQ(erd_default.sigma_yaw, 0.2 * kDeg);
  EXPECT_DOUBLE_EQ(erd_default.gate_yaw_max, 45.0 * kDeg);
  EXPECT_EQ(erd_default.match.max_dist, 1.5);

  const CRadarNRD::Params nrd_default;
  CRadarNRD nrd;
  nrd.loadParams(ini);
  EXPECT_EQ(nrd.params.registration_max_angle, nrd_default.registration_max_angle);
  EXPECT_EQ(nrd.params.gate_yaw_abs, nrd_default.gate_yaw_abs);
  EXPECT_EQ(nrd.params.gate_yaw_per_m, nrd_default.gate_yaw_per_m);
  EXPECT_EQ(nrd.params.floor_yaw, nrd_default.floor_yaw);
  EXPECT_EQ(nrd.params.noise.yaw_max, nrd_default.noise.yaw_max);
  EXPECT_EQ(nrd.params.odometry.yaw_per_sqrt_m, nrd_default.odometry.yaw_per_sqrt_m);  // no round trip through degrees
  EXPECT_EQ(nrd.params.odometry.yaw_min, nrd_default.odometry.yaw_min);
  EXPECT_EQ(nrd.params.match.max_dist, nrd_default.match.max_dist);
  EXPECT_DOUBLE_EQ(nrd_default.registration_max_angle, 15.0 * kDeg);
  EXPECT_EQ(nrd_default.match.max_dist, 0.6);
  std::remove(ini.c_str());
}

TEST(DeciderParams, AnglesGivenInDegreesAreStoredInRadians) {
  const std::string ini = writeIni("decider_degrees.ini",
                                   "[NodeRegistrationDeciderParameters]\nregistration_max_angle = 20\n"
                                   "gate_yaw_abs_deg = 1.5\nodom_sigma_yaw_deg_per_sqrt_m = 0.25\nmatch_max_dist = 0.8\n"
                                   "[EdgeRegistrationDeciderParameters]\ngate_yaw_deg = 7\nlc_sigma_yaw_deg = 0.5\n");
  CRadarERD erd;
  erd.loadParams(ini);
  EXPECT_EQ(erd.params.gate_yaw, 7.0 * M_PI / 180.0);
  EXPECT_EQ(erd.params.sigma_yaw, 0.5 * M_PI / 180.0);
  CRadarNRD nrd;
  nrd.loadParams(ini);
  EXPECT_EQ(nrd.params.registration_max_angle, 20.0 * M_PI / 180.0);
  EXPECT_EQ(nrd.params.gate_yaw_abs, 1.5 * M_PI / 180.0);
  EXPECT_EQ(nrd.params.odometry.yaw_per_sqrt_m, 0.25 * M_PI / 180.0);
  EXPECT_EQ(nrd.params.noise.yaw_prior, 0.25 * M_PI / 180.0);  // the estimator's floor follows the prior
  EXPECT_EQ(nrd.params.match.max_dist, 0.8);
  std::remove(ini.c_str());
}

// lc_submap_radius: off (0) by default, refused by name outside [0, 100] m.
TEST(DeciderParams, SubmapRadiusIsBoundedAndNamed) {
  EXPECT_EQ(CRadarERD::Params().lc_submap_radius, 0.0);  // off: the chain window
  for (const char* bad : {"-1", "nan", "101"}) expectErdRefuses("lc_submap_radius", bad, "lc_submap_radius (");
}

// lc_match_threads: 1 by default, read when given, and refused by name
// outside [1, 16].
TEST(DeciderParams, MatchThreadsAreBoundedAndNamed) {
  EXPECT_EQ(CRadarERD::Params().lc_match_threads, 1);
  {
    CRadarERD erd;
    erd.loadParams(writeIni("threads_ok.ini", "[EdgeRegistrationDeciderParameters]\nlc_match_threads = 4\n"));
    EXPECT_EQ(erd.params.lc_match_threads, 4);
  }
  for (const char* bad : {"0", "-1", "17"})
    expectErdRefuses("lc_match_threads", bad, "lc_match_threads (" + std::string(bad) + ")");
}

// CRadarERD's counts: read when given, refused by name when not a whole
// number in range (before, "abc" was read as 0, and LC_min_nodeid_diff = -1,
// cast to a node id, silently ended every loop closure).
TEST(DeciderParams, CountsAreWholeNumbersInRange) {
  struct Count {
    const char* key;
    const char* good;
    int want;
    std::vector<const char*> bad;
  };
  const std::vector<Count> counts = {
      {"LC_min_nodeid_diff", "40", 40, {"0", "-1", "1000001", "abc", "2.5", "nan", "25x"}},
      {"lc_max_candidates", "8", 8, {"0", "-3", "101", "abc", "1e3", "inf"}},
      {"lc_candidate_spacing", "0", 0, {"-1", "1001", "x", "3.0"}},
      {"lc_submap_halfwidth", "5", 5, {"-1", "101", "nan", "4294967299"}},
      {"query_keyframes", "2", 2, {"0", "101", "two"}},
  };
  for (const Count& k : counts) {
    CRadarERD erd;
    erd.loadParams(writeIni("count_ok.ini", std::string("[EdgeRegistrationDeciderParameters]\n") + k.key + " = " + k.good + "\n"));
    const CRadarERD::Params& p = erd.params;
    const std::string key = k.key;
    const int got = key == "LC_min_nodeid_diff"     ? p.lc_min_nodeid_diff
                    : key == "lc_max_candidates"    ? p.lc_max_candidates
                    : key == "lc_candidate_spacing" ? p.lc_candidate_spacing
                    : key == "lc_submap_halfwidth"  ? p.lc_submap_halfwidth
                                                    : p.query_keyframes;
    EXPECT_EQ(got, k.want) << key;
    for (const char* bad : k.bad) expectErdRefuses(key, bad, key + " (" + bad + ") must be a whole number");
  }
  for (const char* bad : {"abc", "1.5"}) expectErdRefuses("lc_match_threads", bad, "lc_match_threads (" + std::string(bad) + ")");
}

// The ICP keys both deciders share (MatchOptions::load): match_iterations in
// [1, 1000] and match_normal_neighbours in [3, 100], refused by name. Before,
// read_int took "abc" as 0 (no normals, so no match, silently) and
// 2000000000 as given (a k-nearest search for two billion neighbours).
TEST(DeciderParams, MatchCountsAreWholeNumbersInRange) {
  for (const char* bad : {"2000000000", "-1", "0", "2", "101", "abc", "6.5", "nan"})
    expectErdRefuses("match_normal_neighbours", bad, std::string("match_normal_neighbours (") + bad + ") must be a whole number in [3, 100]");
  for (const char* bad : {"0", "-5", "1001", "x", "1e9", "inf"})
    expectErdRefuses("match_iterations", bad, std::string("match_iterations (") + bad + ") must be a whole number in [1, 1000]");
  {
    CRadarERD erd;
    erd.loadParams(writeIni("match_counts_ok.ini", "[EdgeRegistrationDeciderParameters]\nmatch_normal_neighbours = 8\n"
                                                   "match_iterations = 12\n"));
    EXPECT_EQ(erd.params.match.normal_neighbours, 8);
    EXPECT_EQ(erd.params.match.iterations, 12);
  }
  {
    // the node decider reads them through the same loader
    CRadarNRD nrd;
    const std::string ini = writeIni("nrd_match_bad.ini", "[NodeRegistrationDeciderParameters]\nmatch_normal_neighbours = 2000000000\n");
    try {
      nrd.loadParams(ini);
      ADD_FAILURE() << "NRD accepted match_normal_neighbours = 2000000000";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(ini + " [NodeRegistrationDeciderParameters]: match_normal_neighbours (2000000000)"),
                std::string::npos)
          << e.what();
    }
  }
}
