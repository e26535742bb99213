// optimizeGraph (src/slam/graph_optimizer.h): the Ceres back end reaches the
// same minimum as MRPT's levmarq on a drifting loop with closures and
// anisotropic, correlated information; nodes it must not move stay bit for
// bit; a degenerate graph is refused by a named reason and left untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <mrpt/graphslam/levmarq.h>

#include "graph_optimizer.h"

using namespace radar_slam::slam;
using mrpt::graphs::TNodeID;
using mrpt::poses::CPose2D;

namespace {

constexpr int kNodes = 150;  // two laps of 75 nodes

CPose2D truePose(int i) {
  const double a = 2 * M_PI * i / 75.0;
  return CPose2D(12.0 * std::sin(a), 6.0 * (1 - std::cos(a)), a);
}

mrpt::poses::CPosePDFGaussianInf edge(const CPose2D& mean, double sxy, double syaw, double corr) {
  mrpt::poses::CPosePDFGaussianInf e;
  e.mean = mean;
  e.cov_inv.setZero();
  e.cov_inv(0, 0) = 1.0 / (sxy * sxy);
  e.cov_inv(1, 1) = 0.5 / (sxy * sxy);  // anisotropic
  e.cov_inv(0, 1) = e.cov_inv(1, 0) = corr / (sxy * sxy);
  e.cov_inv(2, 2) = 1.0 / (syaw * syaw);
  e.cov_inv(0, 2) = e.cov_inv(2, 0) = 0.1 * corr / (sxy * syaw);
  return e;
}

// Odometry with noise and a yaw bias (dead-reckoned initial guess), loop
// closures from the second lap to the first with their own noise.
Graph2DOpt loopGraph(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Graph2DOpt g;
  g.root = 0;
  g.nodes[0] = truePose(0);
  for (int i = 1; i < kNodes; ++i) {
    const CPose2D z = (truePose(i) - truePose(i - 1)) + CPose2D(0.02 * n(rng), 0.02 * n(rng), 0.004 + 0.003 * n(rng));
    g.nodes[i] = g.nodes[i - 1] + z;
    g.insertEdge(i - 1, i, edge(z, 0.02, 0.003, 0.2));
  }
  for (int i = 80; i < kNodes; i += 7) {
    const int j = i - 75;
    const CPose2D z = (truePose(i) - truePose(j)) + CPose2D(0.01 * n(rng), 0.01 * n(rng), 0.002 * n(rng));
    g.insertEdge(j, i, edge(z, 0.01, 0.002, -0.3));
  }
  return g;
}

GraphOptimizerOptions backend(const std::string& b) {
  GraphOptimizerOptions o;
  o.backend = b;
  return o;
}

void expectSamePoses(const Graph2DOpt& a, const Graph2DOpt& b, double tol_xy, double tol_yaw) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  double worst_xy = 0, worst_yaw = 0;
  for (const auto& n : a.nodes) {
    const CPose2D& q = b.nodes.at(n.first);
    worst_xy = std::max(worst_xy, std::hypot(n.second.x() - q.x(), n.second.y() - q.y()));
    worst_yaw = std::max(worst_yaw, std::fabs(mrpt::math::wrapToPi(n.second.phi() - q.phi())));
  }
  EXPECT_LT(worst_xy, tol_xy);
  EXPECT_LT(worst_yaw, tol_yaw);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectBitForBit(const Graph2DOpt& a, const Graph2DOpt& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (const auto& n : a.nodes) {
    const CPose2D& q = b.nodes.at(n.first);
    EXPECT_TRUE(sameBits(n.second.x(), q.x())) << "node " << n.first;
    EXPECT_TRUE(sameBits(n.second.y(), q.y())) << "node " << n.first;
    EXPECT_TRUE(sameBits(n.second.phi(), q.phi())) << "node " << n.first;
  }
}

// MRPT's levmarq run to convergence (its defaults stop at a relative step of
// 1e-6 of the whole state's norm, or after 100 iterations).
void levmarqConverged(Graph2DOpt& g, const std::set<TNodeID>* free = nullptr) {
  mrpt::containers::yaml cfg = mrpt::containers::yaml::Map();
  cfg["max_iterations"] = 2000.0;
  cfg["e1"] = 1e-14;
  cfg["e2"] = 1e-14;
  mrpt::graphslam::TResultInfoSpaLevMarq info;
  mrpt::graphslam::optimize_graph_spa_levmarq(g, info, free, cfg);
}

std::string refusal(Graph2DOpt g, const std::string& b, const std::set<TNodeID>* free = nullptr) {
  const Graph2DOpt before = g;
  try {
    optimizeGraph(g, backend(b), free);
  } catch (const GraphOptimizerError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(e.reason() + ": ", 0), 0u) << e.what();
    expectBitForBit(before, g);
    return e.reason();
  }
  return "accepted";
}

}  // namespace

