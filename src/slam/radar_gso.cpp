#include "radar_gso.h"

#include <mrpt/config/CConfigFile.h>

#include <algorithm>
#include <iostream>
#include <vector>

#include "graph_optimizer.h"

#include "ini_values.h"

namespace radar_slam {
namespace slam {

CRadarGSO::CRadarGSO() { this->initializeLoggers("CRadarGSO"); }

void CRadarGSO::loadParams(const std::string& fname) {
  mrpt::graphslam::CRegistrationDeciderOrOptimizer<Graph2D>::loadParams(fname);
  mrpt::config::CConfigFile c(fname);
  const std::string s = "OptimizerParameters";
  Params& p = params;
  // Each key's range and unit; a value outside, or not a number, is refused
  // by name (ini_values.h).
  readReal(c, fname, s, "optimization_distance", 0, 100000, "m", &p.optimization_distance, true);
  readCount(c, fname, s, "window_nodes", 1, 100000000, &p.window_nodes);
  readCount(c, fname, s, "partner_span", -1, 1000, &p.partner_span);
  readCount(c, fname, s, "max_iterations", 1, 100000, &p.max_iterations);
  readVerbosity(c, fname, s, this);
}

void CRadarGSO::printParams() const {
  std::cout << "CRadarGSO: the last " << params.window_nodes << " nodes within " << params.optimization_distance
            << " m of the newest and their closure partners +-" << params.partner_span << ", "
            << params.max_iterations << " iterations\n";
}

bool CRadarGSO::updateState(mrpt::obs::CActionCollection::Ptr, mrpt::obs::CSensoryFrame::Ptr,
                            mrpt::obs::CObservation::Ptr) {
  const size_t n = m_graph->nodeCount();
  if (n > last_node_count_) {
    last_node_count_ = n;
    optimizeGraph();
  }
  return true;
}

void CRadarGSO::optimizeGraph() {
  free_.clear();
  Graph2D& g = *m_graph;
  if (g.nodes.size() < size_t(params.min_nodes)) return;
  const NodeId newest = g.nodes.rbegin()->first;  // the largest id
  const mrpt::poses::CPose2D at = g.nodes.rbegin()->second;
  const auto nearNewest = [&](const mrpt::poses::CPose2D& p) {
    return p.distanceTo(at) <= params.optimization_distance;
  };
  // Every node near the newest one: 1 recent (free), 3 older (fixed unless a
  // partner: 2); 0 farther. The edges touching them are gathered in one pass.
  flag_.assign(newest + 1, 0);
  const NodeId first = newest >= NodeId(params.window_nodes) ? newest - NodeId(params.window_nodes) + 1 : 0;
  for (const NodePoses::Node* n : poses_.of(g))
    if (nearNewest(n->second)) flag_[n->first] = (n->first >= first && n->first != g.root) ? 1 : 3;
  // The edges touching a flagged node, each once (from its lower flagged
  // end), then in the edge map's order: the sub-graph, and so the result, are
  // the same as from a walk over every edge.
  indexEdges(g);
  near_edges_.clear();
  const NodeId span = std::min<NodeId>(newest + 1, NodeId(adj_.size()));
  for (NodeId f = 0; f < span; ++f) {
    if (!flag_[f]) continue;
    for (EdgeRef e : adj_[f]) {
      const NodeId a = e->first.first, b = e->first.second;
      if (a > newest || b > newest) continue;
      const NodeId other = a == f ? b : a;
      if (flag_[other] && other < f) continue;  // listed from `other`
      near_edges_.push_back(e);
    }
  }
  std::stable_sort(near_edges_.begin(), near_edges_.end(),
                   [](EdgeRef x, EdgeRef y) { return x->first < y->first; });
  if (params.partner_span >= 0) {
    // Older nodes an edge ties to a recent one (loop closures), with
    // partner_span chain neighbours on each side, near the newest node.
    const long k = params.partner_span;
    for (const auto* e : near_edges_) {
      const NodeId a = e->first.first, b = e->first.second;
      if ((flag_[a] == 1) == (flag_[b] == 1)) continue;
      const long other = long(flag_[a] == 1 ? b : a);
      for (long o = std::max(0L, other - k); o <= std::min(long(newest), other + k); ++o)
        if (flag_[o] == 3 && NodeId(o) != g.root) flag_[o] = 2;
    }
  }
  // The edges touching a free node, and the fixed nodes at their other ends.
  const auto isFree = [&](NodeId id) { return flag_[id] == 1 || flag_[id] == 2; };
  Graph2D sub;
  for (const auto* e : near_edges_) {
    const NodeId a = e->first.first, b = e->first.second;
    if (!isFree(a) && !isFree(b)) continue;
    const auto pa = g.nodes.find(a), pb = g.nodes.find(b);
    if (pa == g.nodes.end() || pb == g.nodes.end()) continue;
    sub.nodes[a] = pa->second;
    sub.nodes[b] = pb->second;
    sub.insertEdge(a, b, e->second);
  }
  // A free node with no edge (cannot happen with an odometry chain) is left alone.
  NodeId fixed = mrpt::graphs::INVALID_NODEID;
  for (const auto& n : sub.nodes) {
    if (isFree(n.first))
      free_.insert(free_.end(), n.first);
    else if (fixed == mrpt::graphs::INVALID_NODEID)
      fixed = n.first;
  }
  if (free_.empty() || fixed == mrpt::graphs::INVALID_NODEID) return;  // nothing fixed: gauge undefined
  sub.root = fixed;

  // MRPT's levmarq steps (graph_optimizer_levmarq.cpp: its result, without
  // its O(edges x nodes) index walk).
  optimizeGraphLevmarq(sub, params.max_iterations, &free_);
  for (NodeId id : free_) g.nodes[id] = sub.nodes[id];
  ++local_optimizations_;
}

void CRadarGSO::indexOne(EdgeRef e) {
  const NodeId a = e->first.first, b = e->first.second;
  const NodeId hi = std::max(a, b);
  if (hi >= adj_.size()) adj_.resize(size_t(hi) + 1);
  adj_[a].push_back(e);
  if (b != a) adj_[b].push_back(e);
  indexed_end_ = std::max(indexed_end_, hi + 1);
}

void CRadarGSO::indexAll(const Graph2D& g) {
  adj_.clear();
  indexed_end_ = 0;
  for (const auto& e : g.edges) indexOne(&e);
  indexed_edges_ = g.edges.size();
  indexed_graph_ = &g;
  ++full_reindexes_;
}

// Edges are only ever added to the graph (by the deciders; multimap elements
// keep their addresses). The ones added since the last call touch a node id
// >= indexed_end_ when they come from the node decider (last node -> new one)
// or from CRadarERD (its listed closure sources -> the new node): those are
// found by key. When that accounts for fewer than were added (another
// decider: closures between old nodes), or edges went missing, every edge is
// indexed again, as the walk before this index did on every call.
void CRadarGSO::indexEdges(const Graph2D& g) {
  if (indexed_graph_ != &g || g.edges.size() < indexed_edges_) {
    indexAll(g);
    return;
  }
  const size_t added = g.edges.size() - indexed_edges_;
  if (added == 0) return;
  const NodeId end = indexed_end_;
  std::vector<EdgeRef> found;
  for (auto it = g.edges.lower_bound({end, 0}); it != g.edges.end(); ++it) found.push_back(&*it);
  std::vector<NodeId> from;
  if (end > 0) from.push_back(end - 1);
  if (closure_sources)
    for (NodeId s : closure_sources())
      if (s < end) from.push_back(s);
  std::sort(from.begin(), from.end());
  from.erase(std::unique(from.begin(), from.end()), from.end());
  for (NodeId s : from)
    for (auto it = g.edges.lower_bound({s, end}); it != g.edges.end() && it->first.first == s; ++it)
      found.push_back(&*it);
  if (found.size() != added) {
    indexAll(g);
    return;
  }
  for (EdgeRef e : found) indexOne(e);
  indexed_edges_ = g.edges.size();
}

}  // namespace slam
}  // namespace radar_slam
