#include "radar_erd.h"

#include <Eigen/Dense>
#include <mrpt/config/CConfigFile.h>
#include <mrpt/system/string_utils.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "ini_values.h"

namespace radar_slam {
namespace slam {

using mrpt::poses::CPose2D;

CRadarERD::CRadarERD() { this->initializeLoggers("CRadarERD"); }

void CRadarERD::loadParams(const std::string& fname) {
  parent::loadParams(fname);
  mrpt::config::CConfigFile c(fname);
  const std::string s = "EdgeRegistrationDeciderParameters";
  Params& p = params;
  // Each key's range and unit; a value outside, or not a number, is refused
  // by name (ini_values.h).
  readCount(c, fname, s, "LC_min_nodeid_diff", 1, 1000000, &p.lc_min_nodeid_diff);
  readReal(c, fname, s, "lc_search_radius", 0, 1000, "m", &p.lc_search_radius, true);
  readCount(c, fname, s, "lc_max_candidates", 1, 100, &p.lc_max_candidates);
  readCount(c, fname, s, "lc_candidate_spacing", 0, 1000, &p.lc_candidate_spacing);
  readCount(c, fname, s, "lc_submap_halfwidth", 0, 100, &p.lc_submap_halfwidth);
  readReal(c, fname, s, "lc_submap_radius", 0, 100, "m", &p.lc_submap_radius);
  readCount(c, fname, s, "query_keyframes", 1, 100, &p.query_keyframes);
  p.match.load(c, fname, s, "match_");
  readCount(c, fname, s, "keyframe_scans", 0, 1000, &p.keyframe_scans);
  readReal(c, fname, s, "keyframe_time", 0, 10, "s", &p.keyframe_time);
  readReal(c, fname, s, "min_conditioning", 0, 1, "(ratio)", &p.min_conditioning);
  readReal(c, fname, s, "information_inflation", 0, 1000, "(factor)", &p.information_inflation, true);
  readReal(c, fname, s, "min_inlier_fraction", 0, 1, "(fraction)", &p.min_inlier_fraction);
  readReal(c, fname, s, "min_inlier_excess", 0, 1, "(fraction)", &p.min_inlier_excess);
  readReal(c, fname, s, "inlier_excess_shift", 0, 100, "m", &p.inlier_excess_shift, true);
  readCount(c, fname, s, "inlier_excess_points", 0, 1000000, &p.inlier_excess_points);
  readReal(c, fname, s, "gate_xy", 0, 1000, "m", &p.gate_xy);
  readDeg(c, fname, s, "gate_yaw_deg", 0, 180, &p.gate_yaw);
  readReal(c, fname, s, "consistency_xy", 0, 100, "m", &p.consistency_xy);
  readDeg(c, fname, s, "consistency_yaw_deg", 0, 180, &p.consistency_yaw);
  readCount(c, fname, s, "min_support", 1, 100, &p.min_support);
  readCount(c, fname, s, "carry_forward_nodes", 0, 1000000, &p.carry_forward_nodes);
  readSwitch(c, fname, s, "lc_second_look", &p.second_look);
  readReal(c, fname, s, "lc_sigma_xy", 0, 10, "m", &p.sigma_xy);
  readDeg(c, fname, s, "lc_sigma_yaw_deg", 0, 90, &p.sigma_yaw);
  readCount(c, fname, s, "max_edges_per_node", 1, 100, &p.max_edges_per_node);
  readCount(c, fname, s, "lc_match_threads", 1, 16, &p.lc_match_threads);
  readReal(c, fname, s, "gate_sigmas", 0, 1000, "(sigmas)", &p.gate_sigmas);
  readDeg(c, fname, s, "gate_yaw_max_deg", 0, 180, &p.gate_yaw_max);
  readVerbosity(c, fname, s, this);
}

void CRadarERD::printParams() const {
  std::cout << "CRadarERD: search radius " << params.lc_search_radius << " m, min support " << params.min_support
            << ", min inlier fraction " << params.min_inlier_fraction << "\n";
}

void CRadarERD::getEdgesStats(std::map<std::string, int>* out) const { *out = stats_; }

bool CRadarERD::updateState(mrpt::obs::CActionCollection::Ptr action, mrpt::obs::CSensoryFrame::Ptr observations,
                            mrpt::obs::CObservation::Ptr observation) {
  mrpt::obs::CObservation2DRangeScan::Ptr scan;
  if (observations) scan = observations->getObservationByClass<mrpt::obs::CObservation2DRangeScan>();
  if (!scan && observation) scan = std::dynamic_pointer_cast<mrpt::obs::CObservation2DRangeScan>(observation);
  const CPose2D inc = odometryIncrement(action);
  keyframes_.addScan(scan.get(), inc);
  path_ += inc.norm();
  if (scan && !seen_first_) {
    seen_first_ = true;
    keyframes_.close(m_graph->root, keyframeScans());  // the engine gives the root node the first scan
    path_at_[m_graph->root] = path_;
    return true;
  }
  m_just_inserted_lc = false;
  last_sources_.clear();
  const size_t count = m_graph->nodeCount();
  if (count <= last_node_count_) return true;
  const NodeId node = NodeId(count - 1);
  keyframes_.close(node, keyframeScans());
  path_at_[node] = path_;
  last_node_count_ = count;
  checkLoopClosures(node);
  return true;
}

void CRadarERD::checkLoopClosures(NodeId node) {
  const Params& p = params;
  if (node < NodeId(p.lc_min_nodeid_diff)) return;
  const CPose2D here = m_graph->nodes.at(node);

  // The nodes old enough to close a loop with `node` within `radius` of `at`
  // (graph poses), nearest first (ties: the lower id).
  using Near = std::vector<std::pair<double, NodeId>>;
  auto oldNodesNear = [&](const CPose2D& at, double radius) {
    Near out;
    for (const NodePoses::Node* n : poses_.of(*m_graph)) {
      if (n->first + NodeId(p.lc_min_nodeid_diff) > node) break;  // in id order: the rest are newer still
      const double d = n->second.distanceTo(at);
      if (d <= radius) out.push_back({d, n->first});
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  // Candidates: older nodes nearby at the graph's current poses, nearest first.
  const Near near = oldNodesNear(here, p.lc_search_radius);
  std::vector<NodeId> chosen;
  for (const auto& dn : near) {
    bool spaced = true;
    for (NodeId c : chosen)
      if (std::abs(long(c) - long(dn.second)) < p.lc_candidate_spacing) spaced = false;
    if (spaced) chosen.push_back(dn.second);
    if (int(chosen.size()) >= p.lc_max_candidates) break;
  }
  if (chosen.empty()) return;

  std::vector<NodeId> qids;
  for (int i = 0; i < p.query_keyframes && NodeId(i) <= node; ++i) qids.push_back(node - NodeId(i));
  std::vector<XY> query;
  keyframes_.submap(*m_graph, qids, node, &query);

  // One candidate submap matched from a prior; the gates hold the correction
  // of the graph (`graph_prior`), whatever the match started from. The
  // matches of one node are independent: they run on lc_match_threads
  // threads, each with its own submap, and are judged afterwards in the
  // candidates' order, so the result does not depend on the thread count.
  struct Job {
    NodeId j;
    CPose2D start;
    IcpFit fit;
    std::vector<NodeId> rids;  // the submap's nodes
    double chance = 0;         // the inlier fraction with the fit moved by +-inlier_excess_shift (mean of 4)
  };
  // A candidate's submap: the chain's keyframes j +- lc_submap_halfwidth, or
  // (lc_submap_radius > 0) the 2 * halfwidth + 1 old-enough nodes nearest to
  // j, from any lap: at the chain's start the id window holds no keyframes
  // behind the start, and matches onto it were measured biased along track.
  // Every candidate lies within lc_search_radius of `node`, so its spatial
  // submap within lc_search_radius + lc_submap_radius: one pass over the graph
  // per node, not one per candidate.
  const Near wide = p.lc_submap_radius > 0.0 ? oldNodesNear(here, p.lc_search_radius + p.lc_submap_radius) : Near();
  auto submapIds = [&](NodeId j) {
    std::vector<NodeId> rids;
    if (p.lc_submap_radius > 0.0) {
      const CPose2D at = m_graph->nodes.at(j);
      Near near_j;
      for (const auto& w : wide) {
        const double d = m_graph->nodes.at(w.second).distanceTo(at);
        if (d <= p.lc_submap_radius) near_j.push_back({d, w.second});
      }
      std::sort(near_j.begin(), near_j.end());
      near_j.resize(std::min(near_j.size(), size_t(2 * std::max(0, p.lc_submap_halfwidth) + 1)));
      for (const auto& dn : near_j) rids.push_back(dn.second);
      std::sort(rids.begin(), rids.end());
      return rids;
    }
    for (int w = -p.lc_submap_halfwidth; w <= p.lc_submap_halfwidth; ++w) {
      const long id = long(j) + w;
      if (id >= 0 && id + p.lc_min_nodeid_diff <= long(node)) rids.push_back(NodeId(id));
    }
    return rids;
  };
  std::vector<LineMap> refs(size_t(std::max(1, p.lc_match_threads)));
  auto match = [&](Job& job, LineMap& ref) {
    keyframes_.submap(*m_graph, job.rids, job.j, &ref);
    ref.index(float(p.match.min_dist));
    ref.estimateNormals(p.match.normal_neighbours, p.match.normal_radius);
    job.fit = matchPointToLine(ref, query, job.start, p.match);
    job.chance = p.min_inlier_excess > 0 ? chanceInlierFraction(ref, query, job.fit.pose, p.inlier_excess_shift, p.match.inlier_distance,
                                                                    p.inlier_excess_points > 0 ? size_t(p.inlier_excess_points) : query.size())
                                           : 0.0;
  };
  auto matchAll = [&](std::vector<Job>& jobs) {
    const size_t threads = std::min(refs.size(), jobs.size());
    // CPose2D caches its cos/sin in mutable members: brought up to date here,
    // so that the threads, which compose the same node poses, only read them.
    for (Job& job : jobs) {
      job.rids = submapIds(job.j);
      (void)m_graph->nodes.at(job.j).phi_cos();
      for (NodeId id : job.rids) (void)m_graph->nodes.at(id).phi_cos();
    }
    if (threads <= 1) {
      for (Job& job : jobs) match(job, refs[0]);
      return;
    }
    // Each thread takes the next job not taken yet (the matches differ in
    // size: a fixed share each left one thread waiting for the other).
    std::vector<std::exception_ptr> errors(threads);
    std::atomic<size_t> next{0};
    auto run = [&](size_t t) {
      try {
        for (size_t k = next++; k < jobs.size(); k = next++) match(jobs[k], refs[t]);
      } catch (...) {
        errors[t] = std::current_exception();
        next = jobs.size();  // the others stop after their current job
      }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (auto& th : pool) th.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  };
  std::vector<Candidate> cands;
  auto judge = [&](const Job& job, const char* how) {
    const NodeId j = job.j;
    const IcpFit& fit = job.fit;
    const CPose2D graph_prior = here - m_graph->nodes.at(j);
    candidates_["LC_candidates"]++;
    log_.tried();
    const CPose2D corr = fit.pose - graph_prior;
    // the yaw gate: fixed, or gate_sigmas x the heading drift the odometry
    // noise in use allows over the chain between the two nodes
    double gate_yaw = p.gate_yaw;
    if (noise_ && p.gate_sigmas > 0 && path_at_.count(j) && path_at_.count(node)) {
      const double chain = std::max(0.0, path_at_[node] - path_at_[j]);
      gate_yaw = std::min(std::max(p.gate_yaw, p.gate_yaw_max), std::max(p.gate_yaw, p.gate_sigmas * noise_->yawPerSqrtM() * std::sqrt(chain)));
    }
    const char* gate = nullptr;
    const double excess = fit.inlier_fraction - job.chance;
    if (fit.inlier_fraction < p.min_inlier_fraction) gate = "inlier_fraction";
    else if (excess < p.min_inlier_excess) gate = "inlier_excess";
    else if (fit.conditioning < p.min_conditioning) gate = "conditioning";
    else if (corr.norm() > p.gate_xy) gate = "gate_xy";
    else if (std::fabs(mrpt::math::wrapToPi(corr.phi())) > gate_yaw) gate = "gate_yaw";
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << "CRadarERD node " << node << " <- " << j << how << ": inliers "
         << fit.inlier_fraction << " (min " << p.min_inlier_fraction << "), excess over chance " << excess << " (min "
         << p.min_inlier_excess << "), conditioning " << fit.conditioning
         << " (min " << p.min_conditioning << "), correction " << corr.norm() << " m (gate " << p.gate_xy << ") "
         << std::setprecision(2) << mrpt::RAD2DEG(mrpt::math::wrapToPi(corr.phi())) << " deg (gate "
         << mrpt::RAD2DEG(gate_yaw) << ")";
    if (gate) {
      candidates_["LC_rejected"]++;
      log_.rejected(gate, line.str());
      return;
    }
    cands.push_back({j, fit, m_graph->nodes.at(j) + fit.pose, line.str()});
  };
  {
    std::vector<Job> jobs;
    for (NodeId j : chosen) jobs.push_back({j, here - m_graph->nodes.at(j), IcpFit{}, {}});
    matchAll(jobs);
    for (const Job& job : jobs) judge(job, "");
  }
  if (cands.empty()) return;

  auto agree = [&](const CPose2D& a, const CPose2D& b) {
    return a.distanceTo(b) <= p.consistency_xy && std::fabs(mrpt::math::wrapToPi(a.phi() - b.phi())) <= p.consistency_yaw;
  };
  // Carried forward: the last accepted closure's implied pose, moved along the chain.
  bool have_prev = last_lc_node_ != mrpt::graphs::INVALID_NODEID && node > last_lc_node_ &&
                   node - last_lc_node_ <= NodeId(p.carry_forward_nodes);
  CPose2D prev_pred;
  if (have_prev) prev_pred = last_lc_implied_ + (here - m_graph->nodes.at(last_lc_node_));

  size_t best = 0;
  int best_support = -1;
  auto rank = [&] {
    best = 0;
    best_support = -1;
    for (size_t a = 0; a < cands.size(); ++a) {
      int support = 1 + ((have_prev && agree(cands[a].implied, prev_pred)) ? 1 : 0);
      for (size_t b = 0; b < cands.size(); ++b)
        if (b != a && std::abs(long(cands[a].from) - long(cands[b].from)) >= p.lc_candidate_spacing &&
            agree(cands[a].implied, cands[b].implied))
          ++support;
      if (support > best_support || (support == best_support && cands[a].fit.inlier_fraction > cands[best].fit.inlier_fraction)) {
        best_support = support;
        best = a;
      }
    }
  };
  rank();
  // Second look: when the drift is large (the first return to the start of a
  // single lap), the other submaps, matched from the graph's pose, fall into
  // another minimum. Each chosen submap that did not agree with the leading
  // hypothesis is matched once more from the pose that hypothesis implies; it
  // supports it only if it then passes every gate and agrees.
  if (best_support < p.min_support && p.second_look) {
    const Candidate lead = cands[best];
    std::vector<Job> jobs;
    for (NodeId j : chosen) {
      bool agrees = false;
      for (const Candidate& c : cands) agrees = agrees || (c.from == j && agree(c.implied, lead.implied));
      if (agrees || j == lead.from) continue;
      jobs.push_back({j, lead.implied - m_graph->nodes.at(j), IcpFit{}, {}});
    }
    matchAll(jobs);
    for (const Job& job : jobs) judge(job, " (second look)");
    rank();
  }
  if (best_support < p.min_support) {
    candidates_["LC_rejected"] += int(cands.size());
    for (const Candidate& c : cands)
      log_.rejected("support", c.line + ", support " + std::to_string(best_support) + " (min " +
                                   std::to_string(p.min_support) + ")");
    return;
  }
  int added = 0;
  for (const Candidate& c : cands) {
    if (added >= p.max_edges_per_node) {
      candidates_["LC_rejected"]++;
      log_.rejected("max_edges_per_node", c.line);
      continue;
    }
    if (!agree(c.implied, cands[best].implied)) {
      candidates_["LC_rejected"]++;
      log_.rejected("consistency", c.line + ", disagrees with the best-supported candidate");
      continue;
    }
    log_.accepted(c.line + ", support " + std::to_string(best_support));
    const auto edge = edgeFromInformation(c.fit.pose, c.fit.information, p.information_inflation, p.sigma_xy, p.sigma_yaw);
    registerNewEdge(c.from, node, edge);
    m_graph->insertEdge(c.from, node, edge);
    last_sources_.push_back(c.from);
    stats_["ICP2D"]++;
    stats_["LC"]++;
    ++added;
  }
  m_just_inserted_lc = added > 0;
  last_lc_node_ = node;
  last_lc_implied_ = cands[best].implied;
}

}  // namespace slam
}  // namespace radar_slam
