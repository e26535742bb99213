#include "radar_slam/slam/metrics.h"

#include <cmath>

namespace radar_slam {
namespace slam {

AteResult computeAte(const std::vector<StampedPose>& est, const std::vector<StampedPose>& gt) {
  AteResult r;
  PoseHistory g(1e12);
  for (const StampedPose& p : gt) g.add(p.t, p.pose);
  std::vector<Point2D> a, b;  // estimate, truth
  for (const StampedPose& p : est) {
    Pose2D q;
    if (!g.at(p.t, q)) continue;
    a.push_back({p.pose.x, p.pose.y});
    b.push_back({q.x, q.y});
  }
  r.matched = a.size();
  if (a.empty()) return r;
  double ma_x = 0, ma_y = 0, mb_x = 0, mb_y = 0, raw = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma_x += a[i].x, ma_y += a[i].y, mb_x += b[i].x, mb_y += b[i].y;
    raw += std::pow(a[i].x - b[i].x, 2) + std::pow(a[i].y - b[i].y, 2);
  }
  const double n = double(a.size());
  ma_x /= n, ma_y /= n, mb_x /= n, mb_y /= n;
  r.unaligned = std::sqrt(raw / n);
  // rotation that best maps the centred estimate onto the centred truth
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double ax = a[i].x - ma_x, ay = a[i].y - ma_y, bx = b[i].x - mb_x, by = b[i].y - mb_y;
    sxx += ax * bx + ay * by;
    sxy += ax * by - ay * bx;
  }
  const double th = std::atan2(sxy, sxx), c = std::cos(th), s = std::sin(th);
  double al = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double ax = a[i].x - ma_x, ay = a[i].y - ma_y;
    const double x = c * ax - s * ay + mb_x, y = s * ax + c * ay + mb_y;
    al += std::pow(x - b[i].x, 2) + std::pow(y - b[i].y, 2);
  }
  r.aligned = std::sqrt(al / n);
  return r;
}

}  // namespace slam
}  // namespace radar_slam