// Both back ends from the same dead-reckoned start (the loop's correction is
// metres). Ceres's result (its default stopping rules, as shipped) is within
// 0.2 mm / 0.001 deg of levmarq's fixed point (levmarq run to convergence
// from Ceres's result moves no node farther; measured: 0.09 mm), its
// cost is not above levmarq's, and its poses are within 5 mm / 0.01 deg of
// levmarq's with its default stopping rules: levmarq accepts a step only if
// it lowers the *unweighted* squared error, and on seed 1 it stops 2.1 mm /
// 0.006 deg short of the weighted minimum (cost 235.23727 vs 235.23691;
// Ceres started at levmarq's end reaches 235.23691 too).
TEST(GraphOptimizer, CeresEqualsLevmarqOnALoopWithClosures) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Graph2DOpt start = loopGraph(seed);
    Graph2DOpt lm = start, ce = start;
    const auto rl = optimizeGraph(lm, backend("levmarq"));
    const auto rc = optimizeGraph(ce, backend("ceres"));
    // The problem is not trivial: the start is far from the optimum.
    EXPECT_GT(rl.initial_cost, 1000.0 * rl.final_cost);
    EXPECT_DOUBLE_EQ(rl.initial_cost, rc.initial_cost);
    double moved = 0;
    for (const auto& n : start.nodes) moved = std::max(moved, n.second.distanceTo(lm.nodes.at(n.first)));
    EXPECT_GT(moved, 0.5);
    EXPECT_LE(rc.final_cost, rl.final_cost * (1 + 1e-9));
    Graph2DOpt fixed_point = ce;
    levmarqConverged(fixed_point);
    expectSamePoses(fixed_point, ce, 2e-4, 0.001 * M_PI / 180);
    expectSamePoses(lm, ce, 5e-3, 0.01 * M_PI / 180);
    EXPECT_EQ(rc.edges, start.edges.size());
    EXPECT_EQ(rc.free_nodes, size_t(kNodes - 1));
    // The root (the gauge) does not move in either.
    EXPECT_TRUE(sameBits(ce.nodes.at(0).x(), start.nodes.at(0).x()));
    EXPECT_TRUE(sameBits(ce.nodes.at(0).phi(), start.nodes.at(0).phi()));
    EXPECT_TRUE(sameBits(lm.nodes.at(0).x(), start.nodes.at(0).x()));
  }
}

// A warm start at the optimum stays there (both).
TEST(GraphOptimizer, WarmStartAtTheOptimumStaysPut) {
  Graph2DOpt g = loopGraph(4);
  optimizeGraph(g, backend("levmarq"));
  Graph2DOpt ce = g;
  const auto r = optimizeGraph(ce, backend("ceres"));
  EXPECT_LE(r.final_cost, r.initial_cost * (1 + 1e-9));
  expectSamePoses(g, ce, 1e-4, 1e-5);
}

