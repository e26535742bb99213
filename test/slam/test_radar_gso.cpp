// CRadarGSO (src/slam/radar_gso.h): its local update frees exactly the recent
// nodes near the newest one, leaves every other node bit for bit where it
// was (the root included), and lets a loop closure to a fixed old node pull
// the recent drift out. Bad parameters are an error naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "radar_gso.h"

using namespace radar_slam::slam;
using mrpt::poses::CPose2D;

namespace {

constexpr int kNodes = 120;
constexpr double kRadius = 10.0;

CPose2D truePose(int i) {
  const double a = 2 * M_PI * i / kNodes;
  return CPose2D(kRadius * std::sin(a), kRadius * (1 - std::cos(a)), a);
}

mrpt::poses::CPosePDFGaussianInf edge(const CPose2D& mean) {
  mrpt::poses::CPosePDFGaussianInf e;
  e.mean = mean;
  e.cov_inv.setIdentity();
  e.cov_inv *= 100.0;
  return e;
}

// A circle driven by odometry with a yaw bias: the poses drift.
Graph2D driftingCircle(int nodes) {
  Graph2D g;
  g.root = 0;
  g.nodes[0] = truePose(0);
  for (int i = 1; i < nodes; ++i) {
    const CPose2D odo = (truePose(i) - truePose(i - 1)) + CPose2D(0, 0, 0.004);
    g.nodes[i] = g.nodes[i - 1] + odo;
    g.insertEdge(i - 1, i, edge(truePose(i) - truePose(i - 1) + CPose2D(0, 0, 0.004)));
  }
  return g;
}

double closureError(const Graph2D& g, NodeId from, NodeId to) {
  const CPose2D err = (truePose(int(to)) - truePose(int(from))) - (g.nodes.at(to) - g.nodes.at(from));
  return err.norm();
}

}  // namespace

TEST(RadarGso, FreesOnlyRecentNearbyNodesAndKeepsTheRestBitForBit) {
  Graph2D g = driftingCircle(kNodes);
  const NodeId newest = kNodes - 1, old = 3;
  g.insertEdge(old, newest, edge(truePose(int(newest)) - truePose(int(old))));
  const Graph2D before = g;

  CRadarGSO gso;
  gso.params.window_nodes = 40;
  gso.params.optimization_distance = 8.0;
  gso.params.partner_span = -1;
  gso.setGraphPtr(&g);
  ASSERT_TRUE(gso.updateState(nullptr, nullptr, nullptr));
  EXPECT_EQ(gso.localOptimizations(), 1u);

  std::set<NodeId> expected;
  for (NodeId id = newest - 39; id <= newest; ++id)
    if (before.nodes.at(id).distanceTo(before.nodes.at(newest)) <= 8.0) expected.insert(id);
  ASSERT_FALSE(expected.empty());
  ASSERT_LT(expected.size(), 40u);  // the window reaches nodes farther than 8 m
  EXPECT_EQ(gso.lastFreeNodes(), expected);

  for (const auto& n : before.nodes) {
    if (expected.count(n.first)) continue;
    EXPECT_EQ(g.nodes.at(n.first).x(), n.second.x()) << "node " << n.first;
    EXPECT_EQ(g.nodes.at(n.first).y(), n.second.y()) << "node " << n.first;
    EXPECT_EQ(g.nodes.at(n.first).phi(), n.second.phi()) << "node " << n.first;
  }
  // The closure to the fixed old node took out most of the drift.
  const double e0 = closureError(before, old, newest), e1 = closureError(g, old, newest);
  EXPECT_GT(e0, 1.0);
  EXPECT_LT(e1, 0.5 * e0);
}

