// CRadarERD: our loop-closure (edge registration) decider, written against
// MRPT's CEdgeRegistrationDecider interface. For each new node it matches the
// last query_keyframes keyframes against submaps around older nodes within
// lc_search_radius, seeded with the graph's current relative pose. A match is
// a candidate only when its fit is good (inlier fraction) and its correction
// of the graph stays inside a prior gate; candidates are then accepted only
// when they agree with each other (the pose of the new node they imply, from
// at least lc_min_support separate submaps), or with the previous accepted
// closure carried forward along the odometry chain. The stock CICPCriteriaERD
// accepts any ICP match on goodness alone.
#pragma once

#include <cmath>
#include <mrpt/graphslam/interfaces/CEdgeRegistrationDecider.h>

#include "decisions.h"
#include "keyframes.h"
#include "node_poses.h"

namespace radar_slam {
namespace slam {

class CRadarERD : public mrpt::graphslam::deciders::CEdgeRegistrationDecider<Graph2D> {
 public:
  CRadarERD();
  bool updateState(mrpt::obs::CActionCollection::Ptr action, mrpt::obs::CSensoryFrame::Ptr observations,
                   mrpt::obs::CObservation::Ptr observation) override;
  void loadParams(const std::string& source_fname) override;
  void printParams() const override;
  // ICP2D and LC, the names CGraphSlamEngine's edge counter knows
  void getEdgesStats(std::map<std::string, int>* edge_types_to_num) const override;
  // and how many candidates were matched and rejected
  const std::map<std::string, int>& candidateStats() const { return candidates_; }
  // per candidate: tried, accepted, rejected by which gate (and the lines of the debug log)
  const DecisionLog& decisions() const { return log_; }
  DecisionLog& decisions() { return log_; }

  struct Params {
    int lc_min_nodeid_diff = 25;
    double lc_search_radius = 6.0;      // m
    int lc_max_candidates = 6;
    int lc_candidate_spacing = 3;       // node ids between chosen candidates
    int lc_submap_halfwidth = 3;        // keyframes on each side of a candidate
    // > 0: a candidate's submap is instead the 2 * lc_submap_halfwidth + 1 nodes
    // nearest to it (graph poses, within this radius, m, old enough), from any lap
    double lc_submap_radius = 0.0;
    int query_keyframes = 3;
    int keyframe_scans = 3;             // scans per keyframe (0: all since the last node) ...
    double keyframe_time = 0.0;         // s: ... or, when > 0, the scans measured less than this before the node's
    MatchOptions match{/*max_dist=*/1.5};  // keys match_* of the section
    double min_inlier_fraction = 0.5;
    // Structure, not clutter: the inliers must exceed by this fraction of the
    // query those found with the fit moved by +-inlier_excess_shift along x
    // and along y (the mean of the four), which is what clutter gives by
    // chance (0: off).
    double min_inlier_excess = 0.15;
    double inlier_excess_shift = 1.2;   // m
    int inlier_excess_points = 128;     // query points the chance is taken over, about (0: all)
    double gate_xy = 2.5;               // m: largest correction of the graph accepted
    double gate_yaw = 10.0 * M_PI / 180.0;      // rad (gate_yaw_deg)
    double consistency_xy = 0.3;        // m between implied poses
    double consistency_yaw = 3.0 * M_PI / 180.0;  // rad (consistency_yaw_deg)
    int min_support = 2;
    int carry_forward_nodes = 3;        // a closure this recent supports the next ones
    bool second_look = true;            // short of support: match the other submaps again from the leading hypothesis
    double min_conditioning = 0.05;     // reject matches that leave a direction unconstrained
    double information_inflation = 2.0;
    double sigma_xy = 0.02, sigma_yaw = 0.2 * M_PI / 180.0;  // m, rad (lc_sigma_yaw_deg): floor of a closure's uncertainty
    int max_edges_per_node = 3;
    int lc_match_threads = 1;           // threads matching one node's candidates (1: the caller's only)
    // The yaw gate also opens to gate_sigmas standard deviations of the
    // heading drift the odometry noise in use (CRadarNRD's) allows over the
    // chain between the two nodes, up to gate_yaw_max (0: the fixed gate).
    double gate_sigmas = 4.0;
    double gate_yaw_max = 45.0 * M_PI / 180.0;  // rad (gate_yaw_max_deg)
  } params;

  // The older nodes of the loop closures inserted for the newest node by the
  // last updateState() (each an edge from -> newest), in insertion order.
  const std::vector<NodeId>& lastClosureSources() const { return last_sources_; }

  // The odometry noise in use (CRadarNRD's estimate), for the yaw gate.
  void setOdometryNoise(const OdometryNoiseEstimator* n) { noise_ = n; }
  // The list of the graph's nodes its walks over them all read (node_poses.h).
  NodePoses& nodePoses() { return poses_; }

 private:
  struct Candidate {
    NodeId from;
    IcpFit fit;
    mrpt::poses::CPose2D implied;  // the new node's pose implied by the match
    std::string line;              // for the debug log
  };
  void checkLoopClosures(NodeId node);
  size_t keyframeScans() const {
    return params.keyframe_time > 0.0 ? keyframes_.scansWithin(params.keyframe_time) : size_t(std::max(0, params.keyframe_scans));
  }

  Keyframes keyframes_;
  NodePoses poses_;  // the graph's nodes, for the walk over them all
  size_t last_node_count_ = 0;
  bool seen_first_ = false;
  std::map<std::string, int> stats_{{"ICP2D", 0}, {"LC", 0}};
  std::map<std::string, int> candidates_{{"LC_candidates", 0}, {"LC_rejected", 0}};
  DecisionLog log_;
  const OdometryNoiseEstimator* noise_ = nullptr;
  double path_ = 0.0;                  // m of odometry so far
  std::map<NodeId, double> path_at_;   // ... at each node
  NodeId last_lc_node_ = mrpt::graphs::INVALID_NODEID;
  std::vector<NodeId> last_sources_;
  mrpt::poses::CPose2D last_lc_implied_;
};

}  // namespace slam
}  // namespace radar_slam