// Only the free nodes move; the rest, bit for bit; both agree on the free ones
// (as above: Ceres's result is levmarq's fixed point).
TEST(GraphOptimizer, FreeSubsetMovesOnlyTheFreeNodes) {
  const Graph2DOpt start = loopGraph(5);
  std::set<TNodeID> free;
  for (TNodeID i = 100; i < TNodeID(kNodes); ++i) free.insert(i);
  Graph2DOpt lm = start, ce = start;
  levmarqConverged(lm, &free);
  const auto rc = optimizeGraph(ce, backend("ceres"), &free);
  EXPECT_EQ(rc.free_nodes, free.size());
  double moved = 0;
  for (const auto& n : start.nodes) {
    if (free.count(n.first)) {
      moved = std::max(moved, n.second.distanceTo(ce.nodes.at(n.first)));
      continue;
    }
    EXPECT_EQ(ce.nodes.at(n.first).x(), n.second.x()) << n.first;
    EXPECT_EQ(ce.nodes.at(n.first).y(), n.second.y()) << n.first;
    EXPECT_EQ(ce.nodes.at(n.first).phi(), n.second.phi()) << n.first;
  }
  EXPECT_GT(moved, 0.1);
  EXPECT_LE(graphCost(ce, &free), graphCost(lm, &free) * (1 + 1e-9));
  Graph2DOpt fixed_point = ce;
  levmarqConverged(fixed_point, &free);
  expectSamePoses(fixed_point, ce, 2e-4, 0.001 * M_PI / 180);
  expectSamePoses(lm, ce, 5e-3, 0.01 * M_PI / 180);
}

