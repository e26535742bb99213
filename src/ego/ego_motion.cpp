#include "radar_slam/ego/ego_motion.h"

#include <algorithm>
#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace radar_slam {

const char* egoRejectName(EgoReject r) {
  switch (r) {
    case EgoReject::kTooFewDetections: return "too_few_detections";
    case EgoReject::kTooFewInliers: return "too_few_inliers";
    case EgoReject::kDegenerateGeometry: return "degenerate_geometry";
    case EgoReject::kCount: break;
  }
  return "unknown";
}

const char* egoPointSkipName(EgoPointSkip r) {
  switch (r) {
    case EgoPointSkip::kUnknownUnit: return "unknown_unit";
    case EgoPointSkip::kNonFinite: return "non_finite";
    case EgoPointSkip::kTooClose: return "too_close";
    case EgoPointSkip::kImplausibleRate: return "implausible_range_rate";
    case EgoPointSkip::kCount: break;
  }
  return "unknown";
}

namespace {
// splitmix64: small, deterministic, good enough to draw sample indices.
uint64_t next(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Smallest eigenvalue of the normalised information matrix A^T A / n.
double geometry(const Eigen::Matrix3d& ata, int n) {
  if (n <= 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(ata / static_cast<double>(n), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}
}  // namespace

const OptionTable<EgoMotionOptions>& EgoMotionOptions::table() {
  using O = EgoMotionOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    const bool open = true;  // the lower bound itself excluded
    t.integer("min_detections", [](O& o) -> int& { return o.min_detections; }, 3, 1000000, "detections",
              "usable detections a cycle needs");
    t.integer("min_inliers", [](O& o) -> int& { return o.min_inliers; }, 3, 1000000, "detections",
              "inliers a cycle needs");
    t.real("min_inlier_ratio", [](O& o) -> double& { return o.min_inlier_ratio; }, 0.0, 1.0, "",
           "inliers / usable detections a cycle needs");
    t.real("inlier_threshold", [](O& o) -> double& { return o.inlier_threshold; }, 0.0, 100.0, "m/s",
           "range-rate residual of an inlier", false, open);
    t.integer("ransac_iterations", [](O& o) -> int& { return o.ransac_iterations; }, 1, 1000000, "",
              "RANSAC hypotheses at most");
    t.real("min_range", [](O& o) -> double& { return o.min_range; }, 0.0, 1000.0, "m", "nearer detections are not used");
    t.real("max_abs_range_rate", [](O& o) -> double& { return o.max_abs_range_rate; }, 0.0, 1000.0, "m/s",
           "larger range rates are not used", false, open);
    t.real("min_geometry", [](O& o) -> double& { return o.min_geometry; }, 0.0, 1e6, "",
           "smallest eigenvalue of the normalised information matrix", false, open);
    t.real("min_sigma", [](O& o) -> double& { return o.min_sigma; }, 0.0, 100.0, "m/s",
           "floor of the residual sigma in the covariance", false, open);
    t.flag("nonholonomic", [](O& o) -> bool& { return o.nonholonomic; },
           "constrain the lateral velocity at nonholonomic_x to zero");
    t.real("nonholonomic_x", [](O& o) -> double& { return o.nonholonomic_x; }, -1000.0, 1000.0, "m",
           "x on base_link's axis with no lateral velocity (rear axle)");
    t.real("nonholonomic_sigma", [](O& o) -> double& { return o.nonholonomic_sigma; }, 0.0, 100.0, "m/s",
           "how strictly (sigma of that lateral velocity)", false, open);
    t.choice<EgoStamp>("stamp", [](O& o) -> EgoStamp& { return o.stamp; },
                       {{"yaw_rate", EgoStamp::kYawRate}, {"inliers", EgoStamp::kInlierMean}},
                       "time of the estimate: the time its yaw rate refers to (the units measure at different "
                       "times), or the inliers' mean measurement time");
    return t;
  }();
  return t;
}

EgoMotionEstimator::EgoMotionEstimator(const std::vector<Mount>& mounts, const EgoMotionOptions& o)
    : mounts_(mounts), known_(mounts.size(), true), o_(o), rng_(o.seed) {
  EgoMotionOptions::table().checkBounds(o_, "ego-motion: ");  // OptionError, an invalid_argument
  for (size_t i = 0; i < mounts_.size(); ++i)
    known_[i] = std::isfinite(mounts_[i].x) && std::isfinite(mounts_[i].y);
}

std::vector<Mount> EgoMotionEstimator::mountsOf(const VehicleConfig& c) {
  int n = 0;
  for (const auto& u : c.units) n = std::max(n, u.index + 1);
  Mount unknown;
  unknown.x = unknown.y = std::nan("");
  std::vector<Mount> m(static_cast<size_t>(n), unknown);
  for (const auto& u : c.units)
    if (u.index >= 0) m[static_cast<size_t>(u.index)] = u.mount;
  return m;
}

double EgoMotionEstimator::staticRangeRate(const EgoMotion& m, int unit, double x, double y) const {
  if (unit < 0 || static_cast<size_t>(unit) >= mounts_.size() || !known_[static_cast<size_t>(unit)])
    return std::nan("");
  const Mount& r = mounts_[static_cast<size_t>(unit)];
  const double dx = x - r.x, dy = y - r.y, d = std::hypot(dx, dy);
  if (!(d > 1e-9)) return std::nan("");
  const double ux = dx / d, uy = dy / d;
  return -ux * m.vx - uy * m.vy - m.yaw_rate * (r.x * uy - r.y * ux);
}

bool EgoMotionEstimator::estimate(const Cloud& c, EgoMotion& out, EgoReject* why, std::vector<uint8_t>* inlier) {
  ++stats_.cycles;
  out = EgoMotion();
  out.detections = static_cast<int>(c.points.size());
  if (inlier) inlier->assign(c.points.size(), 0);
  auto refuse = [&](EgoReject r) {
    ++stats_.rejected[static_cast<size_t>(r)];
    if (why) *why = r;
    return false;
  };

  rows_.clear();
  z_.clear();
  t_.clear();
  index_.clear();
  for (size_t i = 0; i < c.points.size(); ++i) {
    const RadarPoint& p = c.points[i];
    if (p.unit >= mounts_.size() || !known_[p.unit]) {
      ++stats_.skipped[static_cast<size_t>(EgoPointSkip::kUnknownUnit)];
      continue;
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.range_rate) || !std::isfinite(p.t)) {
      ++stats_.skipped[static_cast<size_t>(EgoPointSkip::kNonFinite)];
      continue;
    }
    const Mount& r = mounts_[p.unit];
    const double dx = p.x - r.x, dy = p.y - r.y, d = std::hypot(dx, dy);
    if (!(d > o_.min_range) || d < 1e-6) {
      ++stats_.skipped[static_cast<size_t>(EgoPointSkip::kTooClose)];
      continue;
    }
    if (std::fabs(p.range_rate) > o_.max_abs_range_rate) {
      ++stats_.skipped[static_cast<size_t>(EgoPointSkip::kImplausibleRate)];
      continue;
    }
    const double ux = dx / d, uy = dy / d;
    rows_.emplace_back(-ux, -uy, -(r.x * uy - r.y * ux));
    z_.push_back(p.range_rate);
    t_.push_back(p.t);
    index_.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(rows_.size());
  out.usable = n;
  if (n < o_.min_detections) return refuse(EgoReject::kTooFewDetections);
  {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    for (const auto& a : rows_) ata.noalias() += a * a.transpose();
    if (geometry(ata, n) < o_.min_geometry) return refuse(EgoReject::kDegenerateGeometry);
  }

  // RANSAC over three-detection hypotheses.
  const double thr = o_.inlier_threshold;
  auto countInliers = [&](const Eigen::Vector3d& x) {
    int k = 0;
    for (int i = 0; i < n; ++i) k += std::fabs(z_[static_cast<size_t>(i)] - rows_[static_cast<size_t>(i)].dot(x)) < thr;
    return k;
  };
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  int best_count = -1;
  int needed = o_.ransac_iterations;
  for (int it = 0; it < needed && it < o_.ransac_iterations; ++it) {
    const int i = static_cast<int>(next(rng_) % static_cast<uint64_t>(n));
    int j = static_cast<int>(next(rng_) % static_cast<uint64_t>(n - 1));
    if (j >= i) ++j;
    int k = static_cast<int>(next(rng_) % static_cast<uint64_t>(n - 2));
    const int lo = std::min(i, j), hi = std::max(i, j);
    if (k >= lo) ++k;
    if (k >= hi) ++k;
    Eigen::Matrix3d M;
    M.row(0) = rows_[static_cast<size_t>(i)].transpose();
    M.row(1) = rows_[static_cast<size_t>(j)].transpose();
    M.row(2) = rows_[static_cast<size_t>(k)].transpose();
    if (std::fabs(M.determinant()) < 1e-4) continue;  // three detections in (nearly) one geometry
    const Eigen::Vector3d x =
        M.partialPivLu().solve(Eigen::Vector3d(z_[static_cast<size_t>(i)], z_[static_cast<size_t>(j)], z_[static_cast<size_t>(k)]));
    const int cnt = countInliers(x);
    if (cnt > best_count) {
      best_count = cnt;
      best = x;
      // Stop once a better consensus is unlikely to exist (99.9 %).
      const double w = static_cast<double>(cnt) / n;
      const double p_good = w * w * w;
      if (p_good >= 1.0 - 1e-12) {
        needed = it + 1;
      } else if (p_good > 0.0) {
        needed = std::min(o_.ransac_iterations, static_cast<int>(std::ceil(std::log(1e-3) / std::log(1.0 - p_good))));
      }
    }
  }
  if (best_count < 3) return refuse(EgoReject::kTooFewInliers);

  // Least squares on the consensus set, re-selected until it settles.
  std::vector<uint8_t> in(static_cast<size_t>(n), 0);
  Eigen::Vector3d x = best;
  Eigen::Matrix3d ata;
  int m = 0;
  for (int round = 0; round < 4; ++round) {
    bool changed = false;
    m = 0;
    ata.setZero();
    Eigen::Vector3d atz = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const auto& a = rows_[static_cast<size_t>(i)];
      const uint8_t f = std::fabs(z_[static_cast<size_t>(i)] - a.dot(x)) < thr;
      changed |= f != in[static_cast<size_t>(i)];
      in[static_cast<size_t>(i)] = f;
      if (!f) continue;
      ++m;
      ata.noalias() += a * a.transpose();
      atz += a * z_[static_cast<size_t>(i)];
    }
    if (m < 3 || geometry(ata, m) < o_.min_geometry) break;
    x = ata.ldlt().solve(atz);
    if (!changed && round > 0) break;
  }
  if (m < o_.min_inliers || static_cast<double>(m) < o_.min_inlier_ratio * n) return refuse(EgoReject::kTooFewInliers);
  // The final set for the figures below (x from the last solve).
  m = 0;
  ata.setZero();
  double ssr = 0.0, tsum = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto& a = rows_[static_cast<size_t>(i)];
    const double r = z_[static_cast<size_t>(i)] - a.dot(x);
    in[static_cast<size_t>(i)] = std::fabs(r) < thr;
    if (!in[static_cast<size_t>(i)]) continue;
    ++m;
    ata.noalias() += a * a.transpose();
    ssr += r * r;
    tsum += t_[static_cast<size_t>(i)];
  }
  if (m < o_.min_inliers || static_cast<double>(m) < o_.min_inlier_ratio * n) return refuse(EgoReject::kTooFewInliers);
  if (geometry(ata, m) < o_.min_geometry) return refuse(EgoReject::kDegenerateGeometry);

