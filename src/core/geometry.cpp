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
  // One walk through the history; the yaw step of a segment is wrapped once.
  auto it = std::lower_bound(poses_.begin(), poses_.end(), t0,
                             [](const StampedPose& sp, Time v) { return sp.t < v; });
  auto seg = poses_.end();
  double dyaw = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Time t = t0 + static_cast<double>(i) * dt;
    while (it != poses_.end() && it->t < t) ++it;
    if (it == poses_.end()) return false;
    if (it->t == t || it == poses_.begin()) {
      out[i] = it->pose;
      continue;
    }
    const auto prev = it - 1;
    if (seg != it) {
      seg = it;
      dyaw = wrapAngle(it->pose.yaw - prev->pose.yaw);
    }
    const double s = (t - prev->t) / (it->t - prev->t);
    double yaw = prev->pose.yaw + s * dyaw;
    if (yaw > kPi) yaw -= 2.0 * kPi;
    if (yaw <= -kPi) yaw += 2.0 * kPi;
    out[i] = {prev->pose.x + s * (it->pose.x - prev->pose.x), prev->pose.y + s * (it->pose.y - prev->pose.y), yaw};
  }
  return true;
}

}  // namespace radar_slam