TEST(GraphOptimizer, DegenerateGraphsAreRefusedByName) {
  for (const std::string b : {"levmarq", "mrpt_levmarq", "ceres"}) {
    SCOPED_TRACE(b);
    Graph2DOpt one;
    one.root = 0;
    one.nodes[0] = CPose2D(1, 2, 0.3);
    EXPECT_EQ(refusal(one, b), "too_few_nodes");
    EXPECT_EQ(refusal(Graph2DOpt(), b), "too_few_nodes");

    const Graph2DOpt good = loopGraph(6);
    EXPECT_EQ(refusal(good, b), "accepted");

    Graph2DOpt nan_info = good;
    nan_info.edges.begin()->second.cov_inv(1, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(refusal(nan_info, b), "non_finite_information");

    Graph2DOpt inf_info = good;
    std::next(inf_info.edges.begin(), 40)->second.cov_inv(2, 2) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(refusal(inf_info, b), "non_finite_information");

    Graph2DOpt negative = good;
    std::next(negative.edges.begin(), 10)->second.cov_inv(2, 2) = -1.0;
    EXPECT_EQ(refusal(negative, b), "information_not_positive_definite");

    Graph2DOpt singular = good;  // positive semi-definite only: no yaw information
    auto& s = std::next(singular.edges.begin(), 20)->second.cov_inv;
    s(2, 2) = s(0, 2) = s(2, 0) = 0.0;
    EXPECT_EQ(refusal(singular, b), "information_not_positive_definite");

    Graph2DOpt zero = good;
    std::next(zero.edges.begin(), 30)->second.cov_inv.setZero();
    EXPECT_EQ(refusal(zero, b), "information_not_positive_definite");

    Graph2DOpt asym = good;
    std::next(asym.edges.begin(), 5)->second.cov_inv(0, 1) += 10.0;
    EXPECT_EQ(refusal(asym, b), "information_not_positive_definite");

    Graph2DOpt nan_pose = good;
    nan_pose.nodes[50] = CPose2D(std::numeric_limits<double>::quiet_NaN(), 0, 0);
    EXPECT_EQ(refusal(nan_pose, b), "non_finite_pose");

    Graph2DOpt nan_mean = good;
    nan_mean.edges.begin()->second.mean = CPose2D(0, std::numeric_limits<double>::quiet_NaN(), 0);
    EXPECT_EQ(refusal(nan_mean, b), "non_finite_edge");

    Graph2DOpt dangling = good;
    dangling.insertEdge(3, 999, good.edges.begin()->second);
    EXPECT_EQ(refusal(dangling, b), "missing_node");

    Graph2DOpt rootless = good;
    rootless.root = 12345;
    EXPECT_EQ(refusal(rootless, b), "no_fixed_node");

    std::set<TNodeID> all;
    for (const auto& n : good.nodes) all.insert(n.first);
    EXPECT_EQ(refusal(good, b, &all), "no_fixed_node");
    const std::set<TNodeID> none;
    EXPECT_EQ(refusal(good, b, &none), "no_free_node");
    const std::set<TNodeID> ghost{777};
    EXPECT_EQ(refusal(good, b, &ghost), "missing_node");

    Graph2DOpt isolated;  // two nodes, no edge
    isolated.root = 0;
    isolated.nodes[0] = CPose2D();
    isolated.nodes[1] = CPose2D(1, 0, 0);
    EXPECT_EQ(refusal(isolated, b), "no_free_node");
  }
  EXPECT_EQ(refusal(loopGraph(7), "g2o"), "unknown_backend");
}

// A self-loop edge (a node to itself) has a constant error: Ceres cannot take
// the same block twice, so it leaves it out; the result equals levmarq's.
TEST(GraphOptimizer, SelfLoopEdgeIsHarmless) {
  Graph2DOpt g = loopGraph(8);
  g.insertEdge(40, 40, edge(CPose2D(0.1, 0, 0.01), 0.05, 0.01, 0.0));
  Graph2DOpt lm = g, ce = g;
  levmarqConverged(lm);
  optimizeGraph(ce, backend("ceres"));
  expectSamePoses(lm, ce, 2e-4, 0.001 * M_PI / 180);
}

// IncrementalGraphOptimizer: after its first call (Ceres, then the factor),
// a graph that only grew is solved with the kept factor and lands on the
// same minimum as Ceres from scratch on the grown graph run to a function
// tolerance of 1e-14 (0.5 mm / 0.002 deg, cost to 1e-9 of it); its cost is
// not above that of Ceres as shipped (function tolerance 1e-6); and it is
// levmarq's fixed point (levmarq run to convergence from
// its result moves no node farther than 0.2 mm / 0.001 deg; levmarq from the
// grown graph itself stops short of the weighted minimum, see above).
namespace {

// A closure between a first-lap and a second-lap node that disagrees with
// the graph's current poses by 0.2 m and 1 deg.
void disagreeingClosure(Graph2DOpt& g, TNodeID from, TNodeID to) {
  const CPose2D z = (g.nodes.at(to) - g.nodes.at(from)) + CPose2D(0.2, 0.0, M_PI / 180);
  g.insertEdge(from, to, edge(z, 0.01, 0.002, -0.3));
}

void expectSameMinimum(const Graph2DOpt& start, const Graph2DOpt& inc, double inc_cost) {
  Graph2DOpt ce = start, fixed_point = inc;  // Ceres as shipped, levmarq from inc
  const auto rc = optimizeGraph(ce, backend("ceres"));
  (void)rc;
  levmarqConverged(fixed_point);
  {
    SCOPED_TRACE("levmarq's fixed point");
    expectSamePoses(fixed_point, inc, 2e-4, 0.001 * M_PI / 180);
  }
  // Ceres from scratch stops at its function tolerance (cost change 1e-6 of
  // the cost), up to 3 mm from the incremental result along the graph's
  // flattest direction, at a higher cost: the incremental result is the
  // nearer to the minimum. Run to 1e-14, Ceres agrees with it.
  EXPECT_LE(inc_cost, rc.final_cost * (1 + 1e-9));
  EXPECT_GE(inc_cost, rc.final_cost * (1 - 1e-6));
  Graph2DOpt tight = start;
  const auto rt = optimizeGraphCeres(tight, 1000, nullptr, 1e-14);
  SCOPED_TRACE("Ceres from scratch to a function tolerance of 1e-14");
  expectSamePoses(tight, inc, 5e-4, 0.002 * M_PI / 180);
  EXPECT_NEAR(inc_cost, rt.final_cost, 1e-9 * rt.final_cost);
  EXPECT_NEAR(inc_cost, graphCost(inc), 1e-9 * inc_cost);
}

}  // namespace

TEST(IncrementalGraphOptimizer, ANewClosureReachesTheSameMinimum) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Graph2DOpt g = loopGraph(seed);
    IncrementalGraphOptimizer opt;
    const auto first = opt.optimize(g);
    EXPECT_FALSE(first.incremental);
    EXPECT_EQ(opt.stats().full, 1u);
    EXPECT_EQ(opt.stats().factorisations, 1u);
    disagreeingClosure(g, 12, 87);
    const Graph2DOpt start = g;
    const auto r = opt.optimize(g);
    EXPECT_TRUE(r.incremental);
    EXPECT_FALSE(r.factorised);
    EXPECT_EQ(opt.stats().full, 1u);
    EXPECT_EQ(opt.stats().incremental, 1u);
    EXPECT_EQ(opt.stats().updates, 1u);
    EXPECT_GT(r.initial_cost, r.final_cost + 10.0);  // the closure moved the graph
    double moved = 0;
    for (const auto& n : start.nodes) moved = std::max(moved, n.second.distanceTo(g.nodes.at(n.first)));
    EXPECT_GT(moved, 0.01);
    expectSameMinimum(start, g, r.final_cost);
    EXPECT_TRUE(sameBits(g.nodes.at(0).x(), start.nodes.at(0).x()));  // the root stays
    EXPECT_TRUE(sameBits(g.nodes.at(0).phi(), start.nodes.at(0).phi()));
  }
}

