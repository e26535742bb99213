// The deciders' .ini loaders: a key that is not given leaves the struct's
// default (the only default, no literal of the loader's own), and an angle
// given in degrees is stored in radians.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "radar_erd.h"
#include "radar_gso.h"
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

namespace {
// The key of a `key = value` line of an .ini ("" for a comment, a section or
// anything else).
std::string keyOf(const std::string& line) {
  const size_t eq = line.find('=');
  if (line.empty() || line[0] == '#' || line[0] == '[' || eq == std::string::npos || eq == 0) return "";
  return line.substr(0, line.find_last_not_of(' ', eq - 1) + 1);
}

// The shipped graphslam.ini, with `key = value` in `section` in place of the
// shipped line (or added at the section's end when the file has no such key).
std::string shippedWith(const std::string& section, const std::string& key, const std::string& value) {
  std::ifstream in(CONFIG_DIR "/graphslam.ini");
  std::stringstream out;
  std::string line, current;
  bool done = false;
  auto flush = [&] {
    if (current == section && !done) out << key << " = " << value << "\n";
    done = done || current == section;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[') {
      flush();
      current = line.substr(1, line.find(']') - 1);
    }
    if (current == section && keyOf(line) == key) {
      out << key << " = " << value << "\n";
      done = true;
      continue;
    }
    out << line << "\n";
  }
  flush();
  return writeIni(section + "_" + key + ".ini", out.str());
}

// The keys of `section` in the shipped file that only the MRPT parent classes
// read: not ours to check. (class_verbosity the parents read too, and ours
// again, checked.)
const std::set<std::string> kNotOurs = {"ICP_max_distance", "ICP_goodness_thresh", "use_scan_matching",
                                        "prev_nodes_for_ICP", "LC_min_remote_nodes", "LC_eigenvalues_ratio_thresh",
                                        "LC_check_curr_partition_only", "full_partition_per_nodes",
                                        "optimization_on_second_thread", "LC_min_nodeid_diff",
                                        "max_used_consecutive_loop_closures", "max_ignored_consecutive_loop_closures"};

std::vector<std::string> shippedKeys(const std::string& section) {
  std::ifstream in(CONFIG_DIR "/graphslam.ini");
  std::vector<std::string> keys;
  std::string line, current;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[') current = line.substr(1, line.find(']') - 1);
    const std::string key = keyOf(line);
    if (current == section && !key.empty() && !kNotOurs.count(key)) keys.push_back(key);
  }
  return keys;
}

using Loader = std::function<void(const std::string&)>;
const std::vector<std::pair<std::string, Loader>> kSections = {
    {"NodeRegistrationDeciderParameters", [](const std::string& f) { CRadarNRD().loadParams(f); }},
    {"EdgeRegistrationDeciderParameters", [](const std::string& f) { CRadarERD().loadParams(f); }},
    {"OptimizerParameters", [](const std::string& f) { CRadarGSO().loadParams(f); }},
};
}  // namespace

