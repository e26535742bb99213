#include "radar_slam/landmarks/landmark_eval.h"

#include <algorithm>
#include <cmath>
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

}  // namespace radar_slam