// New nodes (by odometry from the last optimum) with their edges and a
// closure: spare slots and the low-rank part, no new factor.
TEST(IncrementalGraphOptimizer, NewNodesReachTheSameMinimum) {
  const Graph2DOpt whole = loopGraph(5);
  const TNodeID early = kNodes - 10;
  Graph2DOpt g;
  g.root = 0;
  for (const auto& n : whole.nodes)
    if (n.first < early) g.nodes[n.first] = n.second;
  for (const auto& e : whole.edges)
    if (e.first.first < early && e.first.second < early) g.insertEdge(e.first.first, e.first.second, e.second);
  IncrementalGraphOptimizer opt;
  opt.optimize(g);
  for (const auto& e : whole.edges)
    if (e.first.first >= early || e.first.second >= early) {
      if (e.first.second == e.first.first + 1) g.nodes[e.first.second] = g.nodes.at(e.first.first) + e.second.mean;
      g.insertEdge(e.first.first, e.first.second, e.second);
    }
  disagreeingClosure(g, 70, kNodes - 1);
  ASSERT_EQ(g.nodes.size(), size_t(kNodes));
  const Graph2DOpt start = g;
  const auto r = opt.optimize(g);
  EXPECT_TRUE(r.incremental);
  EXPECT_FALSE(r.factorised);
  EXPECT_EQ(opt.stats().full, 1u);
  EXPECT_EQ(opt.stats().updates, start.edges.size() - (whole.edges.size() - 11));  // the 10 chain edges, 1 old closure, 1 new
  expectSameMinimum(start, g, r.final_cost);
}

// Anything but growth (an edge changed, an edge removed) goes back to Ceres
// from scratch (bit for bit Ceres as shipped) and a new factor.
TEST(IncrementalGraphOptimizer, AChangedOrRemovedEdgeStartsOver) {
  Graph2DOpt g = loopGraph(6);
  IncrementalGraphOptimizer opt;
  opt.optimize(g);
  auto it = g.edges.find({TNodeID(40), TNodeID(41)});
  ASSERT_NE(it, g.edges.end());
  it->second.mean = it->second.mean + CPose2D(0.05, 0.0, 0.0);
  Graph2DOpt start = g;
  auto r = opt.optimize(g);
  EXPECT_FALSE(r.incremental);
  EXPECT_EQ(opt.stats().full, 2u);
  Graph2DOpt ce = start;
  optimizeGraph(ce, backend("ceres"));
  expectBitForBit(ce, g);
  g.edges.erase(g.edges.find({TNodeID(5), TNodeID(80)}));
  start = g;
  r = opt.optimize(g);
  EXPECT_FALSE(r.incremental);
  EXPECT_EQ(opt.stats().full, 3u);
  EXPECT_EQ(opt.stats().factorisations, 3u);
  ce = start;
  optimizeGraph(ce, backend("ceres"));
  expectBitForBit(ce, g);
  // The kept factor serves the next closure again.
  disagreeingClosure(g, 12, 87);
  start = g;
  r = opt.optimize(g);
  EXPECT_TRUE(r.incremental);
  expectSameMinimum(start, g, r.final_cost);
}

