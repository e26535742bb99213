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

}  // namespace radar_slam
