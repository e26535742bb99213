#include "keyframes.h"

#include <mrpt/obs/CActionRobotMovement2D.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

#include "ini_values.h"

namespace radar_slam {
namespace slam {

using mrpt::poses::CPose2D;

void Keyframes::addScan(const mrpt::obs::CObservation2DRangeScan* scan, const CPose2D& inc) {
  since_ = since_ + inc;
  if (!scan) return;
  const size_t n = scan->getScanSize();
  if (n < 2) return;
  ++scans_since_;
  const CPose2D sensor(scan->sensorPose);
  Recent rec;
  rec.since = since_;
  rec.t = mrpt::Clock::toDouble(scan->timestamp);
  const double cs = std::cos(sensor.phi()), ss = std::sin(sensor.phi());
  for (size_t k = 0; k < n; ++k) {
    if (!scan->getScanRangeValidity(k)) continue;
    const double a = -0.5 * scan->aperture + scan->aperture * double(k) / double(n - 1);
    const double r = scan->getScanRange(k);
    const double x = r * std::cos(a), y = r * std::sin(a);
    rec.points.push_back({float(sensor.x() + cs * x - ss * y), float(sensor.y() + ss * x + cs * y)});
  }
  const double c = std::cos(since_.phi()), s = std::sin(since_.phi());
  for (const XY& p : rec.points) pending_.push_back({float(since_.x() + c * p.x - s * p.y), float(since_.y() + s * p.x + c * p.y)});
  recent_.push_back(std::move(rec));
  if (recent_.size() > kRecent) recent_.erase(recent_.begin());
}

size_t Keyframes::scansWithin(double seconds) const {
  size_t n = 0;
  for (size_t i = recent_.size(); i-- > 0;)
    if (n == 0 || recent_.back().t - recent_[i].t < seconds) ++n;
    else break;
  return n;
}

void Keyframes::recentScans(size_t scans, std::vector<XY>* out) const {
  out->clear();
  if (recent_.empty()) return;
  const CPose2D now = recent_.back().since;
  for (size_t i = recent_.size() > scans ? recent_.size() - scans : 0; i < recent_.size(); ++i) {
    const CPose2D rel = recent_[i].since - now;
    const double c = std::cos(rel.phi()), s = std::sin(rel.phi());
    for (const XY& p : recent_[i].points) out->push_back({float(rel.x() + c * p.x - s * p.y), float(rel.y() + s * p.x + c * p.y)});
  }
}

void Keyframes::close(NodeId id, size_t scans) {
  std::vector<XY>& out = clouds_[id];
  out.clear();
  if (scans > 0) {
    recentScans(scans, &out);
  } else {
    const CPose2D inv = CPose2D() - since_;
    const double c = std::cos(inv.phi()), s = std::sin(inv.phi());
    out.reserve(pending_.size());
    for (const XY& p : pending_) out.push_back({float(inv.x() + c * p.x - s * p.y), float(inv.y() + s * p.x + c * p.y)});
  }
  pending_.clear();
  for (Recent& r : recent_) r.since = r.since - since_;  // now relative to the new keyframe
  since_ = CPose2D();
  scans_since_ = 0;
}

void Keyframes::forgetBefore(NodeId id) { clouds_.erase(clouds_.begin(), clouds_.lower_bound(id)); }

namespace {

// Calls f(cloud, rel) for each cloud of `ids` present, rel = its node's pose
// in node `frame`'s.
template <class Clouds, class F>
void eachPlaced(const Graph2D& g, Clouds& clouds, const std::vector<NodeId>& ids, NodeId frame, F&& f) {
  const CPose2D base = g.nodes.at(frame);
  for (NodeId id : ids) {
    auto it = clouds.find(id);
    auto nt = g.nodes.find(id);
    if (it == clouds.end() || nt == g.nodes.end()) continue;
    f(it->second, nt->second - base);
  }
}

}  // namespace

void Keyframes::submap(const Graph2D& g, const std::vector<NodeId>& ids, NodeId frame, std::vector<XY>* out) const {
  out->clear();
  eachPlaced(g, clouds_, ids, frame, [&](const std::vector<XY>& cl, const CPose2D& rel) {
    const double c = std::cos(rel.phi()), s = std::sin(rel.phi());
    for (const XY& p : cl) out->push_back({float(rel.x() + c * p.x - s * p.y), float(rel.y() + s * p.x + c * p.y)});
  });
}

void Keyframes::submap(const Graph2D& g, const std::vector<NodeId>& ids, NodeId frame, LineMap* out) const {
  out->clear();
  eachPlaced(g, clouds_, ids, frame, [&](const std::vector<XY>& cl, const CPose2D& rel) {
    const double c = std::cos(rel.phi()), s = std::sin(rel.phi());
    for (const XY& p : cl) out->add(float(rel.x() + c * p.x - s * p.y), float(rel.y() + s * p.x + c * p.y));
  });
}

void MatchOptions::load(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s,
                        const std::string& pre) {
  readReal(c, fname, s, pre + "max_dist", 0, 100, "m", &max_dist, true);
  readReal(c, fname, s, pre + "min_dist", 0, 100, "m", &min_dist, true);
  if (min_dist > max_dist)
    THROW_EXCEPTION(mrpt::format("%s [%s]: %smin_dist (%g m) must not exceed %smax_dist (%g m)", fname.c_str(),
                                 s.c_str(), pre.c_str(), min_dist, pre.c_str(), max_dist));
  readCount(c, fname, s, pre + "iterations", 1, 1000, &iterations);
  readReal(c, fname, s, pre + "huber", 0, 100, "m", &huber, true);
  readReal(c, fname, s, pre + "sigma", 0, 10, "m", &sigma, true);
  readCount(c, fname, s, pre + "normal_neighbours", 3, 100, &normal_neighbours);
  readReal(c, fname, s, pre + "normal_radius", 0, 100, "m", &normal_radius, true);
  readReal(c, fname, s, "inlier_distance", 0, 10, "m", &inlier_distance, true);
}

namespace {
// The residual an inlier is judged by: the distance from (wx, wy) to the line
// through reference point j, or to the point itself where it lies on no line
// (dd: the squared distance to it). One definition for the match's own count
// and for inlierFractionAt.
inline double inlierResidual(const LineMap& ref, size_t j, double wx, double wy, float dd) {
  const XY& op = ref.point(j);
  return ref.hasNormal(j) ? ref.normal(j).x * (wx - op.x) + ref.normal(j).y * (wy - op.y) : std::sqrt(double(dd));
}
}  // namespace

IcpFit matchPointToLine(const LineMap& ref, const std::vector<XY>& query, const CPose2D& guess, const MatchOptions& o,
                        const PosePrior* prior) {
  IcpFit fit;
  fit.pose = guess;
  fit.query_points = query.size();
  fit.information.setZero();
  const size_t nr = ref.size(), nq = query.size();
  if (nr < 5 || nq < 5) return fit;

  // The nearest reference point of each query point, kept between
  // iterations: where it was searched from, what was found (-1: nothing
  // within the radius) and how much farther every other reference point was.
  // While the query point has moved less than that margin, the nearest
  // cannot have changed and is not searched again (as the iterations
  // converge most points move by millimetres). Exact: the same
  // correspondences as a search every time.
  struct Nearest {
    float sx = 0, sy = 0, margin = -1;  // margin < 0: none yet
    long j = -1;
  };
  std::vector<Nearest> memo(nq);
  // max_d = sqrt(max_d2), taken once per iteration by the caller.
  auto nearest = [&](size_t i, float wx, float wy, float max_d2, float max_d, float* dd) -> long {
    Nearest& m = memo[i];
    if (m.margin >= 0) {
      const float mx = wx - m.sx, my = wy - m.sy;
      const float moved = std::sqrt(mx * mx + my * my) + 1e-4f;  // + float rounding, generously
      const float room = m.margin - moved;
      if (m.j >= 0) {
        const XY& p = ref.point(size_t(m.j));
        const float dx = wx - p.x, dy = wy - p.y;
        const float d = dx * dx + dy * dy;
        if (room > 0 && d < room * room) {  // still the nearest (sqrt(d) + moved < margin)
          if (d > max_d2) return -1;
          *dd = d;
          return m.j;
        }
      } else if (room > max_d) {
        return -1;  // still nothing within the radius
      }
    }
    float margin = 0;
    const long j = ref.nearest(wx, wy, max_d2, dd, &margin);
    m = {wx, wy, margin, j};
    return j;
  };

  double x = guess.x(), y = guess.y(), a = guess.phi();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  const double inv_s2 = 1.0 / (o.sigma * o.sigma);
  for (int it = 0; it < o.iterations; ++it) {
    const double frac = o.iterations > 1 ? double(it) / double(o.iterations - 1) : 1.0;
    const double maxd = std::max(o.min_dist, o.max_dist * std::pow(o.min_dist / o.max_dist, std::min(1.0, 2.0 * frac)));
    const float maxd2 = float(maxd * maxd), maxd_f = std::sqrt(maxd2);
    const double c = std::cos(a), s = std::sin(a);
    // H and g summed in scalars, entry by entry as Eigen's H += w·J·Jᵀ would
    // (the same products in the same order, so the same bits): through
    // Eigen's temporaries every sum went through the stack, and the stores
    // stalled the loads after them (a third of this function's time).
    double h[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, gs[3] = {0, 0, 0};
    for (size_t i = 0; i < nq; ++i) {
      const float qx = query[i].x, qy = query[i].y;
      const double wx = x + c * qx - s * qy, wy = y + s * qx + c * qy;
      float dd;
      const long j = nearest(i, float(wx), float(wy), maxd2, maxd_f, &dd);
      if (j < 0 || !ref.hasNormal(size_t(j))) continue;
      const XY& op = ref.point(size_t(j));
      const float nxj = ref.normal(size_t(j)).x, nyj = ref.normal(size_t(j)).y;
      const double r = nxj * (wx - op.x) + nyj * (wy - op.y);
      const double w = std::fabs(r) <= o.huber ? 1.0 : o.huber / std::fabs(r);
      const double J[3] = {double(nxj), double(nyj), nxj * (-s * qx - c * qy) + nyj * (c * qx - s * qy)};
      const double ws = w * inv_s2;
      for (int p = 0; p < 3; ++p) {
        const double wj = ws * J[p];
        h[p][0] += wj * J[0], h[p][1] += wj * J[1], h[p][2] += wj * J[2];
        gs[p] += wj * r;
      }
    }
    Eigen::Vector3d g;
    for (int p = 0; p < 3; ++p) {
      g(p) = gs[p];
      for (int q = 0; q < 3; ++q) H(p, q) = h[p][q];
    }
    Eigen::Matrix3d Ht = H;
    Eigen::Vector3d gt = g;
    if (prior) {
      Eigen::Matrix3d P;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) P(r, q) = prior->information(r, q);
      const Eigen::Vector3d e(x - prior->mean.x(), y - prior->mean.y(), mrpt::math::wrapToPi(a - prior->mean.phi()));
      Ht += P;
      gt += P * e;
    }
    Ht += 1e-9 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = -Ht.ldlt().solve(gt);
    if (!d.allFinite()) break;
    x += d(0), y += d(1), a = mrpt::math::wrapToPi(a + d(2));
    fit.iterations = it + 1;
    if (frac >= 0.5 && d.head<2>().norm() < 1e-4 && std::fabs(d(2)) < 1e-5) break;
  }
  fit.pose = CPose2D(x, y, a);
  // fit measure at the final pose
  const double c = std::cos(a), s = std::sin(a);
  const float lim2 = float(o.inlier_distance * o.inlier_distance), lim2x4 = 4 * lim2, lim_x2 = std::sqrt(lim2x4);
  double sum2 = 0;
  for (size_t i = 0; i < nq; ++i) {
    const float qx = query[i].x, qy = query[i].y;
    const double wx = x + c * qx - s * qy, wy = y + s * qx + c * qy;
    float dd;
    const long j = nearest(i, float(wx), float(wy), lim2x4, lim_x2, &dd);
    if (j < 0) continue;
    const double r = inlierResidual(ref, size_t(j), wx, wy, dd);
    if (r * r <= lim2) {
      ++fit.inliers;
      sum2 += r * r;
    }
  }
  fit.inlier_fraction = double(fit.inliers) / double(nq);
  fit.rms = fit.inliers ? std::sqrt(sum2 / double(fit.inliers)) : 0.0;
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) fit.information(r, q) = H(r, q);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(H.topLeftCorner<2, 2>());
  const double lmax = es.eigenvalues()(1);
  fit.conditioning = lmax > 0 ? es.eigenvalues()(0) / lmax : 0.0;
  return fit;
}

double inlierFractionAt(const LineMap& ref, const std::vector<XY>& query, const CPose2D& pose, double inlier_distance,
                        size_t stride) {
  if (query.empty()) return 0.0;
  stride = std::max<size_t>(1, stride);
  const double c = std::cos(pose.phi()), s = std::sin(pose.phi()), x = pose.x(), y = pose.y();
  const float lim2 = float(inlier_distance * inlier_distance);
  size_t inliers = 0, n = 0;
  for (size_t k = 0; k < query.size(); k += stride, ++n) {
    const XY& q = query[k];
    const double wx = x + c * q.x - s * q.y, wy = y + s * q.x + c * q.y;
    float dd;
    const long j = ref.nearest(float(wx), float(wy), 4 * lim2, &dd);
    if (j < 0) continue;
    const double r = inlierResidual(ref, size_t(j), wx, wy, dd);
    if (r * r <= lim2) ++inliers;
  }
  return double(inliers) / double(n);
}

double chanceInlierFraction(const LineMap& ref, const std::vector<XY>& query, const CPose2D& pose, double shift,
                            double inlier_distance, size_t max_points) {
  const size_t stride = std::max<size_t>(1, query.size() / std::max<size_t>(1, max_points));
  double sum = 0;
  for (const auto& d : {std::make_pair(shift, 0.0), std::make_pair(-shift, 0.0), std::make_pair(0.0, shift), std::make_pair(0.0, -shift)})
    sum += inlierFractionAt(ref, query, CPose2D(pose.x() + d.first, pose.y() + d.second, pose.phi()), inlier_distance,
                            stride);
  return sum / 4.0;
}

mrpt::poses::CPosePDFGaussianInf makeEdge(const CPose2D& mean, double sigma_xy, double sigma_yaw) {
  mrpt::poses::CPosePDFGaussianInf e;
  e.mean = mean;
  e.cov_inv.setZero();
  e.cov_inv(0, 0) = e.cov_inv(1, 1) = 1.0 / (sigma_xy * sigma_xy);
  e.cov_inv(2, 2) = 1.0 / (sigma_yaw * sigma_yaw);
  return e;
}

mrpt::poses::CPosePDFGaussianInf edgeFromInformation(const CPose2D& mean, const mrpt::math::CMatrixDouble33& info,
                                                     double inflation, double floor_xy, double floor_yaw) {
  Eigen::Matrix3d I;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) I(r, c) = info(r, c);
  Eigen::Matrix3d cov = (I + 1e-6 * Eigen::Matrix3d::Identity()).inverse() * inflation;
  cov(0, 0) += floor_xy * floor_xy;
  cov(1, 1) += floor_xy * floor_xy;
  cov(2, 2) += floor_yaw * floor_yaw;
  const Eigen::Matrix3d out = cov.inverse();
  mrpt::poses::CPosePDFGaussianInf e;
  e.mean = mean;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e.cov_inv(r, c) = out(r, c);
  return e;
}

