#include "radar_slam/geometry.h"

#include <algorithm>

namespace radar_slam {

bool PoseHistory::add(Time t, const Pose2D& p) {
  if (!poses_.empty() && t <= poses_.back().t) return false;
  poses_.push_back({t, p});
  while (poses_.size() > 2 && poses_.front().t < t - keep_) poses_.pop_front();
  return true;
}

bool PoseHistory::at(Time t, Pose2D& out) const {
  if (poses_.empty() || t < poses_.front().t || t > poses_.back().t) return false;
  auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                             [](const StampedPose& sp, Time v) { return sp.t < v; });
  if (it == poses_.end()) return false;
  if (it->t == t || it == poses_.begin()) {
    out = it->pose;
    return true;
  }
  const auto prev = it - 1;
  const double s = (t - prev->t) / (it->t - prev->t);
  out = interpolate(prev->pose, it->pose, s);
  return true;
}

bool PoseLookup::atTimes(Time t0, double dt, size_t n, Pose2D* out) const {
  for (size_t i = 0; i < n; ++i)
    if (!at(t0 + static_cast<double>(i) * dt, out[i])) return false;
  return true;
}

bool PoseHistory::atTimes(Time t0, double dt, size_t n, Pose2D* out) const {
  if (n == 0) return true;
  if (dt < 0.0) return PoseLookup::atTimes(t0, dt, n, out);
  const Time t_end = t0 + static_cast<double>(n - 1) * dt;
  if (poses_.empty() || t0 < poses_.front().t || t_end > poses_.back().t) return false;
  // One walk through the history, segment by segment: the segment's ends,
  // length and wrapped yaw step are read once, then every time inside it is
  // a few flops (a scan's 180 beams fall in 3-4 odometry segments).
  auto it = std::lower_bound(poses_.begin(), poses_.end(), t0,
                             [](const StampedPose& sp, Time v) { return sp.t < v; });
  size_t i = 0;
  while (i < n) {
    const Time t = t0 + static_cast<double>(i) * dt;
    while (it->t < t) ++it;  // t <= back().t: stops inside the history
    if (it->t == t || it == poses_.begin()) {
      out[i++] = it->pose;
      continue;
    }
    const StampedPose& a = *(it - 1);
    const StampedPose& b = *it;
    const double len = b.t - a.t, dx = b.pose.x - a.pose.x, dy = b.pose.y - a.pose.y;
    const double dyaw = wrapAngle(b.pose.yaw - a.pose.yaw);
    for (; i < n; ++i) {
      const Time ti = t0 + static_cast<double>(i) * dt;
      if (ti >= b.t) break;  // the next segment (or b's own pose)
      const double s = (ti - a.t) / len;
      double yaw = a.pose.yaw + s * dyaw;
      if (yaw > kPi) yaw -= 2.0 * kPi;
      if (yaw <= -kPi) yaw += 2.0 * kPi;
      out[i] = {a.pose.x + s * dx, a.pose.y + s * dy, yaw};
    }
  }
  return true;
}

}  // namespace radar_slam
