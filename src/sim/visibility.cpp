#include "radar_slam/sim/visibility.h"

#include <algorithm>
#include <cmath>

namespace radar_slam {
namespace sim {

double segmentCrossing(const Point2D& p, const Point2D& q, const Point2D& a, const Point2D& b) {
  const double rx = q.x - p.x, ry = q.y - p.y;
  const double sx = b.x - a.x, sy = b.y - a.y;
  const double den = rx * sy - ry * sx;
  if (std::fabs(den) < 1e-12) return -1.0;  // parallel
  const double qx = a.x - p.x, qy = a.y - p.y;
  const double t = (qx * sy - qy * sx) / den;
  const double u = (qx * ry - qy * rx) / den;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return -1.0;
  return t;
}

namespace {
double pointSegmentDistance(const Point2D& p, const Point2D& a, const Point2D& b) {
  const double sx = b.x - a.x, sy = b.y - a.y;
  const double l2 = sx * sx + sy * sy;
  double t = l2 > 0 ? ((p.x - a.x) * sx + (p.y - a.y) * sy) / l2 : 0.0;
  t = std::max(0.0, std::min(1.0, t));
  return std::hypot(a.x + t * sx - p.x, a.y + t * sy - p.y);
}
}  // namespace

AngularIndex::AngularIndex(double bin_width) : bin_(bin_width) {
  nbins_ = static_cast<int>(std::ceil(2.0 * kPi / bin_));
  bins_.resize(static_cast<size_t>(nbins_));
}

int AngularIndex::binOf(double angle) const {
  int b = static_cast<int>(std::floor((angle + kPi) / bin_));
  b %= nbins_;
  if (b < 0) b += nbins_;
  return b;
}

void AngularIndex::build(const std::vector<Segment>& segments, const Point2D& origin, double max_range) {
  segs_ = &segments;
  origin_ = origin;
  for (auto& b : bins_) b.clear();
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const double d = pointSegmentDistance(origin, s.a, s.b);
    if (d > max_range) continue;
    if (d < 1e-6) {  // through the origin: blocks every direction
      for (auto& b : bins_) b.push_back(static_cast<int>(i));
      continue;
    }
    const double ta = std::atan2(s.a.y - origin.y, s.a.x - origin.x);
    const double tb = std::atan2(s.b.y - origin.y, s.b.x - origin.x);
    double start = ta, width = wrapAngle(tb - ta);
    if (width < 0.0) {
      start = tb;
      width = -width;
    }
    const int b0 = binOf(start);
    const int n = static_cast<int>(std::floor((start + width + kPi) / bin_)) -
                  static_cast<int>(std::floor((start + kPi) / bin_)) + 1;
    for (int k = 0; k < std::min(n, nbins_); ++k) bins_[static_cast<size_t>((b0 + k) % nbins_)].push_back(static_cast<int>(i));
  }
}

bool AngularIndex::visible(const Point2D& p, int skip0, int skip1, int skip2) const {
  const double dx = p.x - origin_.x, dy = p.y - origin_.y;
  const double len = std::hypot(dx, dy);
  if (len < 1e-9) return true;
  const double t_max = 1.0 - 0.02 / len;
  const auto& bin = bins_[static_cast<size_t>(binOf(std::atan2(dy, dx)))];
  for (int j : bin) {
    if (j == skip0 || j == skip1 || j == skip2) continue;
    const Segment& s = (*segs_)[static_cast<size_t>(j)];
    const double t = segmentCrossing(origin_, p, s.a, s.b);
    if (t > 1e-9 && t < t_max) return false;
  }
  return true;
}

bool AngularIndex::clear(const Point2D& from, const Point2D& to, int skip0, int skip1, int skip2) const {
  const double len = std::hypot(to.x - from.x, to.y - from.y);
  if (len < 0.04) return true;
  const double t_min = 0.02 / len, t_max = 1.0 - 0.02 / len;
  const auto& bin = bins_[static_cast<size_t>(binOf(std::atan2(to.y - origin_.y, to.x - origin_.x)))];
  for (int j : bin) {
    if (j == skip0 || j == skip1 || j == skip2) continue;
    const Segment& s = (*segs_)[static_cast<size_t>(j)];
    const double t = segmentCrossing(from, to, s.a, s.b);
    if (t > t_min && t < t_max) return false;
  }
  return true;
}

}  // namespace sim
}  // namespace radar_slam
