// The engine: headless start, every decider combination, start-up errors, the
// CLoopCloserERD build workaround, and the fix of MRPT's spanning-tree rebuild.
#include <gtest/gtest.h>
#include <unistd.h>

#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/graphslam/levmarq.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <future>
#include <sstream>
#include <fstream>
#include <map>

#include "deciders.h"
#include "garage_run.h"
#include "radar_slam/geometry.h"
#include "radar_slam/slam/metrics.h"

using namespace radar_slam;
using namespace radar_slam::slam;

namespace {

GarageData shortDrive(double laps) {
  GarageOptions g;
  g.laps = laps;
  return simulateGarage(g);
}

double maxTranslationDiff(const mrpt::graphs::CNetworkOfPoses2DInf& g, const std::vector<StampedPose>& nodes) {
  double worst = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const auto& p = g.nodes.at(mrpt::graphs::TNodeID(i));
    worst = std::max(worst, std::hypot(p.x() - nodes[i].pose.x, p.y() - nodes[i].pose.y));
  }
  return worst;
}

}  // namespace

// The MRPT constructor calls mrpt::system::pause(): with stdin an open pipe
// that never delivers, an unguarded construction would block forever.
namespace {

// A copy of the .ini at `from` (in the test's temporary folder, as `name`)
// with its line `line` replaced; "" when `from` has no such line.
std::string iniWith(const std::string& from, const std::string& line, const std::string& replacement,
                    const std::string& name) {
  std::ifstream in(from);
  std::stringstream text;
  text << in.rdbuf();
  std::string ini = text.str();
  const size_t at = ini.find(line);
  if (at == std::string::npos) return "";
  ini.replace(at, line.size(), replacement);
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << ini;
  return path;
}

}  // namespace

TEST(SlamEngine, StartsHeadlessWhateverStdinIs) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const int saved = ::dup(0);
  ::dup2(fds[0], 0);
  auto f = std::async(std::launch::async, [] {
    SlamEngine e(defaultOptions().engine);
    return e.stats().nodes;
  });
  const bool done = f.wait_for(std::chrono::seconds(60)) == std::future_status::ready;
  ::dup2(saved, 0);
  ::close(saved);
  ::close(fds[1]);
  ::close(fds[0]);
  ASSERT_TRUE(done) << "engine construction blocked on stdin";
  EXPECT_EQ(f.get(), 0u);
}

TEST(SlamEngine, StartsWithStdinClosed) {
  const int saved = ::dup(0);
  ::close(0);
  size_t nodes = 99;
  EXPECT_NO_THROW({
    SlamEngine e(defaultOptions().engine);
    nodes = e.stats().nodes;
  });
  ::dup2(saved, 0);
  ::close(saved);
  EXPECT_EQ(nodes, 0u);
}

