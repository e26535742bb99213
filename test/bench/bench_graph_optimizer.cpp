// Whole-graph optimisation (src/slam/graph_optimizer.h), levmarq (MRPT's
// steps on CHOLMOD), MRPT's own levmarq function (MrptLevmarq) and Ceres, on a garage-like pose graph shaped as CRadarERD builds it on
// the five-lap garage (604 nodes, 2,058 edges: from the second lap on, every
// node has 3 loop closures, to the same place 1, 2, 3 or 4 laps earlier):
// laps of a 40 m x 20 m rectangle (115 m), a node every 0.96 m (120 a lap),
// odometry edges with noise and a yaw bias, and from the second lap on 3
// closures a node, to the same place 1 and 2 laps earlier and in one older
// lap drawn at random. 5,000 nodes are 41.7 laps (the 48-lap drive has 5,400).
// Target: <= 50 ms at 5,000 nodes.
//   Warm: the live node's case. The graph is at its optimum, then one new
//     loop closure 0.2 m / 1 deg off the graph arrives (the engine's
//     full_optimization_min_residual_* thresholds are 0.1 m / 1 deg).
//   Cold: from the dead-reckoned odometry (metres of drift), the worst case.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>

#include "graph_optimizer.h"

using namespace radar_slam::slam;
using mrpt::poses::CPose2D;

namespace {

constexpr int kPerLap = 120;

CPose2D garagePose(int i) {
  // A 40 x 20 m rectangle (120 m), corners rounded by a 3 m radius.
  const double L = 120.0 - 4 * (6.0 - M_PI * 3.0 / 2.0);
  double s = std::fmod(i * (L / kPerLap), L);
  const double straight[4] = {34.0, 14.0, 34.0, 14.0};
  const double arc = M_PI * 3.0 / 2.0;
  double x = 3.0, y = 0.0, yaw = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (s <= straight[k]) {
      return CPose2D(x + s * std::cos(yaw), y + s * std::sin(yaw), yaw);
    }
    s -= straight[k];
    x += straight[k] * std::cos(yaw);
    y += straight[k] * std::sin(yaw);
    const double cx = x - 3.0 * std::sin(yaw), cy = y + 3.0 * std::cos(yaw);
    if (s <= arc) {
      const double a = yaw + s / 3.0;
      return CPose2D(cx + 3.0 * std::sin(a), cy - 3.0 * std::cos(a), a);
    }
    s -= arc;
    yaw += M_PI / 2;
    x = cx + 3.0 * std::sin(yaw);
    y = cy - 3.0 * std::cos(yaw);
  }
  return CPose2D(x, y, yaw);
}

mrpt::poses::CPosePDFGaussianInf edge(const CPose2D& mean, double sxy, double syaw) {
  mrpt::poses::CPosePDFGaussianInf e;
  e.mean = mean;
  e.cov_inv.setZero();
  e.cov_inv(0, 0) = e.cov_inv(1, 1) = 1.0 / (sxy * sxy);
  e.cov_inv(2, 2) = 1.0 / (syaw * syaw);
  return e;
}

struct Graphs {
  Graph2DOpt cold, optimum, warm;
  Graph2DOpt grown_start, grown;  // a lap fewer at its optimum; then that lap by odometry, + the closure
  size_t edges = 0;
};

Graphs make(int nodes) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  Graphs out;
  Graph2DOpt& g = out.cold;
  g.root = 0;
  g.nodes[0] = garagePose(0);
  for (int i = 1; i < nodes; ++i) {
    const CPose2D z = (garagePose(i) - garagePose(i - 1)) + CPose2D(0.01 * n(rng), 0.005 * n(rng), 0.0005 + 0.001 * n(rng));
    g.nodes[i] = g.nodes[i - 1] + z;
    g.insertEdge(i - 1, i, edge(z, 0.02, 0.004));
  }
  const auto closure = [&](int from, int to) {
    const CPose2D z = (garagePose(to) - garagePose(from)) + CPose2D(0.02 * n(rng), 0.02 * n(rng), 0.003 * n(rng));
    g.insertEdge(from, to, edge(z, 0.03, 0.005));
  };
  for (int i = kPerLap; i < nodes - 1; ++i) {
    const int lap = i / kPerLap;
    closure(i - kPerLap, i);
    if (lap >= 2) closure(i - 2 * kPerLap, i);
    if (lap >= 3) closure(i - kPerLap * int(3 + rng() % unsigned(lap - 2)), i);
  }
  out.warm = g;
  optimizeGraph(out.warm, GraphOptimizerOptions{"ceres", 200});
  out.optimum = out.warm;
  // The same drive a lap earlier, at its own optimum; the last lap's nodes
  // then follow by their odometry edges from there (as the engine adds them
  // between two whole-graph optimisations).
  const int early = nodes - kPerLap;
  for (const auto& e : g.edges)
    if (int(e.first.first) < early && int(e.first.second) < early) out.grown_start.insertEdge(e.first.first, e.first.second, e.second);
  for (int i = 0; i < early; ++i) out.grown_start.nodes[i] = g.nodes.at(i);
  out.grown_start.root = 0;
  optimizeGraph(out.grown_start, GraphOptimizerOptions{"ceres", 200});
  out.grown = out.grown_start;
  out.grown.edges = g.edges;
  for (int i = early; i < nodes; ++i)
    out.grown.nodes[i] = out.grown.nodes.at(i - 1) + g.edges.find({mrpt::graphs::TNodeID(i - 1), mrpt::graphs::TNodeID(i)})->second.mean;
  // The newest node, and a closure to it that disagrees with the graph.
  const int last = nodes - 1;
  const CPose2D z = (out.warm.nodes.at(last) - out.warm.nodes.at(last - kPerLap)) + CPose2D(0.2, 0.0, M_PI / 180);
  out.warm.insertEdge(last - kPerLap, last, edge(z, 0.03, 0.005));
  const CPose2D zg = (out.optimum.nodes.at(last) - out.optimum.nodes.at(last - kPerLap)) + CPose2D(0.2, 0.0, M_PI / 180);
  out.grown.insertEdge(last - kPerLap, last, edge(zg, 0.03, 0.005));
  out.edges = out.warm.edges.size();
  return out;
}

