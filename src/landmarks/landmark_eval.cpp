#include "radar_slam/landmarks/landmark_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace radar_slam {

namespace {
void finish(DetectionScore& s) {
  s.precision = s.detected ? static_cast<double>(s.true_positives) / s.detected : 0.0;
  s.recall = s.truths ? static_cast<double>(s.truths_found) / s.truths : 0.0;
}
}  // namespace

DetectionScore scoreLandmarks(const std::vector<Point2D>& detected, const std::vector<Point2D>& truth, double radius) {
  DetectionScore s;
  s.detected = detected.size();
  s.truths = truth.size();
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t i = 0; i < detected.size(); ++i)
    for (size_t j = 0; j < truth.size(); ++j) {
      const double d = std::hypot(detected[i].x - truth[j].x, detected[i].y - truth[j].y);
      if (d <= radius) pairs.emplace_back(d, i, j);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_d(detected.size(), false), used_t(truth.size(), false);
  for (const auto& p : pairs) {
    const size_t i = std::get<1>(p), j = std::get<2>(p);
    if (used_d[i] || used_t[j]) continue;
    used_d[i] = used_t[j] = true;
    ++s.true_positives;
    ++s.truths_found;
    s.errors.push_back(std::get<0>(p));
  }
  finish(s);
  return s;
}

DetectionScore scorePoints(const std::vector<Point2D>& points, const std::vector<Point2D>& truth, double radius) {
  DetectionScore s;
  s.detected = points.size();
  s.truths = truth.size();
  std::vector<double> best(truth.size(), -1.0);
  for (const auto& p : points) {
    bool hit = false;
    for (size_t j = 0; j < truth.size(); ++j) {
      const double d = std::hypot(p.x - truth[j].x, p.y - truth[j].y);
      if (d <= radius) {
        hit = true;
        if (best[j] < 0 || d < best[j]) best[j] = d;
      }
    }
    if (hit) ++s.true_positives;
  }
  for (double b : best)
    if (b >= 0) {
      ++s.truths_found;
      s.errors.push_back(b);
    }
  finish(s);
  return s;
}

double distanceToOutline(const Point2D& p, const NamedOutline& o) {
  const auto& v = o.outline;
  if (v.empty()) return std::numeric_limits<double>::infinity();
  if (v.size() == 1) return std::hypot(p.x - v[0].x, p.y - v[0].y);
  double best = std::numeric_limits<double>::infinity();
  bool inside = false;
  const size_t n = v.size(), edges = o.closed ? n : n - 1;
  for (size_t i = 0; i < edges; ++i) {
    const Point2D& a = v[i];
    const Point2D& b = v[(i + 1) % n];
    const double ex = b.x - a.x, ey = b.y - a.y, l2 = ex * ex + ey * ey;
    const double t = l2 > 0.0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(p.x - (a.x + t * ex), p.y - (a.y + t * ey)));
    // Even-odd rule: does the edge cross the horizontal ray from p to +x?
    if (o.closed && ((a.y > p.y) != (b.y > p.y)) && p.x < a.x + (p.y - a.y) * ex / ey) inside = !inside;
  }
  return inside ? 0.0 : best;
}

int nearestObject(const Point2D& p, const std::vector<NamedOutline>& objects, double* distance) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < objects.size(); ++k) {
    const double d = distanceToOutline(p, objects[k]);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  if (distance) *distance = best_d;
  return best;
}

}  // namespace radar_slam