CPose2D odometryIncrement(const mrpt::obs::CActionCollection::Ptr& action) {
  if (!action) return CPose2D();
  auto mv = action->getBestMovementEstimation();
  if (!mv) return CPose2D();
  return mv->poseChange->getMeanVal();
}

void OdometryNoise::load(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& s) {
  readReal(c, fname, s, "odom_sigma_xy_per_m", 0, 10, "m/m", &xy_rel);
  readReal(c, fname, s, "odom_sigma_xy_min", 0, 10, "m", &xy_min, true);
  readDeg(c, fname, s, "odom_sigma_yaw_deg_per_sqrt_m", 0, 90, &yaw_per_sqrt_m);
  readDeg(c, fname, s, "odom_sigma_yaw_min_deg", 0, 90, &yaw_min, true);
  readReal(c, fname, s, "odom_sigma_yaw_per_rad", 0, 10, "rad/rad", &yaw_per_rad);
}

mrpt::poses::CPosePDFGaussianInf OdometryNoise::edge(const CPose2D& mean, double dist) const {
  const double walk = yaw_per_sqrt_m * std::sqrt(dist), scale = yaw_per_rad * std::fabs(mean.phi());
  return makeEdge(mean, std::max(xy_min, xy_rel * dist), std::max(yaw_min, std::sqrt(walk * walk + scale * scale)));
}

}  // namespace slam
}  // namespace radar_slam
