#include "radar_nrd.h"

#include <Eigen/Dense>
#include <mrpt/config/CConfigFile.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <iostream>

#include "ini_values.h"

namespace radar_slam {
namespace slam {

using mrpt::poses::CPose2D;

CRadarNRD::CRadarNRD() { this->initializeLoggers("CRadarNRD"); }

void CRadarNRD::loadParams(const std::string& fname) {
  parent_t::loadParams(fname);
  mrpt::config::CConfigFile c(fname);
  const std::string s = "NodeRegistrationDeciderParameters";
  Params& p = params;
  // Each key's range and unit; a value outside, or not a number, is refused
  // by name (ini_values.h).
  readReal(c, fname, s, "registration_max_distance", 0, 100, "m", &p.registration_max_distance, true);
  readDeg(c, fname, s, "registration_max_angle", 0, 180, &p.registration_max_angle, true);
  readCount(c, fname, s, "submap_keyframes", 1, 1000, &p.submap_keyframes);
  readCount(c, fname, s, "query_scans", 1, 1000, &p.query_scans);
  p.match.load(c, fname, s, "match_");
  readCount(c, fname, s, "keyframe_scans", 0, 1000, &p.keyframe_scans);
  readReal(c, fname, s, "inlier_distance", 0, 10, "m", &p.inlier_distance, true);
  readReal(c, fname, s, "min_inlier_fraction", 0, 1, "(fraction)", &p.min_inlier_fraction);
  readReal(c, fname, s, "gate_xy_abs", 0, 100, "m", &p.gate_xy_abs);
  readReal(c, fname, s, "gate_xy_per_m", 0, 10, "m/m", &p.gate_xy_per_m);
  readDeg(c, fname, s, "gate_yaw_abs_deg", 0, 180, &p.gate_yaw_abs);
  readDeg(c, fname, s, "gate_yaw_per_m_deg", 0, 180, &p.gate_yaw_per_m);
  readReal(c, fname, s, "information_inflation", 0, 1000, "(factor)", &p.information_inflation, true);
  readReal(c, fname, s, "floor_sigma_xy", 0, 10, "m", &p.floor_xy);
  readDeg(c, fname, s, "floor_sigma_yaw_deg", 0, 90, &p.floor_yaw);
  p.odometry.load(c, fname, s);
  readReal(c, fname, s, "gate_sigmas", 0, 1000, "(sigmas)", &p.gate_sigmas);
  readSwitch(c, fname, s, "odom_noise_estimate", &p.noise.enabled);
  readCount(c, fname, s, "odom_noise_window", 1, 100000, &p.noise.window);
  readCount(c, fname, s, "odom_noise_min_samples", 1, 100000, &p.noise.min_samples);
  readReal(c, fname, s, "odom_noise_min_ratio", 0, 1000, "(x prior)", &p.noise.min_ratio);
  readSwitch(c, fname, s, "odom_use_message_covariance", &p.use_message_covariance);
  readSwitch(c, fname, s, "odom_scale_estimate", &p.scale_estimate);
  readCount(c, fname, s, "odom_scale_min_samples", 1, 100000, &p.scale_min_samples);
  readReal(c, fname, s, "odom_scale_max", 0, 0.49, "(fraction)", &p.scale_max);
  p.noise.yaw_prior = p.odometry.yaw_per_sqrt_m;
  readDeg(c, fname, s, "odom_sigma_yaw_max_deg_per_sqrt_m", 0, 90, &p.noise.yaw_max);
  p.noise.xy_prior = p.odometry.xy_rel;
  readReal(c, fname, s, "odom_sigma_xy_per_m_max", 0, 10, "m/m", &p.noise.xy_max);
  noise_.setOptions(p.noise);
  readVerbosity(c, fname, s, this);
}

void CRadarNRD::printParams() const {
  std::cout << "CRadarNRD: registration " << params.registration_max_distance << " m / "
            << params.registration_max_angle * 180 / M_PI << " deg, submap " << params.submap_keyframes
            << " keyframes, min inlier fraction " << params.min_inlier_fraction << "\n";
}

bool CRadarNRD::updateState(mrpt::obs::CActionCollection::Ptr action, mrpt::obs::CSensoryFrame::Ptr observations,
                            mrpt::obs::CObservation::Ptr observation) {
  mrpt::obs::CObservation2DRangeScan::Ptr scan;
  if (observations) scan = observations->getObservationByClass<mrpt::obs::CObservation2DRangeScan>();
  if (!scan && observation) scan = std::dynamic_pointer_cast<mrpt::obs::CObservation2DRangeScan>(observation);
  const CPose2D inc = odometryIncrement(action);
  dist_since_ += inc.norm();
  keyframes_.addScan(scan.get(), inc);
  m_since_prev_node_PDF.mean = keyframes_.sinceLast();  // the estimate between nodes: odometry
  if (!scan) return false;
  if (!seen_first_) {  // the root node's scan: the map frame is base_link at the first scan
    seen_first_ = true;
    msg_var_since_ = 0.0;
    keyframes_.close(m_graph->root, size_t(std::max(0, params.keyframe_scans)));
    dist_since_ = 0.0;
    return false;
  }
  const CPose2D& since = keyframes_.sinceLast();
  if (since.norm() <= params.registration_max_distance &&
      std::fabs(mrpt::math::wrapToPi(since.phi())) <= params.registration_max_angle)
    return false;
  return registerNode(scan.get());
}

double CRadarNRD::odometryScaleError() const {
  if (!params.scale_estimate || scale_n_ < size_t(params.scale_min_samples) || !(scale_w_ > 0.0)) return 0.0;
  // The matches say the true length is (1 + b) x the odometry's: the
  // odometry's error is 1 / (1 + b) - 1.
  const double b = std::max(-params.scale_max, std::min(params.scale_max, scale_wb_ / scale_w_));
  return 1.0 / (1.0 + b) - 1.0;
}

bool CRadarNRD::registerNode(const mrpt::obs::CObservation2DRangeScan*) {
  const CPose2D odo_raw = keyframes_.sinceLast();
  // The increment corrected by the distance scale estimated so far.
  const double scale_k = 1.0 / (1.0 + odometryScaleError());
  const CPose2D odo(odo_raw.x() * scale_k, odo_raw.y() * scale_k, odo_raw.phi());
  const double dist = dist_since_;
  const bool first = m_prev_registered_nodeID == mrpt::graphs::INVALID_NODEID;
  if (first) {
    m_graph->nodes[m_graph->root] = CPose2D();
    m_prev_registered_nodeID = m_graph->root;
  }
  const NodeId prev = m_prev_registered_nodeID;
  const NodeId next = m_graph->nodeCount();

  // Submap: the last keyframes in the previous node's frame.
  std::vector<NodeId> ids;
  for (int i = 0; i < params.submap_keyframes && NodeId(i) <= prev; ++i) ids.push_back(prev - NodeId(i));
  LineMap ref;
  std::vector<XY> query;
  keyframes_.submap(*m_graph, ids, prev, &ref);
  ref.index(float(params.match.min_dist));
  ref.estimateNormals(params.match.normal_neighbours, params.match.normal_radius);
  // The latest query_scans scans, in the new node's frame; for the noise
  // estimate only those since the previous node: older ones are in the submap
  // already, at the odometry's relative pose, and pull the match onto the
  // odometry (sparse logs: a scan or two per node).
  const size_t nq = size_t(std::max(1, params.query_scans));
  const size_t nq_own = std::max<size_t>(1, std::min(nq, keyframes_.scansSinceLast()));
  keyframes_.recentScans(nq, &query);
  std::vector<XY> query_own;
  if (nq_own < nq && params.noise.enabled) keyframes_.recentScans(nq_own, &query_own);
  keyframes_.close(next, size_t(std::max(0, params.keyframe_scans)));  // the new keyframe, in the new node's (odometry-predicted) frame
  // The next registration's submap starts submap_keyframes - 1 before `next`:
  // older clouds are never used again (without this they piled up for the
  // whole drive).
  const NodeId keep = NodeId(std::max(1, params.submap_keyframes) - 1);
  keyframes_.forgetBefore(next > keep ? next - keep : 0);

  OdometryNoise model = params.odometry;  // the prior, with the noise estimated so far
  model.yaw_per_sqrt_m = noise_.yawPerSqrtM();
  model.xy_rel = noise_.xyPerM();
  constraint_t odo_edge = model.edge(odo, dist);
  // the odometry's own covariance, when its messages carry one, as a floor
  if (params.use_message_covariance && msg_var_seen_ && msg_var_since_ > 0.0 &&
      1.0 / msg_var_since_ < odo_edge.cov_inv(2, 2)) {
    odo_edge.cov_inv(2, 2) = 1.0 / msg_var_since_;
    ++msg_cov_used_;
  }
  msg_var_since_ = 0.0;
  PosePrior prior{odo, odo_edge.cov_inv};
  const IcpFit fit = matchPointToLine(ref, query, odo, params.match, &prior);
  const CPose2D corr = fit.pose - odo;
  // Gates: the fixed ones, or gate_sigmas standard deviations of the odometry increment.
  const double sd_xy = std::sqrt(1.0 / odo_edge.cov_inv(0, 0)), sd_yaw = std::sqrt(1.0 / odo_edge.cov_inv(2, 2));
  const double gate_xy = std::max(params.gate_xy_abs + params.gate_xy_per_m * dist, params.gate_sigmas * sd_xy);
  const double gate_yaw = std::max(params.gate_yaw_abs + params.gate_yaw_per_m * dist, params.gate_sigmas * sd_yaw);
  const char* gate = nullptr;
  if (fit.inlier_fraction < params.min_inlier_fraction) gate = "inlier_fraction";
  else if (corr.norm() > gate_xy) gate = "gate_xy";
  else if (std::fabs(mrpt::math::wrapToPi(corr.phi())) > gate_yaw) gate = "gate_yaw";
  const bool ok = gate == nullptr;
  log_.tried();
  std::ostringstream line;
  line << std::fixed << std::setprecision(3) << "CRadarNRD node " << next << ": inliers " << fit.inlier_fraction
       << " (min " << params.min_inlier_fraction << "), correction " << corr.norm() << " m (gate " << gate_xy << ") "
       << std::setprecision(2) << mrpt::RAD2DEG(mrpt::math::wrapToPi(corr.phi())) << " deg (gate " << mrpt::RAD2DEG(gate_yaw)
       << ") over " << dist << " m";
  if (!ok) log_.rejected(gate, line.str() + ", odometry used");
  constraint_t edge = odo_edge;
  if (ok) {
    mrpt::math::CMatrixDouble33 info;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) info(r, q) = fit.information(r, q) / params.information_inflation + odo_edge.cov_inv(r, q);
    edge = edgeFromInformation(fit.pose, info, 1.0, params.floor_xy, params.floor_yaw);
    Eigen::Matrix3d H, P;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) {
        H(r, q) = fit.information(r, q);
        P(r, q) = odo_edge.cov_inv(r, q);
      }
    const double yaw_before = noise_.yawPerSqrtM(), xy_before = noise_.xyPerM();
    Eigen::Vector3d nu;
    IcpFit own;
    const IcpFit* est = &fit;
    if (!query_own.empty()) {
      own = matchPointToLine(ref, query_own, odo, params.match, &prior);
      est = &own;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) H(r, q) = own.information(r, q);
    }
    if (est->inlier_fraction >= params.min_inlier_fraction &&
        noise_.add(H, P, Eigen::Vector3d(est->pose.x() - odo.x(), est->pose.y() - odo.y(), mrpt::math::wrapToPi(est->pose.phi() - odo.phi())),
                   dist, params.information_inflation, &nu)) {
      line << ", prior-free " << std::setprecision(3) << std::hypot(nu(0), nu(1)) << " m " << std::setprecision(2)
           << mrpt::RAD2DEG(nu(2)) << " deg (" << (est == &own ? "own scans" : "query") << ")";
      // Along track: the prior-free match's length against the raw odometry's,
      // weighted by the match's along-track information.
      const double len = odo_raw.norm();
      if (params.scale_estimate && len >= 0.5) {
        const Eigen::Vector2d u(odo_raw.x() / len, odo_raw.y() / len);
        const Eigen::Vector2d m(odo.x() + nu(0), odo.y() + nu(1));  // the prior-free match's translation
        const Eigen::Matrix2d Hxy = H.topLeftCorner<2, 2>() / params.information_inflation;
        const double info_along = u.dot(Hxy * u);
        if (info_along > 0.0 && std::isfinite(info_along)) {
          const double b = m.dot(u) / len - 1.0, w = info_along * len * len;
          if (std::fabs(b) < 0.2) {  // a match 20 % off the odometry's length is no scale sample
            scale_w_ += w;
            scale_wb_ += w * b;
            ++scale_n_;
          }
        }
      }
    }
    log_.accepted(line.str());
    if (std::fabs(noise_.yawPerSqrtM() - yaw_before) > 0.1 * yaw_before || std::fabs(noise_.xyPerM() - xy_before) > 0.1 * xy_before) {
      std::ostringstream n;
      n << std::fixed << std::setprecision(3) << "CRadarNRD node " << next << ": odometry noise in use now "
        << mrpt::RAD2DEG(noise_.yawPerSqrtM()) << " deg/sqrt(m) yaw, " << 100 * noise_.xyPerM() << " % xy per m ("
        << noise_.samples() << " matches)";
      log_.note(n.str());
    }
  }
  (ok ? used_icp_ : used_odom_)++;
  m_since_prev_node_PDF = edge;
  registerNewNodeAtEnd(edge);
  resetPDF(&m_since_prev_node_PDF);
  m_since_prev_node_PDF.mean = CPose2D();
  dist_since_ = 0.0;
  (void)first;
  return true;
}

}  // namespace slam
}  // namespace radar_slam
