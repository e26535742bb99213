// Our fork of mrpt::graphslam::CGraphSlamEngine (MRPT 2.5.8), 2D and headless.
// Internal to src/slam: pulls in the heavy MRPT headers.
//
// What it changes, where the defects sit:
//  * _execGraphSlamStep: the stock step calls execDijkstraNodesEstimation()
//    after every new node, which rebuilds every node pose from a shortest-hop
//    spanning tree of the edges and so overwrites what the optimiser just
//    computed (upstream #985: CEmptyGSO and CLevMarqGSO give identical
//    vertices). Ours runs the same NRD -> ERD -> GSO sequence without that
//    rebuild, so the optimised poses are the output; `spanning_tree_rebuild`
//    keeps the stock step for side-by-side measurements.
//  * After an accepted loop closure it can optimise the whole graph with
//    MRPT's levmarq (CLevMarqGSO alone alternates full and local updates),
//    when the closure disagrees with the graph by more than a threshold:
//    one that agrees changes nothing far away, and the GSO's local update
//    settles it. (A full levmarq costs O(nodes · edges) in MRPT 2.5.8, so
//    one per closure made the run time cubic in the drive's length.)
//  * CLevMarqGSO's local optimisation moves the root node (it does not
//    exclude it from the nodes it optimises); ours moves the graph back so
//    the root, and with it the map frame, stays put.
//  * The map is built here at our resolution and insertion range (the stock
//    getMap() uses a fixed 0.05 m grid and 5 m insertion distance).
#pragma once

#include <mrpt/graphslam/CGraphSlamEngine.h>

#include <map>
#include <string>

#include "graph_optimizer.h"

namespace radar_slam {
namespace slam {

using Graph2D = mrpt::graphs::CNetworkOfPoses2DInf;

class RadarGraphSlamEngine : public mrpt::graphslam::CGraphSlamEngine<Graph2D> {
 public:
  using Base = mrpt::graphslam::CGraphSlamEngine<Graph2D>;

  RadarGraphSlamEngine(const std::string& ini, mrpt::graphslam::deciders::CNodeRegistrationDecider<Graph2D>* nrd,
                       mrpt::graphslam::deciders::CEdgeRegistrationDecider<Graph2D>* erd,
                       mrpt::graphslam::optimizers::CGraphSlamOptimizer<Graph2D>* gso, bool spanning_tree_rebuild,
                       bool full_optimization_on_loop_closure, double full_optimization_min_residual_xy = 0.0,
                       double full_optimization_min_residual_yaw = 0.0);

  bool _execGraphSlamStep(mrpt::obs::CActionCollection::Ptr& action, mrpt::obs::CSensoryFrame::Ptr& observations,
                          mrpt::obs::CObservation::Ptr& observation, size_t& rawlog_entry) override;

  // A full optimisation of the whole graph, by the back end
  // setFullOptimizer() chose (graph_optimizer.h: MRPT's levmarq, or Ceres).
  // Skipped when nothing changed since the last one (no new node or edge, no
  // pose moved); a graph the optimiser refuses is left as it is and counted
  // by reason (fullOptimizationErrors()).
  void optimizeFully();
  // ceres: IncrementalGraphOptimizer, its factor kept from one run to the next.
  void setFullOptimizer(const GraphOptimizerOptions& o) {
    full_opt_ = o;
    incremental_ = IncrementalGraphOptimizer(o.max_iterations);
  }
  const IncrementalStats& incrementalStats() const { return incremental_.stats(); }
  const std::map<std::string, size_t>& fullOptimizationErrors() const { return full_opt_errors_; }
  double fullOptimizationSecondsTotal() const { return full_opt_seconds_total_; }
  double fullOptimizationSecondsMax() const { return full_opt_seconds_max_; }
  const nodes_to_scans2D_t& nodeScans() const { return m_nodes_to_laser_scans2D; }
  Graph2D& graph() { return m_graph; }
  std::map<std::string, int> edgeStats() const;
  size_t fullOptimizations() const { return full_optimizations_; }
  // The largest disagreement of the edges between `node` and nodes other than
  // its chain neighbours with the graph's current poses: translation (m) and
  // rotation (rad) of z⁻¹ ⊕ (x_from⁻¹ ⊕ x_to), each maximised separately.
  std::pair<double, double> closureResidual(mrpt::graphs::TNodeID node) const;

 private:
  bool fixedStep(mrpt::obs::CActionCollection::Ptr& action, mrpt::obs::CSensoryFrame::Ptr& observations,
                 mrpt::obs::CObservation::Ptr& observation);
  void keepRootFixed();
  bool stock_;
  bool root_set_ = false;
  mrpt::poses::CPose2D root_pose_;
  bool full_opt_on_lc_;
  double full_min_xy_, full_min_yaw_;
  size_t full_optimizations_ = 0;
  GraphOptimizerOptions full_opt_;
  IncrementalGraphOptimizer incremental_;
  std::map<std::string, size_t> full_opt_errors_;
  double full_opt_seconds_total_ = 0.0, full_opt_seconds_max_ = 0.0;
  Graph2D last_optimized_;  // the graph as the last full optimisation left it
  bool have_last_optimized_ = false;
};

}  // namespace slam
}  // namespace radar_slam