// A bad new edge or node is refused by checkGraph's reasons, the graph left
// bit for bit, and the kept state still serves the next good call.
TEST(IncrementalGraphOptimizer, BadNewEdgesAndNodesAreRefusedByName) {
  Graph2DOpt g = loopGraph(7);
  IncrementalGraphOptimizer opt;
  opt.optimize(g);
  const auto refused = [&](Graph2DOpt bad) {
    const Graph2DOpt before = bad;
    try {
      opt.optimize(bad);
    } catch (const GraphOptimizerError& e) {
      expectBitForBit(before, bad);
      return e.reason();
    }
    return std::string("accepted");
  };
  Graph2DOpt bad = g;
  auto e = edge(CPose2D(1, 0, 0), 0.01, 0.002, 0.0);
  e.cov_inv(1, 1) = std::numeric_limits<double>::quiet_NaN();
  bad.insertEdge(3, 90, e);
  EXPECT_EQ(refused(bad), "non_finite_information");
  bad = g;
  e = edge(CPose2D(1, 0, 0), 0.01, 0.002, 0.0);
  e.cov_inv(2, 2) = -1.0;
  bad.insertEdge(3, 90, e);
  EXPECT_EQ(refused(bad), "information_not_positive_definite");
  bad = g;
  bad.insertEdge(kNodes - 1, kNodes + 5, edge(CPose2D(1, 0, 0), 0.01, 0.002, 0.0));
  EXPECT_EQ(refused(bad), "missing_node");
  bad = g;
  bad.nodes[kNodes] = CPose2D(std::numeric_limits<double>::infinity(), 0, 0);
  bad.insertEdge(kNodes - 1, kNodes, edge(CPose2D(1, 0, 0), 0.01, 0.002, 0.0));
  EXPECT_EQ(refused(bad), "non_finite_pose");
  EXPECT_EQ(opt.stats().full, 1u);
  disagreeingClosure(g, 12, 87);
  const Graph2DOpt start = g;
  const auto r = opt.optimize(g);
  EXPECT_TRUE(r.incremental);
  expectSameMinimum(start, g, r.final_cost);
}

// Past 24 new edges, or more new nodes than spare slots, the kept factor is
// replaced by one at the current poses (counted), with the same minimum.
TEST(IncrementalGraphOptimizer, ManyNewEdgesOrNodesTakeANewFactor) {
  const Graph2DOpt whole = loopGraph(8);
  for (const TNodeID early : {TNodeID(kNodes - 20), TNodeID(70)}) {  // 20 nodes + 23 edges: 24 edges; 80 nodes: 64 slots
    SCOPED_TRACE("from node " + std::to_string(early));
    Graph2DOpt g;
    g.root = 0;
    for (const auto& n : whole.nodes)
      if (n.first < early) g.nodes[n.first] = n.second;
    for (const auto& e : whole.edges)
      if (e.first.first < early && e.first.second < early) g.insertEdge(e.first.first, e.first.second, e.second);
    IncrementalGraphOptimizer opt;
    opt.optimize(g);
    for (const auto& e : whole.edges)
      if (e.first.first >= early || e.first.second >= early) {
        if (e.first.second == e.first.first + 1) g.nodes[e.first.second] = g.nodes.at(e.first.first) + e.second.mean;
        g.insertEdge(e.first.first, e.first.second, e.second);
      }
    for (TNodeID i = 5; i < 30; i += 5) disagreeingClosure(g, i, i + 75);
    const Graph2DOpt start = g;
    const auto r = opt.optimize(g);
    EXPECT_TRUE(r.incremental);
    EXPECT_TRUE(r.factorised);
    EXPECT_EQ(opt.stats().full, 1u);
    // A new factor before the solve; from node 70 (80 nodes dead-reckoned,
    // metres off) a third after it: the conjugate gradients needed many
    // iterations, the factor had gone stale.
    EXPECT_GE(opt.stats().factorisations, 2u);
    EXPECT_EQ(opt.stats().updates, 0u);  // the new factor holds them all
    expectSameMinimum(start, g, r.final_cost);
  }
}