TEST(RadarGso, FreesClosurePartnersAndTheirChainNeighboursNearby) {
  Graph2D g = driftingCircle(kNodes);
  const NodeId newest = kNodes - 1;
  // The old node nearest the newest one in the drifted graph, outside the window.
  NodeId close = 3;
  for (NodeId id = 3; id < newest - 25; ++id)
    if (g.nodes.at(id).distanceTo(g.nodes.at(newest)) < g.nodes.at(close).distanceTo(g.nodes.at(newest))) close = id;
  // closures from the new pass back to it and to node 50 (across the circle)
  g.insertEdge(50, newest - 2, edge(truePose(int(newest) - 2) - truePose(50)));
  g.insertEdge(close, newest - 1, edge(truePose(int(newest) - 1) - truePose(int(close))));
  const Graph2D before = g;
  CRadarGSO gso;
  gso.params.window_nodes = 20;
  gso.params.optimization_distance = 6.0;
  gso.params.partner_span = 2;
  gso.setGraphPtr(&g);
  gso.updateState(nullptr, nullptr, nullptr);
  const auto near = [&](NodeId id) { return before.nodes.at(id).distanceTo(before.nodes.at(newest)) <= 6.0; };
  std::set<NodeId> expected;
  for (NodeId id = newest - 19; id <= newest; ++id)
    if (near(id)) expected.insert(id);
  // the partners of the recent nodes (chain edges included) +-2, when near
  std::set<NodeId> partners = {50, close, newest - 20};
  for (NodeId p : partners)
    for (NodeId id = p - 2; id <= p + 2; ++id)
      if (near(id)) expected.insert(id);
  ASSERT_FALSE(near(50));
  ASSERT_TRUE(near(close));
  EXPECT_EQ(gso.lastFreeNodes(), expected);
  EXPECT_FALSE(gso.lastFreeNodes().count(50));
  EXPECT_TRUE(gso.lastFreeNodes().count(close));
}

TEST(RadarGso, RunsOncePerNewNodeOnly) {
  Graph2D g = driftingCircle(20);
  CRadarGSO gso;
  gso.setGraphPtr(&g);
  gso.updateState(nullptr, nullptr, nullptr);
  gso.updateState(nullptr, nullptr, nullptr);
  EXPECT_EQ(gso.localOptimizations(), 1u);
  g.nodes[20] = g.nodes[19] + CPose2D(0.5, 0, 0);
  g.insertEdge(19, 20, edge(CPose2D(0.5, 0, 0)));
  gso.updateState(nullptr, nullptr, nullptr);
  EXPECT_EQ(gso.localOptimizations(), 2u);
  EXPECT_FALSE(gso.lastFreeNodes().count(g.root));
}

TEST(RadarGso, BadParametersNameTheFile) {
  const std::string ini = ::testing::TempDir() + "radar_gso_bad.ini";
  std::ofstream(ini) << "[OptimizerParameters]\nwindow_nodes = 0\n";
  CRadarGSO gso;
  try {
    gso.loadParams(ini);
    FAIL() << "window_nodes = 0 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(ini), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("window_nodes"), std::string::npos) << e.what();
  }
  std::remove(ini.c_str());
}

namespace {

// Grows a drifting circle by one node per step (chain edge, and from step 30
// on a closure onto an older node every third step, listed as CRadarERD
// lists them); `unlisted` steps add a closure between two old nodes as well,
// which no list names. After each step the GSO kept over the whole drive
// moves the nodes exactly as a new GSO (indexing every edge) does on a copy.
void growAndCompare(bool list_sources, const std::set<int>& unlisted, size_t* reindexes) {
  Graph2D g = driftingCircle(3), ref;
  CRadarGSO kept;
  kept.params.window_nodes = 30;
  kept.params.optimization_distance = 8.0;
  std::vector<NodeId> sources;
  if (list_sources) kept.closure_sources = [&sources] { return sources; };
  kept.setGraphPtr(&g);
  for (int i = 3; i < 2 * kNodes; ++i) {
    sources.clear();
    const CPose2D odo = (truePose(i) - truePose(i - 1)) + CPose2D(0, 0, 0.004);
    g.nodes[NodeId(i)] = g.nodes[NodeId(i - 1)] + odo;
    g.insertEdge(NodeId(i - 1), NodeId(i), edge(odo));
    if (i >= kNodes && i % 3 == 0) {
      const NodeId j = NodeId(i - kNodes);
      g.insertEdge(j, NodeId(i), edge(truePose(i) - truePose(int(j))));
      g.insertEdge(j, NodeId(i), edge(truePose(i) - truePose(int(j))));  // a parallel edge too
      sources.push_back(j);
    }
    if (unlisted.count(i)) g.insertEdge(NodeId(i - 40), NodeId(i - 30), edge(truePose(i - 30) - truePose(i - 40)));
    ref = g;
    CRadarGSO fresh;
    fresh.params = kept.params;
    fresh.setGraphPtr(&ref);
    kept.updateState(nullptr, nullptr, nullptr);
    fresh.updateState(nullptr, nullptr, nullptr);
    ASSERT_EQ(kept.lastFreeNodes(), fresh.lastFreeNodes()) << "step " << i;
    for (const auto& n : ref.nodes) {
      const CPose2D& p = g.nodes.at(n.first);
      ASSERT_EQ(p.x(), n.second.x()) << "step " << i << " node " << n.first;
      ASSERT_EQ(p.y(), n.second.y()) << "step " << i << " node " << n.first;
      ASSERT_EQ(p.phi(), n.second.phi()) << "step " << i << " node " << n.first;
    }
  }
  *reindexes = kept.fullReindexes();
}

}  // namespace