// Every value our deciders and optimiser read from the shipped file is
// checked: nan, inf, text, a trailing unit and a value far out of range are
// each refused naming the file, the section and the key with its text (before,
// read_double took "abc" as 0 and passed nan on; a nan gate compares false
// everywhere and a nan sigma poisons every edge, silently). LC_min_nodeid_diff
// is read by MRPT's own classes as well and is covered above.
TEST(DeciderParams, EveryShippedNumberIsCheckedOnLoad) {
  size_t checked = 0;
  for (const auto& [section, load] : kSections) {
    ASSERT_NO_THROW(load(CONFIG_DIR "/graphslam.ini")) << section;
    const std::vector<std::string> keys = shippedKeys(section);
    EXPECT_GE(keys.size(), section == "OptimizerParameters" ? 4u : 20u) << section;
    for (const std::string& key : keys) {
      for (const char* bad : {"nan", "inf", "-inf", "abc", "0.3m", "1e300", "-1e300"}) {
        const std::string ini = shippedWith(section, key, bad);
        try {
          load(ini);
          ADD_FAILURE() << section << ": " << key << " = " << bad << " accepted";
        } catch (const std::exception& e) {
          const std::string want = ini + " [" + section + "]: " + key + " (" + bad + ") must be a ";
          EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
        }
        std::remove(ini.c_str());
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 7u * 60u);
}

// A number read is the number written, to the bit (strtod, as read_double's
// atof), and the ranges' ends are accepted: (lo, hi] refuses lo itself.
TEST(DeciderParams, RealsReadToTheBitWithTheirRangesEnds) {
  {
    CRadarERD erd;
    erd.loadParams(shippedWith("EdgeRegistrationDeciderParameters", "gate_xy", "2.7182818284590451"));
    EXPECT_EQ(erd.params.gate_xy, 2.7182818284590451);
  }
  {
    CRadarERD erd;
    erd.loadParams(shippedWith("EdgeRegistrationDeciderParameters", "min_inlier_fraction", "1"));
    EXPECT_EQ(erd.params.min_inlier_fraction, 1.0);
  }
  {
    CRadarERD erd;
    erd.loadParams(shippedWith("EdgeRegistrationDeciderParameters", "gate_yaw_deg", "180"));
    EXPECT_EQ(erd.params.gate_yaw, 180.0 * M_PI / 180.0);
  }
  {
    CRadarNRD nrd;
    nrd.loadParams(shippedWith("NodeRegistrationDeciderParameters", "gate_sigmas", "0"));  // 0: the gate off
    EXPECT_EQ(nrd.params.gate_sigmas, 0.0);
  }
  {
    CRadarGSO gso;
    gso.loadParams(shippedWith("OptimizerParameters", "partner_span", "-1"));  // -1: no closure partners
    EXPECT_EQ(gso.params.partner_span, -1);
  }
  struct Bad {
    const char* section;
    const char* key;
    const char* value;
    const char* says;
  };
  for (const Bad& b : std::vector<Bad>{
           {"EdgeRegistrationDeciderParameters", "information_inflation", "0", "must be a number in (0, 1000] (factor)"},
           {"NodeRegistrationDeciderParameters", "match_sigma", "0", "must be a number in (0, 10] m"},
           {"NodeRegistrationDeciderParameters", "odom_sigma_xy_min", "0", "must be a number in (0, 10] m"},
           {"NodeRegistrationDeciderParameters", "odom_sigma_yaw_min_deg", "0", "must be a number in (0, 90] deg"},
           {"NodeRegistrationDeciderParameters", "min_inlier_fraction", "1.01", "must be a number in [0, 1] (fraction)"},
           {"NodeRegistrationDeciderParameters", "odom_scale_max", "0.5", "must be a number in [0, 0.49] (fraction)"},
           {"EdgeRegistrationDeciderParameters", "gate_yaw_max_deg", "181", "must be a number in [0, 180] deg"},
           {"EdgeRegistrationDeciderParameters", "max_edges_per_node", "0", "must be a whole number in [1, 100]"},
           {"EdgeRegistrationDeciderParameters", "min_support", "2.5", "must be a whole number in [1, 100]"},
           {"OptimizerParameters", "partner_span", "-2", "must be a whole number in [-1, 1000]"},
           {"OptimizerParameters", "window_nodes", "0", "must be a whole number in [1, 100000000]"},
           {"OptimizerParameters", "optimization_distance", "0", "must be a number in (0, 100000] m"},
       }) {
    const std::string ini = shippedWith(b.section, b.key, b.value);
    const Loader& load = std::find_if(kSections.begin(), kSections.end(), [&](const auto& s) { return s.first == b.section; })->second;
    try {
      load(ini);
      ADD_FAILURE() << b.key << " = " << b.value << " accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(b.key) + " (" + b.value + ") " + b.says), std::string::npos) << e.what();
    }
    std::remove(ini.c_str());
  }
}

// The ICP's correspondence distance shrinks from max_dist to min_dist: a
// min_dist above max_dist (a growing one) is refused with both named.
TEST(DeciderParams, MatchMinDistMayNotExceedMaxDist) {
  const std::string ini = shippedWith("EdgeRegistrationDeciderParameters", "match_min_dist", "2");
  try {
    CRadarERD().loadParams(ini);
    ADD_FAILURE() << "match_min_dist 2 > match_max_dist 1.5 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("match_min_dist (2 m) must not exceed match_max_dist (1.5 m)"), std::string::npos)
        << e.what();
  }
  std::remove(ini.c_str());
}

// Switches take true / yes / 1 and false / no / 0 in any case; anything else
// ("ture", "on": read_bool took them as false, silently) is refused by name.
// class_verbosity is MRPT's level 0-3, refused outside (read_int took "abc"
// as 0, debug).
TEST(DeciderParams, SwitchesAndVerbosityAreReadOrRefusedByName) {
  const std::string nrd_s = "NodeRegistrationDeciderParameters", erd_s = "EdgeRegistrationDeciderParameters";
  for (const auto& [text, want] : std::vector<std::pair<std::string, bool>>{
           {"true", true}, {"TRUE", true}, {"Yes", true}, {"1", true}, {"false", false}, {"No", false}, {"0", false}}) {
    CRadarNRD nrd;
    nrd.loadParams(shippedWith(nrd_s, "odom_scale_estimate", text));
    EXPECT_EQ(nrd.params.scale_estimate, want) << text;
    CRadarERD erd;
    erd.loadParams(shippedWith(erd_s, "lc_second_look", text));
    EXPECT_EQ(erd.params.second_look, want) << text;
  }
  {
    CRadarNRD nrd;
    nrd.loadParams(shippedWith(nrd_s, "class_verbosity", "3"));
    EXPECT_EQ(nrd.getMinLoggingLevel(), mrpt::system::LVL_ERROR);
    nrd.loadParams(shippedWith(nrd_s, "class_verbosity", "0"));
    EXPECT_EQ(nrd.getMinLoggingLevel(), mrpt::system::LVL_DEBUG);
  }
  struct Bad {
    std::string section, key, value, says;
  };
  for (const Bad& b : std::vector<Bad>{
           {nrd_s, "odom_noise_estimate", "ture", "must be a switch: true or false (yes / no, 1 / 0)"},
           {nrd_s, "odom_use_message_covariance", "on", "must be a switch"},
           {erd_s, "lc_second_look", "2", "must be a switch"},
           {nrd_s, "class_verbosity", "4", "must be a whole number in [0, 3]"},
           {erd_s, "class_verbosity", "-1", "must be a whole number in [0, 3]"},
           {"OptimizerParameters", "class_verbosity", "abc", "must be a whole number in [0, 3]"},
       }) {
    const std::string ini = shippedWith(b.section, b.key, b.value);
    const Loader& load =
        std::find_if(kSections.begin(), kSections.end(), [&](const auto& s) { return s.first == b.section; })->second;
    try {
      load(ini);
      ADD_FAILURE() << b.section << ": " << b.key << " = " << b.value << " accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(ini + " [" + b.section + "]: " + b.key + " (" + b.value + ") " + b.says),
                std::string::npos)
          << e.what();
    }
    std::remove(ini.c_str());
  }
}
