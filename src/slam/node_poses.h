// The graph's nodes in id order, as pointers into the graph's own node map
// (internal to src/slam). CRadarERD and CRadarGSO look at every node's pose
// for each new node (which nodes lie near it); walking the std::map chases
// one pointer per node through memory scattered over the whole drive (4 % of
// the 30-minute drive's offline time), where a walk over this list issues
// the loads independently. The poses are read through the pointers, so they
// are always the graph's current ones. The contract: a map's elements stay
// where they are while nodes are only added, each at an id above the others,
// and poses are assigned in place, which is all the engine, its deciders and
// its optimisers do. Each call checks what it can cheaply: fewer nodes than
// listed, the first or the last listed node not where it was, or a count
// that does not add up lists the map afresh.
#pragma once

#include <mrpt/graphs/CNetworkOfPoses.h>

#include <vector>

namespace radar_slam {
namespace slam {

class NodePoses {
 public:
  using Graph = mrpt::graphs::CNetworkOfPoses2DInf;
  using Node = Graph::global_poses_t::value_type;  // (id, pose)

  // Whoever owns the graph says whether it keeps to the contract above
  // (RadarGraphSlamEngine: yes, but not with spanning_tree_rebuild, whose
  // stock step rebuilds the node map after every node). Until then, and
  // when not, every call lists the map afresh: the walk this list replaces.
  void setNodesStayInPlace(bool stay) {
    stay_ = stay;
    list_.clear();
  }

  // The nodes of `g`, in the map's (id) order.
  const std::vector<const Node*>& of(const Graph& g) {
    const auto& nodes = g.nodes;
    const bool kept = stay_ && !list_.empty() && list_.size() <= nodes.size() && list_.front() == &*nodes.begin();
    auto it = kept ? nodes.find(last_id_) : nodes.end();  // by the id kept apart: the listed node may be gone
    if (kept && it != nodes.end() && &*it == list_.back()) {
      for (++it; it != nodes.end(); ++it) list_.push_back(&*it);
      if (list_.size() == nodes.size()) {  // else a node came below the last listed
        last_id_ = list_.back()->first;
        return list_;
      }
    }
    if (stay_ && !list_.empty()) ++rebuilds_;
    list_.clear();
    for (const Node& n : nodes) list_.push_back(&n);
    if (!list_.empty()) last_id_ = list_.back()->first;
    return list_;
  }
  // How many times a listed node was not where it was, and the list was started afresh.
  size_t rebuilds() const { return rebuilds_; }

 private:
  std::vector<const Node*> list_;
  bool stay_ = false;
  Graph::global_poses_t::key_type last_id_ = 0;  // list_.back()'s
  size_t rebuilds_ = 0;
};

}  // namespace slam
}  // namespace radar_slam
