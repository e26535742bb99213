#include "graph_optimizer.h"

#include <mrpt/graphslam/levmarq.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace radar_slam {
namespace slam {

using mrpt::graphs::TNodeID;

namespace {

std::string edgeName(const Graph2DOpt::edges_map_t::value_type& e) {
  std::ostringstream s;
  s << "edge " << e.first.first << " -> " << e.first.second;
  return s.str();
}

bool finitePose(const mrpt::poses::CPose2D& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.phi());
}

// Every node but the root, as levmarq frees them without a list.
std::set<TNodeID> allButRoot(const Graph2DOpt& g) {
  std::set<TNodeID> s;
  for (const auto& n : g.nodes)
    if (n.first != g.root) s.insert(s.end(), n.first);
  return s;
}

bool touchesFree(const std::set<TNodeID>& free, TNodeID a, TNodeID b) { return free.count(a) || free.count(b); }

}  // namespace

const std::vector<std::string>& graphOptimizerBackends() {
  static const std::vector<std::string> b{"levmarq", "mrpt_levmarq", "ceres"};
  return b;
}

void checkEdge(const Graph2DOpt::edges_map_t::value_type& e, const mrpt::poses::CPose2D& pa,
               const mrpt::poses::CPose2D& pb) {
  const TNodeID a = e.first.first, b = e.first.second;
  if (!finitePose(pa) || !finitePose(pb))
    throw GraphOptimizerError("non_finite_pose",
                              "node " + std::to_string(!finitePose(pa) ? a : b) + " has a NaN or infinite pose");
  if (!finitePose(e.second.mean)) throw GraphOptimizerError("non_finite_edge", edgeName(e) + ": NaN or infinite mean");
  const auto& I = e.second.cov_inv;
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = I(r, c);
  if (!m.allFinite()) throw GraphOptimizerError("non_finite_information", edgeName(e) + ": NaN or infinite information");
  if (!(m - m.transpose()).isZero(1e-9 * (1.0 + m.cwiseAbs().maxCoeff())))
    throw GraphOptimizerError("information_not_positive_definite", edgeName(e) + ": information is not symmetric");
  Eigen::LLT<Eigen::Matrix3d> llt(m);
  if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0))
    throw GraphOptimizerError("information_not_positive_definite",
                              edgeName(e) + ": information is not positive definite");
}

void checkGraph(const Graph2DOpt& g, const std::set<TNodeID>* free_in) {
  if (g.nodes.size() < 2)
    throw GraphOptimizerError("too_few_nodes", std::to_string(g.nodes.size()) + " node(s): nothing to optimise");
  std::set<TNodeID> own;
  if (!free_in) {
    if (!g.nodes.count(g.root))
      throw GraphOptimizerError("no_fixed_node", "root node " + std::to_string(g.root) +
                                                     " has no pose: the gauge is undefined");
    own = allButRoot(g);
  }
  const std::set<TNodeID>& free = free_in ? *free_in : own;
  if (free.empty()) throw GraphOptimizerError("no_free_node", "no node to optimise");
  for (TNodeID id : free) {
    auto it = g.nodes.find(id);
    if (it == g.nodes.end())
      throw GraphOptimizerError("missing_node", "node " + std::to_string(id) + " to optimise has no pose");
  }
  if (free.size() >= g.nodes.size() && free_in)
    throw GraphOptimizerError("no_fixed_node", "every node is free: the gauge is undefined");
  size_t used = 0;
  for (const auto& e : g.edges) {
    const TNodeID a = e.first.first, b = e.first.second;
    if (!touchesFree(free, a, b)) continue;
    auto pa = g.nodes.find(a), pb = g.nodes.find(b);
    if (pa == g.nodes.end() || pb == g.nodes.end())
      throw GraphOptimizerError("missing_node", edgeName(e) + ": node " + std::to_string(pa == g.nodes.end() ? a : b) +
                                                    " has no pose");
    checkEdge(e, pa->second, pb->second);
    ++used;
  }
  if (used == 0) throw GraphOptimizerError("no_free_node", "no edge touches a node to optimise");
}

double graphCost(const Graph2DOpt& g, const std::set<TNodeID>* free_in) {
  std::set<TNodeID> own;
  if (!free_in) own = allButRoot(g);
  const std::set<TNodeID>& free = free_in ? *free_in : own;
  double cost = 0.0;
  for (const auto& e : g.edges) {
    const TNodeID a = e.first.first, b = e.first.second;
    if (!touchesFree(free, a, b)) continue;
    auto pa = g.nodes.find(a), pb = g.nodes.find(b);
    if (pa == g.nodes.end() || pb == g.nodes.end()) continue;
    const mrpt::poses::CPose2D d = (pb->second - pa->second) - e.second.mean;  // z⁻¹ ⊕ (x_a⁻¹ ⊕ x_b)
    const Eigen::Vector3d r(d.x(), d.y(), mrpt::math::wrapToPi(d.phi()));
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = e.second.cov_inv(i, j);
    cost += r.dot(m * r);
  }
  return cost;
}

GraphOptimizerResult optimizeGraph(Graph2DOpt& g, const GraphOptimizerOptions& o, const std::set<TNodeID>* free) {
  if (o.backend != "levmarq" && o.backend != "mrpt_levmarq" && o.backend != "ceres")
    throw GraphOptimizerError("unknown_backend", "'" + o.backend + "' (known: levmarq, mrpt_levmarq, ceres)");
  checkGraph(g, free);
  if (o.backend == "ceres") return optimizeGraphCeres(g, o.max_iterations, free);
  if (o.backend == "levmarq") return optimizeGraphLevmarq(g, o.max_iterations, free);
  GraphOptimizerResult r;
  std::set<TNodeID> own;
  if (!free) own = allButRoot(g);
  const std::set<TNodeID>& fs = free ? *free : own;
  r.initial_cost = graphCost(g, &fs);
  mrpt::containers::yaml cfg = mrpt::containers::yaml::Map();
  cfg["max_iterations"] = double(o.max_iterations);
  mrpt::graphslam::TResultInfoSpaLevMarq info;
  mrpt::graphslam::optimize_graph_spa_levmarq(g, info, free, cfg);
  r.iterations = int(info.num_iters);
  r.final_cost = graphCost(g, &fs);
  r.free_nodes = fs.size();
  for (const auto& e : g.edges)
    if (touchesFree(fs, e.first.first, e.first.second)) ++r.edges;
  return r;
}

}  // namespace slam
}  // namespace radar_slam
