// CRadarGSO: our graph optimiser, written against MRPT's CGraphSlamOptimizer
// interface. After each new node it optimises, with MRPT's sparse levmarq steps
// (optimizeGraphLevmarq, graph_optimizer.h),
// the recent nodes near the newest one (the last window_nodes node ids within
// optimization_distance of it) and the older nodes their loop closures tie
// them to (with partner_span chain neighbours each side, also within
// optimization_distance), while every other node they are tied to stays
// fixed, on a copy of just those nodes and edges. The free set is bounded by
// the window and the closures per node, not by how often the place was
// visited. The edges of those nodes come from an index of the edges per node,
// kept up to date from the edges added since the last update, not from a walk
// over the whole edge map (on the 48-lap drive that walk was 13 % of the
// offline run's time); the sub-graph, and so the result, are the same.
//
// Why not CLevMarqGSO (MRPT 2.5.8): its local update frees every node within
// optimization_distance, from every earlier pass over the same place, it
// copies and walks the whole edge map and all nodes for each new node; and
// it optimises the whole graph after every other loop closure. Over a
// 30-minute drive of repeated laps those made the run time quadratic in the
// drive's length (5 laps: 27x real time; 37 laps, 30 minutes of data: not
// done after 15.5 minutes). Whole-graph optimisation is the engine's job here
// (radar_graphslam_engine.h): after a closure that disagrees with the graph, and at the end.
#pragma once

#include <mrpt/graphslam/interfaces/CGraphSlamOptimizer.h>

#include <functional>
#include <set>
#include <vector>

#include "deciders.h"
#include "node_poses.h"

namespace radar_slam {
namespace slam {

class CRadarGSO : public mrpt::graphslam::optimizers::CGraphSlamOptimizer<Graph2D> {
 public:
  CRadarGSO();
  bool updateState(mrpt::obs::CActionCollection::Ptr action, mrpt::obs::CSensoryFrame::Ptr observations,
                   mrpt::obs::CObservation::Ptr observation) override;
  // The local update around the newest node.
  void optimizeGraph() override;
  void loadParams(const std::string& source_fname) override;  // [OptimizerParameters]
  void printParams() const override;

  struct Params {
    double optimization_distance = 10.0;  // m from the newest node
    int window_nodes = 60;                // only this many newest node ids are free
    // ... and the older nodes an edge ties to them (loop closures), with this
    // many chain neighbours each side, within optimization_distance (-1: none)
    int partner_span = 3;
    int max_iterations = 100;
    int min_nodes = 3;                    // no optimisation in a smaller graph
  } params;

  // The free nodes of the last local update (for tests).
  const std::set<NodeId>& lastFreeNodes() const { return free_; }
  size_t localOptimizations() const { return local_optimizations_; }

 private:
  size_t last_node_count_ = 0;
  std::set<NodeId> free_;
  std::vector<char> flag_;  // per node id (radar_gso.cpp)
  NodePoses poses_;         // the graph's nodes, for the walk over them all
  using EdgeRef = const Graph2D::edges_map_t::value_type*;
  std::vector<EdgeRef> near_edges_;
  size_t local_optimizations_ = 0;
  // The edges touching each node id (both ends), kept up to date from the
  // edges added since the last call (radar_gso.cpp: indexEdges), so that a
  // local update reads the edges of the nodes near the newest one instead of
  // walking the whole edge map.
  void indexEdges(const Graph2D& g);
  void indexAll(const Graph2D& g);
  void indexOne(EdgeRef e);
  std::vector<std::vector<EdgeRef>> adj_;
  size_t indexed_edges_ = 0;  // g.edges.size() when indexed
  NodeId indexed_end_ = 0;    // 1 + the largest node id of an indexed edge
  const Graph2D* indexed_graph_ = nullptr;
  size_t full_reindexes_ = 0;

 public:
  // How often the edge index was rebuilt from every edge (the edges added
  // since the last call could not all be found from the newest nodes).
  size_t fullReindexes() const { return full_reindexes_; }
  // The sources of the newest node's loop closures, when the edge decider
  // lists them (CRadarERD): where to look for the edges it added.
  std::function<std::vector<NodeId>()> closure_sources;
  // The list of the graph's nodes its walks over them all read (node_poses.h).
  NodePoses& nodePoses() { return poses_; }
};

}  // namespace slam
}  // namespace radar_slam
