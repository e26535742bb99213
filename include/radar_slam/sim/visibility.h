// Occlusion by 2D ray casting. For one origin (a radar unit, or its mirror
// image behind a metal surface) the occluding segments are binned by the
// angle they cover; a line-of-sight query then tests exactly, but only the
// few segments in the query's bin.
#pragma once

#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/sim/world.h"

namespace radar_slam {
namespace sim {

// Parameter t in [0, 1] along p->q where it crosses the segment a-b, or -1.
double segmentCrossing(const Point2D& p, const Point2D& q, const Point2D& a, const Point2D& b);

class AngularIndex {
 public:
  explicit AngularIndex(double bin_width = 0.5 * 3.14159265358979323846 / 180.0);

  void build(const std::vector<Segment>& segments, const Point2D& origin, double max_range);

  // True when the path from the origin to p crosses no indexed segment other
  // than the `skip` ones before reaching p (a 2 cm margin before p).
  bool visible(const Point2D& p, int skip0 = -1, int skip1 = -1, int skip2 = -1) const;

  // True when the piece from -> to crosses no indexed segment other than the
  // `skip` ones (2 cm margins at both ends). `from` must lie on the ray from
  // the origin through `to` (the leg from a mirror point to its target).
  bool clear(const Point2D& from, const Point2D& to, int skip0 = -1, int skip1 = -1, int skip2 = -1) const;

  const Point2D& origin() const { return origin_; }

 private:
  int binOf(double angle) const;
  double bin_;
  int nbins_;
  Point2D origin_;
  const std::vector<Segment>* segs_ = nullptr;
  std::vector<std::vector<int>> bins_;
};

}  // namespace sim
}  // namespace radar_slam