TEST(SlamEngine, StartupErrorsAreOneLineNamingTheField) {
  auto message = [](EngineOptions o) {
    try {
      SlamEngine e(o);
    } catch (const SlamConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EngineOptions o = defaultOptions().engine;
  o.nrd = "CNoSuchNRD";
  EXPECT_NE(message(o).find("deciders_optimizers/NRD"), std::string::npos);
  EXPECT_NE(message(o).find("CNoSuchNRD"), std::string::npos);
  o = defaultOptions().engine;
  o.erd = "CNoSuchERD";
  EXPECT_NE(message(o).find("deciders_optimizers/ERD"), std::string::npos);
  o = defaultOptions().engine;
  o.gso = "CNoSuchGSO";
  EXPECT_NE(message(o).find("deciders_optimizers/GSO"), std::string::npos);
  o = defaultOptions().engine;
  o.full_optimizer = "g2o";
  EXPECT_NE(message(o).find("full_optimizer"), std::string::npos);
  EXPECT_NE(message(o).find("g2o"), std::string::npos);
  o = defaultOptions().engine;
  o.ini_file = "/nonexistent/graphslam.ini";
  const std::string m = message(o);
  EXPECT_NE(m.find("ini_file"), std::string::npos);
  EXPECT_NE(m.find("/nonexistent/graphslam.ini"), std::string::npos);
  EXPECT_EQ(m.find('\n'), std::string::npos);
  // A value a decider refuses on load reaches the user as the decider's own
  // sentence (MRPT's what() opens with a banner line, which was all that came
  // through), on one line.
  o = defaultOptions().engine;
  const std::string bad = iniWith(o.ini_file, "\ngate_xy = 2.5\n", "\ngate_xy = nan\n", "engine_gate_xy_nan.ini");
  ASSERT_FALSE(bad.empty());
  o.ini_file = bad;
  const std::string n = message(o);
  EXPECT_NE(n.find("ini_file '" + bad + "': MRPT engine failed to start: " + bad +
                   " [EdgeRegistrationDeciderParameters]: gate_xy (nan) must be a number in [0, 1000] m"),
            std::string::npos)
      << n;
  EXPECT_EQ(n.find("===="), std::string::npos) << n;
  EXPECT_EQ(n.find('\n'), std::string::npos) << n;
  std::remove(bad.c_str());
}

// Every combination the parameters offer starts and runs a short drive; this
// includes CLoopCloserERD, whose translation unit carries the -O2 workaround.
TEST(SlamEngine, EveryDeciderCombinationRuns) {
  const GarageData d = shortDrive(0.15);  // ~18 m, ~360 scans
  for (const auto& nrd : SlamEngine::nodeDeciders())
    for (const auto& erd : SlamEngine::edgeDeciders())
      for (const auto& gso : SlamEngine::optimizers()) {
        SCOPED_TRACE(nrd + " " + erd + " " + gso);
        SlamOptions o = defaultOptions();
        o.engine.nrd = nrd;
        o.engine.erd = erd;
        o.engine.gso = gso;
        std::unique_ptr<SlamPipeline> p;
        ASSERT_NO_THROW(p = runGarage(o, d));
        EXPECT_EQ(p->counters().scans_used, d.scans.size());
        if (nrd != "CEmptyNRD") EXPECT_GE(p->engine().stats().nodes, 5u);
      }
}

// loop_closer_erd.cpp: MRPT's own layout of CLoopCloserERD puts its virtual
// base CEdgeRegistrationDecider 8 bytes off the 16 its type needs (UBSan:
// misaligned constructor call). Ours puts every base at its alignment.
TEST(SlamEngine, LoopCloserErdBasesSitAtTheirAlignment) {
  using radar_slam::slam::EdgeDecider;
  for (int i = 0; i < 3; ++i) {
    std::unique_ptr<EdgeDecider> erd(radar_slam::slam::createEdgeDecider("CLoopCloserERD"));
    ASSERT_TRUE(erd);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(erd.get()) % alignof(EdgeDecider), 0u);
    EXPECT_TRUE(radar_slam::slam::loopCloserLayoutAligned(erd.get()));
  }
  // The check names only the loop closer: another decider is not one.
  std::unique_ptr<EdgeDecider> other(radar_slam::slam::createEdgeDecider("CICPCriteriaERD"));
  ASSERT_TRUE(other);
  EXPECT_FALSE(radar_slam::slam::loopCloserLayoutAligned(other.get()));
}

// full_optimizer=ceres in the engine: over a lap and a fifth (the loop
// closes, a whole-graph optimisation after every closure) none is refused,
// runs after the first use the kept factor (IncrementalGraphOptimizer), and
// the trajectory is as close to the ground truth as levmarq's (ATE raw and
// aligned within 1 cm of it). The two do not give the same poses: levmarq
// stops short of the weighted minimum (test_graph_optimizer), and the
// deciders then work from slightly different poses.
TEST(SlamEngine, CeresFullOptimizerClosesTheLoopAsWellAsLevmarq) {
  const GarageData d = shortDrive(1.2);
  std::map<std::string, AteResult> ate;
  for (const std::string b : {"levmarq", "ceres"}) {
    SCOPED_TRACE(b);
    SlamOptions o = defaultOptions();
    o.engine.full_optimizer = b;
    o.engine.full_optimization_min_residual_xy = 0.0;  // after every closure
    o.engine.full_optimization_min_residual_yaw = 0.0;
    std::unique_ptr<SlamPipeline> p;
    ASSERT_NO_THROW(p = runGarage(o, d));
    const EngineStats st = p->engine().stats();
    EXPECT_GT(st.loop_closures, 0u);
    EXPECT_GT(st.full_optimizations, 1u);
    EXPECT_TRUE(st.full_optimization_errors.empty());
    EXPECT_GT(st.full_optimization_seconds_total, 0.0);
    // Ceres keeps its factor: after the first run, the graph only grew.
    if (b == "ceres") {
      EXPECT_GT(st.full_optimizations_incremental, 0u);
      EXPECT_GE(st.full_optimization_factorisations, 1u);
    } else {
      EXPECT_EQ(st.full_optimizations_incremental, 0u);
    }
    ate[b] = computeAte(p->engine().trajectory(), d.ground_truth);
    std::printf("%s: %zu full optimisations, ATE %.4f m raw, %.4f m aligned\n", b.c_str(), st.full_optimizations,
                ate[b].unaligned, ate[b].aligned);
  }
  EXPECT_LT(ate["ceres"].unaligned, ate["levmarq"].unaligned + 0.01);
  EXPECT_LT(ate["ceres"].aligned, ate["levmarq"].aligned + 0.01);
}

// Two speed-ups that must not change a result, on a lap and a fifth with a
// whole-graph optimisation after every closure: CRadarERD's candidate
// matches on 2 threads against 1 (lc_match_threads), and the levmarq back
// end (MRPT's steps on CHOLMOD) against MRPT's own function (mrpt_levmarq),
// for the whole-graph runs and, through CRadarGSO, the local ones. The same
// trajectory to 1e-9 m, the same loop closures and optimisations.
TEST(SlamEngine, MatchingThreadsAndTheLevmarqBackEndLeaveTheResultAsItIs) {
  const GarageData d = shortDrive(1.2);
  // the .ini of defaultOptions(), with 2 threads
  const std::string two_threads =
      iniWith(syntheticGarageIni(), "lc_match_threads = 1", "lc_match_threads = 2", "two_threads.ini");
  ASSERT_FALSE(two_threads.empty());
  auto run = [&](const std::string& backend, const std::string& ini_file) {
    SlamOptions o = defaultOptions();
    o.engine.full_optimizer = backend;
    o.engine.full_optimization_min_residual_xy = 0.0;
    o.engine.full_optimization_min_residual_yaw = 0.0;
    if (!ini_file.empty()) o.engine.ini_file = ini_file;
    return runGarage(o, d);
  };
  const auto shipped = run("levmarq", "");
  const auto st = shipped->engine().stats();
  EXPECT_EQ(st.lc_match_threads, 1);
  EXPECT_GT(st.loop_closures, 10u);
  EXPECT_GT(st.full_optimizations, 1u);
  const auto ref = shipped->engine().trajectory();
  for (const auto& other : {std::make_pair(std::string("levmarq"), two_threads),
                            std::make_pair(std::string("mrpt_levmarq"), std::string())}) {
    SCOPED_TRACE(other.first + (other.second.empty() ? ", 1 thread" : ", 2 threads"));
    const auto p = run(other.first, other.second);
    EXPECT_EQ(p->engine().stats().loop_closures, st.loop_closures);
    EXPECT_EQ(p->engine().stats().full_optimizations, st.full_optimizations);
    const auto t = p->engine().trajectory();
    ASSERT_EQ(t.size(), ref.size());
    double worst = 0.0;
    for (size_t k = 0; k < t.size(); ++k)
      worst = std::max(worst, std::hypot(t[k].pose.x - ref[k].pose.x, t[k].pose.y - ref[k].pose.y));
    EXPECT_LT(worst, 1e-9);
  }
  // slam.lc_match_threads (radar_slam_offline --set, the node's parameter)
  // over the shipped .ini's 1: in use, and again the same trajectory, bit for bit
  SlamOptions o = defaultOptions();
  o.engine.full_optimization_min_residual_xy = 0.0;
  o.engine.full_optimization_min_residual_yaw = 0.0;
  o.engine.lc_match_threads = 3;
  const auto three = runGarage(o, d);
  EXPECT_EQ(three->engine().stats().lc_match_threads, 3);
  const auto t3 = three->engine().trajectory();
  ASSERT_EQ(t3.size(), ref.size());
  for (size_t k = 0; k < t3.size(); ++k) {
    EXPECT_EQ(t3[k].pose.x, ref[k].pose.x) << "scan " << k;
    EXPECT_EQ(t3[k].pose.y, ref[k].pose.y) << "scan " << k;
  }
}

// lc_submap_radius (off in the shipped .ini): a candidate's submap from the
// old-enough nodes nearest to it, of any lap, instead of its chain window.
// On two laps it must act (another trajectory), still close the loops and
// stay as accurate as the window.
TEST(SlamEngine, SpatialSubmapsActAndStillCloseTheLoops) {
  const GarageData d = shortDrive(2.2);
  const std::string spatial = iniWith(syntheticGarageIni(), "lc_submap_radius = 0", "lc_submap_radius = 3.5", "spatial_submaps.ini");
  ASSERT_FALSE(spatial.empty());
  const auto window = runGarage(defaultOptions(), d);
  SlamOptions o = defaultOptions();
  o.engine.ini_file = spatial;
  const auto near = runGarage(o, d);
  EXPECT_GT(near->engine().stats().loop_closures, 10u);
  const auto a = window->engine().trajectory(), b = near->engine().trajectory();
  ASSERT_EQ(a.size(), b.size());
  double differ = 0.0;
  for (size_t k = 0; k < a.size(); ++k) differ = std::max(differ, std::hypot(a[k].pose.x - b[k].pose.x, a[k].pose.y - b[k].pose.y));
  EXPECT_GT(differ, 1e-6) << "lc_submap_radius changed nothing";
  const AteResult ate_window = computeAte(a, d.ground_truth), ate_near = computeAte(b, d.ground_truth);
  RecordProperty("ate_window_m", std::to_string(ate_window.unaligned));
  RecordProperty("ate_spatial_m", std::to_string(ate_near.unaligned));
  EXPECT_LT(ate_near.unaligned, std::max(0.15, 1.5 * ate_window.unaligned));
  EXPECT_LT(ate_near.aligned, std::max(0.10, 1.5 * ate_window.aligned));
}

// odom_scale_estimate: the odometry's distance scale error comes out of the
// matches (synthetic odometry 3 % long: within 1 % of it; exact odometry:
// within 0.7 % of 0), and is 0 while the key is off (the shipped .ini).
TEST(SlamEngine, OdometryScaleErrorIsEstimatedWhenAsked) {
  const std::string path = iniWith(std::string(CONFIG_DIR) + "/graphslam.ini", "odom_scale_estimate = false",
                                    "odom_scale_estimate = true", "scale_on.ini");
  ASSERT_FALSE(path.empty());
  for (double e : {0.03, 0.0}) {
    SCOPED_TRACE("odometry scale error " + std::to_string(e));
    GarageOptions g;
    g.laps = 1.0;
    g.odom_scale_error = e;
    const GarageData d = simulateGarage(g);
    SlamOptions o = defaultOptions();
    o.engine.ini_file = path;
    const EngineStats on = runGarage(o, d)->engine().stats();
    EXPECT_GE(on.odom_scale_samples, 20u);
    EXPECT_NEAR(on.odom_scale_error, e, e > 0 ? 0.01 : 0.007);
    std::printf("odometry %.3f: estimated %.4f from %zu matches\n", e, on.odom_scale_error, on.odom_scale_samples);
    const EngineStats shipped = runGarage(defaultOptions(), d)->engine().stats();
    EXPECT_EQ(shipped.odom_scale_error, 0.0);
  }
}

// CLoopCloserERD over a whole lap, loop included (where it crashed at -O2).
TEST(SlamEngine, LoopCloserErdSurvivesALap) {
  SlamOptions o = defaultOptions();
  o.engine.erd = "CLoopCloserERD";
  o.engine.nrd = "CICPCriteriaNRD";
  const GarageData d = shortDrive(1.2);
  std::unique_ptr<SlamPipeline> p;
  ASSERT_NO_THROW(p = runGarage(o, d));
  EXPECT_GT(p->engine().stats().nodes, 100u);
}

// upstream #985: the stock step rebuilds every pose from a spanning tree after
// each node. Ours returns what levmarq makes of the graph.
TEST(SlamEngine, OutputIsTheOptimisedGraphNotTheSpanningTree) {
  const GarageData d = shortDrive(2.0);
  const std::string dir = ::testing::TempDir();
  for (bool stock : {false, true}) {
    SCOPED_TRACE(stock ? "stock step" : "our step");
    SlamOptions o = defaultOptions();
    o.engine.spanning_tree_rebuild = stock;
    auto p = runGarage(o, d);
    const auto nodes = p->engine().nodePoses();
    ASSERT_GT(p->engine().stats().loop_closures, 0u);
    const std::string file = dir + "/graph.graph";
    p->engine().saveGraph(file);
    mrpt::graphs::CNetworkOfPoses2DInf g;
    g.loadFromTextFile(file);
    ASSERT_EQ(g.nodeCount(), nodes.size());
    mrpt::graphs::CNetworkOfPoses2DInf tree = g;
    tree.dijkstra_nodes_estimate();
    mrpt::graphs::CNetworkOfPoses2DInf reopt = tree;
    mrpt::graphslam::TResultInfoSpaLevMarq info;
    mrpt::graphslam::optimize_graph_spa_levmarq(reopt, info);
    // The spanning tree starts its root at the identity; the saved graph's
    // root sits at the map origin's offset from the first scan (nodePoses'
    // frame): both rebuilt graphs are moved back onto it.
    const mrpt::poses::CPose2D root = g.nodes.at(g.root);
    for (auto* rebuilt : {&tree, &reopt})
      for (auto& n : rebuilt->nodes) n.second = root + n.second;
    if (stock) {
      EXPECT_LT(maxTranslationDiff(tree, nodes), 1e-3);  // the output is the spanning tree
      EXPECT_GT(maxTranslationDiff(reopt, nodes), 0.05);
    } else {
      EXPECT_GT(maxTranslationDiff(tree, nodes), 0.05);  // not the spanning tree ...
      EXPECT_LT(maxTranslationDiff(reopt, nodes), 0.02);  // ... but the optimum of the graph
    }
  }
}

// DESIGN.md: the map frame is the odometry frame's origin. A SLAM started
// after the vehicle moved (a node late to start on a loaded machine, a bag
// played from its middle) still puts map, trajectory and graph there, not at
// the base_link of its first scan (MRPT's graph root).
TEST(SlamEngine, AStartAfterTheVehicleMovedKeepsTheMapOnTheOdometryOrigin) {
  const GarageData full = shortDrive(0.6);
  const double t0 = full.scans.front().stamp + 8.0;  // 20 m into the drive at 2.5 m/s
  GarageData late;
  for (const Scan& s : full.scans)
    if (s.stamp >= t0) late.scans.push_back(s);
  for (const StampedPose& q : full.odometry)
    if (q.t >= t0 - 0.5) late.odometry.push_back(q);
  ASSERT_GT(late.scans.size(), 50u);
  PoseHistory odom(1e9);
  for (const StampedPose& q : full.odometry) odom.add(q.t, q.pose);
  auto p = runGarage(defaultOptions(), late);
  const auto traj = p->engine().trajectory();
  const auto nodes = p->engine().nodePoses();
  ASSERT_FALSE(traj.empty());
  ASSERT_FALSE(nodes.empty());
  Pose2D at_start;
  ASSERT_TRUE(odom.at(nodes.front().t, at_start));
  ASSERT_GT(std::hypot(at_start.x, at_start.y), 10.0) << "the vehicle had not moved";
  // The first node is where odometry has the vehicle (map = odom at the start) ...
  EXPECT_NEAR(nodes.front().pose.x, at_start.x, 1e-6);
  EXPECT_NEAR(nodes.front().pose.y, at_start.y, 1e-6);
  EXPECT_NEAR(nodes.front().pose.yaw, at_start.yaw, 1e-6);
  // ... and the trajectory follows the ground truth without any alignment,
  // as well as the same drive's from its start does (plus the odometry's
  // drift over the 20 m it missed).
  const AteResult from_late = computeAte(traj, full.ground_truth);
  const AteResult from_start = computeAte(runGarage(defaultOptions(), full)->engine().trajectory(), full.ground_truth);
  const double missed_drift = std::hypot(at_start.x - 0.0, at_start.y - 0.0) * 0.05;
  std::printf("raw ATE from the start %.3f m, from 8 s in %.3f m (%zu poses)\n", from_start.unaligned,
              from_late.unaligned, from_late.matched);
  EXPECT_LT(from_late.unaligned, from_start.unaligned + missed_drift);
  // The saved graph's vertices are in the map frame too.
  const std::string file = ::testing::TempDir() + "/late_graph.graph";
  p->engine().saveGraph(file);
  mrpt::graphs::CNetworkOfPoses2DInf g;
  g.loadFromTextFile(file);
  ASSERT_EQ(g.nodeCount(), nodes.size());
  EXPECT_LT(maxTranslationDiff(g, nodes), 1e-3);
}