TEST(RadarGso, TheEdgeIndexFollowsAGrowingGraphAsAWalkOverEveryEdgeWould) {
  size_t reindexes = 0;
  // the closures' sources listed: one index of every edge, at the first step
  growAndCompare(true, {}, &reindexes);
  EXPECT_EQ(reindexes, 1u);
  // two closures between old nodes that no list names: each found out by the
  // count of new edges, and everything indexed again
  growAndCompare(true, {150, 151}, &reindexes);
  EXPECT_EQ(reindexes, 3u);
  // no list (another edge decider): a new index after every closure step
  growAndCompare(false, {}, &reindexes);
  EXPECT_EQ(reindexes, 1u + size_t((2 * kNodes - 1) / 3 - (kNodes - 1) / 3));
}

// NodePoses (node_poses.h), the list CRadarGSO and CRadarERD walk instead of
// the graph's node map: always the map's nodes in id order with their
// current poses, as the graph grows and is assigned in place, and when it
// shrinks or gains a node below the last one; a graph that does not keep
// nodes in place (copied over, cleared and refilled) is listed afresh.
TEST(NodePoses, ListsTheGraphsNodesInIdOrderWithTheirCurrentPoses) {
  using radar_slam::slam::NodePoses;
  NodePoses::Graph g;
  NodePoses list;
  list.setNodesStayInPlace(true);
  auto same = [&](const char* step) {
    const auto& l = list.of(g);
    ASSERT_EQ(l.size(), g.nodes.size()) << step;
    size_t i = 0;
    for (const auto& n : g.nodes) {
      EXPECT_EQ(l[i]->first, n.first) << step;
      EXPECT_EQ(&l[i]->second, &n.second) << step;  // the graph's own pose, not a copy
      ++i;
    }
  };
  same("empty");
  for (mrpt::graphs::TNodeID id = 0; id < 50; ++id) {
    g.nodes[id] = mrpt::poses::CPose2D(double(id), 0.0, 0.0);
    same("growing");
  }
  EXPECT_EQ(list.rebuilds(), 0u);  // every call appended to the list
  g.nodes[7] = mrpt::poses::CPose2D(-1.0, 2.0, 0.5);  // in place, as the optimisers write
  same("assigned");
  EXPECT_EQ(list.of(g)[7]->second.x(), -1.0);
  EXPECT_EQ(list.rebuilds(), 0u);
  g.nodes.erase(std::prev(g.nodes.end()));
  same("shrunk");
  g.nodes.erase(g.nodes.begin());
  same("first gone");
  g.nodes.erase(20);
  g.nodes[200] = mrpt::poses::CPose2D();  // as many as before, the last one new
  g.nodes.erase(21);
  g.nodes[20] = mrpt::poses::CPose2D();   // ... and one back below the last
  same("below the last");
  EXPECT_EQ(list.rebuilds(), 3u);  // shrunk, first gone, below the last (by the count)
  g.nodes.clear();
  same("cleared");
  // Not in place (the stock step's rebuild of the node map): listed every call.
  list.setNodesStayInPlace(false);
  for (int round = 0; round < 3; ++round) {
    NodePoses::Graph other;
    for (mrpt::graphs::TNodeID id = 0; id < NodePoses::Graph::global_poses_t::key_type(40 + round); ++id)
      other.nodes[id] = mrpt::poses::CPose2D(double(round), double(id), 0.0);
    g.nodes = other.nodes;  // copied over: the map may reuse or replace its elements
    same("copied over");
    g.nodes.clear();
    for (mrpt::graphs::TNodeID id = 0; id < 41; ++id) g.nodes[id] = mrpt::poses::CPose2D(0.0, double(id), 1.0);
    same("cleared and refilled");
  }
}