// The levmarq back end takes MRPT's steps (graph_optimizer_levmarq.cpp):
// against MRPT's own function (mrpt_levmarq) after 1, 2, 3, 5 and 100 steps,
// from a dead-reckoned start (metres of correction), with a free subset, and
// from an optimised graph given a closure 0.2 m / 1 deg off (where a step is
// soon rejected and MRPT's loop runs out), the same poses to 1e-9 m and
// 1e-9 rad and the same cost.
TEST(GraphOptimizer, LevmarqIsMrptsLevmarqStepForStep) {
  std::set<TNodeID> subset;
  for (TNodeID i = 60; i < 150; ++i) subset.insert(i);
  for (unsigned seed : {1u, 2u, 3u}) {
    for (int iters : {1, 2, 3, 5, 100}) {
      for (int kind = 0; kind < 3; ++kind) {
        SCOPED_TRACE("seed " + std::to_string(seed) + ", " + std::to_string(iters) + " iterations, case " +
                     std::to_string(kind));
        Graph2DOpt g = loopGraph(seed);
        if (kind == 2) {
          levmarqConverged(g);
          disagreeingClosure(g, 10, 85);
        }
        Graph2DOpt ours = g, theirs = g;
        GraphOptimizerOptions a = backend("levmarq"), b = backend("mrpt_levmarq");
        a.max_iterations = b.max_iterations = iters;
        const std::set<TNodeID>* free = kind == 1 ? &subset : nullptr;
        const auto ra = optimizeGraph(ours, a, free);
        const auto rb = optimizeGraph(theirs, b, free);
        expectSamePoses(ours, theirs, 1e-9, 1e-9);
        EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-9 * (1.0 + rb.final_cost));
        EXPECT_EQ(ra.edges, rb.edges);
        EXPECT_LE(ra.iterations, iters);
        if (kind == 1)
          for (const auto& n : g.nodes)
            if (!subset.count(n.first)) {
              EXPECT_TRUE(sameBits(n.second.x(), ours.nodes.at(n.first).x()));
              EXPECT_TRUE(sameBits(n.second.phi(), ours.nodes.at(n.first).phi()));
            }
        if (iters == 100 && kind == 0) {
          EXPECT_LT(ra.final_cost, 0.01 * ra.initial_cost);
        }
      }
    }
  }
}

// CRadarGSO calls the levmarq back end without optimizeGraph's checks: a NaN
// or infinite edge mean or pose there moves no node (the step's norm is not
// finite, so it stops before the first step), and nothing throws.
TEST(GraphOptimizer, LevmarqAloneLeavesANonFiniteGraphAsItIs) {
  for (int kind = 0; kind < 3; ++kind) {
    SCOPED_TRACE("case " + std::to_string(kind));
    Graph2DOpt g = loopGraph(4);
    const double bad = kind == 1 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
    if (kind < 2)
      g.edges.begin()->second.mean.x(bad);
    else
      g.nodes.at(70).y(bad);
    const Graph2DOpt before = g;
    GraphOptimizerResult r;
    ASSERT_NO_THROW(r = optimizeGraphLevmarq(g, 100, nullptr));
    EXPECT_EQ(r.iterations, 1);
    for (const auto& n : before.nodes) {
      const CPose2D& q = g.nodes.at(n.first);
      EXPECT_TRUE(sameBits(n.second.x(), q.x()) && sameBits(n.second.y(), q.y()) && sameBits(n.second.phi(), q.phi()))
          << "node " << n.first;
    }
  }
}