const Graphs& graphs(int nodes) {
  static std::map<int, Graphs> cache;
  auto it = cache.find(nodes);
  if (it == cache.end()) it = cache.emplace(nodes, make(nodes)).first;
  return it->second;
}

void run(benchmark::State& state, const std::string& backend, bool warm) {
  const int nodes = int(state.range(0));
  const Graphs& gs = graphs(nodes);
  const Graph2DOpt& start = warm ? gs.warm : gs.cold;
  GraphOptimizerResult r;
  for (auto _ : state) {
    state.PauseTiming();
    Graph2DOpt g = start;
    state.ResumeTiming();
    r = optimizeGraph(g, GraphOptimizerOptions{backend, 100});
    benchmark::DoNotOptimize(g.nodes.size());
  }
  state.counters["nodes"] = double(start.nodes.size());
  state.counters["edges"] = double(start.edges.size());
  state.counters["iterations"] = r.iterations;
  state.counters["cost_start"] = r.initial_cost;
  state.counters["cost_end"] = r.final_cost;
}

// IncrementalGraphOptimizer, the live engine's case: its factor was taken at
// the previous optimum (untimed, as the engine's previous whole-graph run),
// then the graph gains the closure (warm) or a whole lap of nodes and their
// closures and the closure (grown).
void runIncremental(benchmark::State& state, bool grown) {
  const int nodes = int(state.range(0));
  const Graphs& gs = graphs(nodes);
  Graph2DOpt prev = grown ? gs.grown_start : gs.optimum;
  IncrementalGraphOptimizer kept(100);
  kept.optimize(prev);
  const Graph2DOpt& start = grown ? gs.grown : gs.warm;
  GraphOptimizerResult r;
  Graph2DOpt g;
  for (auto _ : state) {
    state.PauseTiming();
    g = start;
    IncrementalGraphOptimizer opt = kept;
    state.ResumeTiming();
    r = opt.optimize(g);
    benchmark::DoNotOptimize(g.nodes.size());
  }
  // Untimed: how far from Ceres from scratch on the same graph, as shipped
  // (function tolerance 1e-6) and run on to 1e-14: poses, cost.
  for (const double tol : {1e-6, 1e-14}) {
    Graph2DOpt ref = start;
    checkGraph(ref);
    const auto rc = optimizeGraphCeres(ref, 1000, nullptr, tol);
    double worst = 0;
    for (const auto& n : ref.nodes) worst = std::max(worst, n.second.distanceTo(g.nodes.at(n.first)));
    const std::string k = tol > 1e-10 ? "ceres" : "ceres_tight";
    state.counters["vs_" + k + "_mm"] = 1000.0 * worst;
    state.counters["cost_minus_" + k] = r.final_cost - rc.final_cost;
  }
  state.counters["nodes"] = double(start.nodes.size());
  state.counters["edges"] = double(start.edges.size());
  state.counters["iterations"] = r.iterations;
  state.counters["cg"] = r.linear_iterations;
  state.counters["incremental"] = r.incremental;
  state.counters["cost_start"] = r.initial_cost;
  state.counters["cost_end"] = r.final_cost;
}

void BM_FullOptimizationWarm_Incremental(benchmark::State& s) { runIncremental(s, false); }
void BM_FullOptimizationGrown_Incremental(benchmark::State& s) { runIncremental(s, true); }

void BM_FullOptimizationWarm_Levmarq(benchmark::State& s) { run(s, "levmarq", true); }
void BM_FullOptimizationWarm_MrptLevmarq(benchmark::State& s) { run(s, "mrpt_levmarq", true); }
void BM_FullOptimizationWarm_Ceres(benchmark::State& s) { run(s, "ceres", true); }
void BM_FullOptimizationCold_Levmarq(benchmark::State& s) { run(s, "levmarq", false); }
void BM_FullOptimizationCold_MrptLevmarq(benchmark::State& s) { run(s, "mrpt_levmarq", false); }
void BM_FullOptimizationCold_Ceres(benchmark::State& s) { run(s, "ceres", false); }

}  // namespace

BENCHMARK(BM_FullOptimizationWarm_Levmarq)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationWarm_MrptLevmarq)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationWarm_Ceres)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationWarm_Incremental)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationGrown_Incremental)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationCold_Levmarq)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationCold_MrptLevmarq)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullOptimizationCold_Ceres)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
