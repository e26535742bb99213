#include "radar_graphslam_engine.h"

#include <mrpt/graphslam/levmarq.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/obs_utils.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "radar_erd.h"
#include "radar_gso.h"

namespace radar_slam {
namespace slam {

namespace {

// Same nodes at the same poses and the same edges (ids and means).
bool sameGraph(const Graph2D& a, const Graph2D& b) {
  if (a.nodes.size() != b.nodes.size() || a.edges.size() != b.edges.size()) return false;
  for (auto i = a.nodes.begin(), j = b.nodes.begin(); i != a.nodes.end(); ++i, ++j)
    if (i->first != j->first || !(i->second == j->second)) return false;
  for (auto i = a.edges.begin(), j = b.edges.begin(); i != a.edges.end(); ++i, ++j)
    if (i->first != j->first || !(i->second.mean == j->second.mean) || !(i->second.cov_inv == j->second.cov_inv))
      return false;
  return true;
}

}  // namespace

RadarGraphSlamEngine::RadarGraphSlamEngine(const std::string& ini,
                                           mrpt::graphslam::deciders::CNodeRegistrationDecider<Graph2D>* nrd,
                                           mrpt::graphslam::deciders::CEdgeRegistrationDecider<Graph2D>* erd,
                                           mrpt::graphslam::optimizers::CGraphSlamOptimizer<Graph2D>* gso,
                                           bool spanning_tree_rebuild, bool full_optimization_on_loop_closure,
                                           double full_optimization_min_residual_xy,
                                           double full_optimization_min_residual_yaw)
    : Base(ini, "", "", nullptr, nrd, erd, gso),
      stock_(spanning_tree_rebuild),
      full_opt_on_lc_(full_optimization_on_loop_closure),
      full_min_xy_(full_optimization_min_residual_xy),
      full_min_yaw_(full_optimization_min_residual_yaw) {
  // CRadarGSO finds the edges CRadarERD added by their sources.
  auto* radar_gso = dynamic_cast<CRadarGSO*>(gso);
  const auto* radar_erd = dynamic_cast<const CRadarERD*>(erd);
  if (radar_gso && radar_erd) radar_gso->closure_sources = [radar_erd] { return radar_erd->lastClosureSources(); };
  // Our step only adds nodes and assigns poses in place; the stock one
  // rebuilds the node map after every node (node_poses.h).
  if (radar_gso) radar_gso->nodePoses().setNodesStayInPlace(!stock_);
  if (auto* e = dynamic_cast<CRadarERD*>(erd)) e->nodePoses().setNodesStayInPlace(!stock_);
}

bool RadarGraphSlamEngine::_execGraphSlamStep(mrpt::obs::CActionCollection::Ptr& action,
                                              mrpt::obs::CSensoryFrame::Ptr& observations,
                                              mrpt::obs::CObservation::Ptr& observation, size_t& rawlog_entry) {
  if (stock_) return Base::_execGraphSlamStep(action, observations, observation, rawlog_entry);
  return fixedStep(action, observations, observation);
}

// The stock step (CGraphSlamEngine_impl.h, _execGraphSlamStep) without the
// visualisation and without execDijkstraNodesEstimation().
bool RadarGraphSlamEngine::fixedStep(mrpt::obs::CActionCollection::Ptr& action,
                                     mrpt::obs::CSensoryFrame::Ptr& observations,
                                     mrpt::obs::CObservation::Ptr& observation) {
  using namespace mrpt::obs;
  ASSERT_(m_has_read_config);
  if (m_init_timestamp == INVALID_TIMESTAMP) {
    m_init_timestamp = getTimeStamp(action, observations, observation);
    m_observation_only_dataset = bool(observation);
  }

  bool registered;
  {
    std::lock_guard<std::mutex> lock(m_graph_section);
    registered = m_node_reg->updateState(action, observations, observation);
  }
  if (auto scan = mrpt::obs::utils::getObservation<CObservation2DRangeScan>(observations, observation)) {
    m_last_laser_scan2D = scan;
    if (!m_first_laser_scan2D) m_first_laser_scan2D = scan;
  }
  if (registered) {
    if (m_is_first_time_node_reg) {
      std::lock_guard<std::mutex> lock(m_graph_section);
      m_nodeID_max = 0;
      if (m_graph.nodeCount() != 2)
        THROW_EXCEPTION(mrpt::format("first node registration made %u nodes, expected 2",
                                     unsigned(m_graph.nodeCount())));
      m_nodes_to_laser_scans2D[m_nodeID_max] = m_first_laser_scan2D;
      m_is_first_time_node_reg = false;
    }
    m_nodeID_max++;
    m_edge_counter.addEdge("Odometry");
  }
  monitorNodeRegistration(registered, "NodeRegistrationDecider");
  {
    std::lock_guard<std::mutex> lock(m_graph_section);
    m_edge_reg->updateState(action, observations, observation);
  }
  monitorNodeRegistration(registered, "EdgeRegistrationDecider");
  // Judged before the GSO's update moves the nodes near the new one.
  bool full = false;
  if (registered && full_opt_on_lc_ && m_edge_reg->justInsertedLoopClosure()) {
    const auto r = closureResidual(mrpt::graphs::TNodeID(m_graph.nodeCount() - 1));
    full = r.first > full_min_xy_ || r.second > full_min_yaw_;
  }
  {
    std::lock_guard<std::mutex> lock(m_graph_section);
    m_optimizer->updateState(action, observations, observation);
  }
  monitorNodeRegistration(registered, "GraphSlamOptimizer");
  keepRootFixed();

  m_curr_timestamp = getTimeStamp(action, observations, observation);
  if (action) {
    mrpt::poses::CPose3D inc;
    action->getFirstMovementEstimationMean(inc);
    m_curr_odometry_only_pose += pose_t(inc);
    m_odometry_poses.push_back(m_curr_odometry_only_pose);
  }
  if (registered) {
    m_nodes_to_laser_scans2D[m_nodeID_max] = m_last_laser_scan2D;
    if (full) optimizeFully();
    m_map_is_cached = false;
  }
  return true;
}

// CLevMarqGSO's local optimisation picks the nodes near the newest one
// without excluding the root, so the root (the map frame: base_link at the
// first scan) drifts. Moving the whole graph back is the same solution in the
// map frame the root defines.
void RadarGraphSlamEngine::keepRootFixed() {
  std::lock_guard<std::mutex> lock(m_graph_section);
  auto it = m_graph.nodes.find(m_graph.root);
  if (it == m_graph.nodes.end()) return;
  if (!root_set_) {
    root_pose_ = it->second;
    root_set_ = true;
    return;
  }
  const mrpt::poses::CPose2D fix = root_pose_ + (mrpt::poses::CPose2D() - it->second);
  if (fix.norm() < 1e-12 && std::fabs(fix.phi()) < 1e-12) return;
  for (auto& n : m_graph.nodes) n.second = fix + n.second;
}

std::pair<double, double> RadarGraphSlamEngine::closureResidual(mrpt::graphs::TNodeID node) const {
  double xy = 0, yaw = 0;
  auto take = [&](const Graph2D::edges_map_t::value_type& e) {
    const auto from = e.first.first, to = e.first.second;
    if ((from != node && to != node) || (from > to ? from - to : to - from) <= 1) return;
    auto a = m_graph.nodes.find(from), b = m_graph.nodes.find(to);
    if (a == m_graph.nodes.end() || b == m_graph.nodes.end()) return;
    const mrpt::poses::CPose2D err = (mrpt::poses::CPose2D() - e.second.mean) + (b->second - a->second);
    xy = std::max(xy, err.norm());
    yaw = std::max(yaw, std::fabs(mrpt::math::wrapToPi(err.phi())));
  };
  // The newest node's edges are the ones its deciders just inserted: with
  // CRadarERD, its closures (from -> node, listed) and none from the node;
  // with another decider, every edge is looked at.
  const auto* erd = dynamic_cast<const CRadarERD*>(m_edge_reg);
  if (erd && node + 1 == m_graph.nodeCount()) {
    std::set<mrpt::graphs::TNodeID> seen;
    for (auto from : erd->lastClosureSources()) {
      if (!seen.insert(from).second) continue;
      const auto r = m_graph.edges.equal_range({from, node});
      for (auto it = r.first; it != r.second; ++it) take(*it);
    }
    for (auto it = m_graph.edges.lower_bound({node, 0}); it != m_graph.edges.end() && it->first.first == node; ++it)
      take(*it);
    return {xy, yaw};
  }
  for (const auto& e : m_graph.edges) take(e);
  return {xy, yaw};
}

void RadarGraphSlamEngine::optimizeFully() {
  std::lock_guard<std::mutex> lock(m_graph_section);
  if (m_graph.nodeCount() < 3) return;
  // Incremental: the optimum of an unchanged graph is where it already is.
  if (have_last_optimized_ && sameGraph(m_graph, last_optimized_)) return;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (full_opt_.backend == "ceres")
      incremental_.optimize(m_graph);  // the graph mostly only grew since the last run
    else
      optimizeGraph(m_graph, full_opt_);  // 100 iterations, as levmarq's default
  } catch (const GraphOptimizerError& e) {
    ++full_opt_errors_[e.reason()];
    MRPT_LOG_WARN_STREAM("full optimisation skipped: " << e.what());
    return;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  full_opt_seconds_total_ += s;
  full_opt_seconds_max_ = std::max(full_opt_seconds_max_, s);
  ++full_optimizations_;
  m_map_is_cached = false;
  last_optimized_.nodes = m_graph.nodes;
  last_optimized_.edges = m_graph.edges;
  have_last_optimized_ = true;
}

std::map<std::string, int> RadarGraphSlamEngine::edgeStats() const {
  std::map<std::string, int> m;
  m_edge_reg->getEdgesStats(&m);
  return m;
}

}  // namespace slam
}  // namespace radar_slam
