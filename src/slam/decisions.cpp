#include "decisions.h"

#include <algorithm>
#include <cmath>

namespace radar_slam {
namespace slam {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  return v[m];
}
}  // namespace

bool OdometryNoiseEstimator::add(const Eigen::Matrix3d& H, const Eigen::Matrix3d& P, const Eigen::Vector3d& delta,
                                 double dist, double match_var_scale, Eigen::Vector3d* nu_out) {
  if (!o_.enabled || !(dist >= o_.min_distance)) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > 1e-9 * std::max(1.0, es.eigenvalues()(2)))) return false;
  const Eigen::Matrix3d Hinv = es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  const Eigen::Vector3d nu = delta + Hinv * (P * delta);
  if (!nu.allFinite()) return false;
  if (nu_out) *nu_out = nu;
  const double nxy2 = nu(0) * nu(0) + nu(1) * nu(1);
  s_.push_back(Eigen::Vector4d(nu(2) * nu(2) / dist, match_var_scale * Hinv(2, 2) / dist, nxy2 / (dist * dist),
                               match_var_scale * (Hinv(0, 0) + Hinv(1, 1)) / (dist * dist)));
  while (s_.size() > size_t(std::max(1, o_.window))) s_.pop_front();
  ++n_;
  update();
  return true;
}

void OdometryNoiseEstimator::update() {
  if (s_.size() < size_t(std::max(1, o_.min_samples))) return;
  std::vector<double> a, b, c, d;
  for (const auto& v : s_) {
    a.push_back(v(0));
    b.push_back(v(1));
    c.push_back(v(2));
    d.push_back(v(3));
  }
  yaw_est_ = std::sqrt(std::max(0.0, median(a) / 0.455 - median(b)));
  xy_est_ = std::sqrt(std::max(0.0, median(c) / 1.386 - median(d)));
}

double OdometryNoiseEstimator::yawPerSqrtM() const {
  if (!o_.enabled || !(yaw_est_ > o_.min_ratio * o_.yaw_prior)) return o_.yaw_prior;
  return std::min(o_.yaw_max, std::max(o_.yaw_prior, yaw_est_));
}

double OdometryNoiseEstimator::xyPerM() const {
  if (!o_.enabled || !(xy_est_ > o_.min_ratio * o_.xy_prior)) return o_.xy_prior;
  return std::min(o_.xy_max, std::max(o_.xy_prior, xy_est_));
}

}  // namespace slam
}  // namespace radar_slam