  double var = std::max(m > 3 ? ssr / (m - 3) : ssr, o_.min_sigma * o_.min_sigma);
  Eigen::Matrix3d info = ata / var;
  if (o_.nonholonomic) {
    // One more row, 0 = vy + w x0, weighted against the detections' variance.
    Eigen::Vector3d atz = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i)
      if (in[static_cast<size_t>(i)]) atz += rows_[static_cast<size_t>(i)] * z_[static_cast<size_t>(i)];
    const Eigen::Vector3d a(0.0, 1.0, o_.nonholonomic_x);
    info += a * a.transpose() / (o_.nonholonomic_sigma * o_.nonholonomic_sigma);
    x = info.ldlt().solve(atz / var);
    ssr = 0.0;
    for (int i = 0; i < n; ++i)
      if (in[static_cast<size_t>(i)]) {
        const double r = z_[static_cast<size_t>(i)] - rows_[static_cast<size_t>(i)].dot(x);
        ssr += r * r;
      }
  }
  double t_est = tsum / m;
  if (o_.stamp == EgoStamp::kYawRate) {
    // The yaw-rate row of the gain: w^ = sum_i g_i z_i with g_i = [info^-1 a_i / var]_w.
    const Eigen::Vector3d row = info.inverse().row(2).transpose() / var;
    double sw = 0.0, swt = 0.0, t_lo = 1e300, t_hi = -1e300;
    for (int i = 0; i < n; ++i) {
      if (!in[static_cast<size_t>(i)]) continue;
      const auto& a = rows_[static_cast<size_t>(i)];
      const double s = row.dot(a) * a(2), ti = t_[static_cast<size_t>(i)];
      sw += s;
      swt += s * ti;
      t_lo = std::min(t_lo, ti);
      t_hi = std::max(t_hi, ti);
    }
    // sum g_i a_i,w is 1 for the plain fit (less with a constraint on w); far below, keep the mean.
    if (sw > 0.1) t_est = std::max(t_lo, std::min(t_hi, swt / sw));
  }
  out.stamp = c.stamp + t_est;
  out.vx = x(0);
  out.vy = x(1);
  out.yaw_rate = x(2);
  out.cov = info.inverse();
  out.inliers = m;
  out.inlier_ratio = static_cast<double>(m) / n;
  out.residual_rms = std::sqrt(ssr / m);
  if (inlier)
    for (int i = 0; i < n; ++i) (*inlier)[static_cast<size_t>(index_[static_cast<size_t>(i)])] = in[static_cast<size_t>(i)];
  ++stats_.estimates;
  return true;
}

}  // namespace radar_slam
