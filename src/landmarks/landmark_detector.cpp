#include "radar_slam/landmarks/landmark_detector.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace radar_slam {

const OptionTable<LandmarkOptions>& LandmarkOptions::table() {
  using O = LandmarkOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.integer("window", [](O& o) -> int& { return o.window; }, 1, 10000, "scans",
              "scans whose DDAF points are clustered together");
    t.integer("cluster_every", [](O& o) -> int& { return o.cluster_every; }, 1, 10000, "scans",
              "scans between clusterings");
    t.real("cluster_tolerance", [](O& o) -> double& { return o.cluster_tolerance; }, 0.0, 10.0, "m",
           "neighbour distance in (x, y, rcs_scale * RCS)", false, /*min_open=*/true);
    t.real("rcs_scale", [](O& o) -> double& { return o.rcs_scale; }, 0.0, 10.0, "m/dB",
           "weight of RCS in the clustering metric (0: x, y only)");
    t.real("min_point_rcs", [](O& o) -> double& { return o.min_point_rcs; }, -100.0, 100.0, "dBsm",
           "weaker DDAF points are not clustered");
    t.integer("min_points", [](O& o) -> int& { return o.min_points; }, 1, 1000000, "points",
              "points a cluster needs");
    t.integer("min_cycles", [](O& o) -> int& { return o.min_cycles; }, 1, 10000, "scans",
              "distinct scans a cluster needs (time consistency)");
    t.real("max_extent", [](O& o) -> double& { return o.max_extent; }, 0.0, 100.0, "m",
           "largest RMS distance of a cluster's points from its centroid", false, true);
    t.real("extent_per_metre", [](O& o) -> double& { return o.extent_per_metre; }, 0.0, 1.0, "m/m",
           "or this much per m of the cluster's mean range from the vehicle, when more (0: off)");
    t.real("min_mean_rcs", [](O& o) -> double& { return o.min_mean_rcs; }, -100.0, 100.0, "dBsm",
           "mean RCS a cluster needs");
    t.real("ring_inner", [](O& o) -> double& { return o.ring_inner; }, 0.0, 100.0, "m",
           "isolation ring around a cluster: from here ...");
    t.real("ring_outer", [](O& o) -> double& { return o.ring_outer; }, 0.0, 100.0, "m", "... to here ...");
    t.real("max_ring_ratio", [](O& o) -> double& { return o.max_ring_ratio; }, 0.0, 1e6, "",
           "... holds at most this many window points per cluster point");
    t.integer("ring_skip_candidates", [](O& o) -> int& { return o.ring_skip_candidates; }, 0, 1000, "clusters",
              "up to this many other clusters in the ring that pass the scan, extent and RCS gates are left out "
              "of it (a second reflector beside one); more, and it counts them all (a row of strong scatterers)");
    t.real("max_blocked_views", [](O& o) -> double& { return o.max_blocked_views; }, 0.0, 1.0, "",
           "a cluster with more than this fraction of its judged lines of sight blocked is behind a surface "
           "(a mirror image); 1: gate off");
    t.real("sight_tolerance", [](O& o) -> double& { return o.sight_tolerance; }, 0.0, 10.0, "m",
           "window points this near a line of sight block it", false, true);
    t.real("sight_margin", [](O& o) -> double& { return o.sight_margin; }, 0.0, 100.0, "m",
           "a line of sight starts and ends this far from the viewpoint and the centroid");
    t.integer("sight_min_points", [](O& o) -> int& { return o.sight_min_points; }, 1, 1000000, "points",
              "window points that block a line of sight");
    t.real("sight_min_rcs", [](O& o) -> double& { return o.sight_min_rcs; }, -100.0, 100.0, "dBsm",
           "only window points of at least this RCS block a line of sight (weak clutter such as snow does not)");
    t.integer("sight_views", [](O& o) -> int& { return o.sight_views; }, 1, 10000, "scans",
              "at most this many of a cluster's scans (evenly spread) have their line of sight judged");
    t.real("association_distance", [](O& o) -> double& { return o.association_distance; }, 0.0, 100.0, "m",
           "a cluster this near a landmark updates it, else starts one", false, true);
    t.integer("min_observations", [](O& o) -> int& { return o.min_observations; }, 1, 1000000, "clusters",
              "accepted clusters before a landmark is reported");
    return t;
  }();
  return t;
}

void LandmarkOptions::validate() const {
  table().checkBounds(*this, "landmarks.");
  if (min_cycles > window)
    throw OptionError("landmarks.min_cycles: " + std::to_string(min_cycles) + " is more than window (" +
                      std::to_string(window) + " scans)");
  if (ring_outer < ring_inner)
    throw OptionError("landmarks.ring_outer: " + std::to_string(ring_outer) + " m is less than ring_inner (" +
                      std::to_string(ring_inner) + " m)");
}

const char* clusterVerdictName(ClusterInfo::Verdict v) {
  switch (v) {
    case ClusterInfo::Verdict::kFewCycles: return "few_cycles";
    case ClusterInfo::Verdict::kExtent: return "extent";
    case ClusterInfo::Verdict::kWeak: return "weak";
    case ClusterInfo::Verdict::kCrowded: return "crowded";
    case ClusterInfo::Verdict::kBehindSurface: return "behind_surface";
    case ClusterInfo::Verdict::kAccepted: return "accepted";
  }
  return "?";
}

LandmarkDetector::LandmarkDetector(const LandmarkOptions& o) : o_(o) { o_.validate(); }

void LandmarkDetector::addScan(Time stamp, const std::vector<LandmarkInput>& points,
                               const std::optional<Point2D>& viewpoint) {
  ++stats_.scans;
  std::vector<Pt> all;
  all.reserve(points.size());
  for (const auto& p : points) {
    ++stats_.points;
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.rcs);
    if (finite) all.push_back({p.x, p.y, p.rcs, scan_index_});
    if (!finite || p.rcs < o_.min_point_rcs) ++stats_.points_weak;
  }
  ++scan_index_;
  all_.push_back(std::move(all));
  views_.push_back(viewpoint && std::isfinite(viewpoint->x) && std::isfinite(viewpoint->y) ? viewpoint
                                                                                          : std::nullopt);
  while (all_.size() > static_cast<size_t>(o_.window)) {
    all_.pop_front();
    views_.pop_front();
  }
  last_stamp_ = stamp;
  dirty_ = true;
  if (stats_.scans % static_cast<uint64_t>(o_.cluster_every) == 0) cluster();
}

void LandmarkDetector::flush() {
  if (dirty_) cluster();
}

namespace {
// A landmark's mean, covariance (the spread of its observations' centroids, floored at (2 cm)^2) and RCS.
void summarise(Landmark& l, const std::vector<LandmarkObservation>& obs) {
  double m[5] = {0, 0, 0, 0, 0}, rcs = 0;
  uint64_t points = 0;
  l.first_seen = obs.empty() ? 0 : obs.front().stamp;
  l.last_seen = l.first_seen;
  for (const auto& o : obs) {
    m[0] += o.x;
    m[1] += o.y;
    m[2] += o.x * o.x;
    m[3] += o.x * o.y;
    m[4] += o.y * o.y;
    rcs += o.rcs_sum;
    points += o.points;
    l.first_seen = std::min(l.first_seen, o.stamp);
    l.last_seen = std::max(l.last_seen, o.stamp);
  }
  const double k = static_cast<double>(obs.size());
  l.observations = static_cast<int>(obs.size());
  l.points = points;
  if (obs.empty()) return;
  l.x = m[0] / k;
  l.y = m[1] / k;
  l.rcs = points ? rcs / static_cast<double>(points) : 0.0;
  constexpr double kFloor = 0.02 * 0.02;
  l.cov[0] = std::max(m[2] / k - l.x * l.x, 0.0) + kFloor;
  l.cov[1] = m[3] / k - l.x * l.y;
  l.cov[2] = std::max(m[4] / k - l.y * l.y, 0.0) + kFloor;
}

// The sight gate: info.views and info.blocked over up to sight_views of `scans` (scan indices; views holds
// the viewpoints of the window's scans, the first of which has index `first`).
void judgeSight(const LandmarkOptions& o, const pcl::KdTreeFLANN<pcl::PointXYZ>& plane_tree,
                const std::vector<float>& plane_rcs, const std::vector<uint32_t>& scans,
                const std::deque<std::optional<Point2D>>& views, uint32_t first, ClusterInfo& info) {
  const size_t n = scans.size();
  const size_t k = std::min(n, static_cast<size_t>(o.sight_views));
  std::vector<int> idx;
  std::vector<float> d2;
  std::set<int> hit;
  for (size_t j = 0; j < k; ++j) {
    const uint32_t s = scans[k == 1 ? n / 2 : j * (n - 1) / (k - 1)];
    if (s < first || s - first >= views.size()) continue;
    const std::optional<Point2D>& v = views[s - first];
    if (!v) continue;
    const double dx = info.x - v->x, dy = info.y - v->y, d = std::hypot(dx, dy);
    if (d <= 2.0 * o.sight_margin + o.sight_tolerance) continue;  // too near to judge
    ++info.views;
    hit.clear();
    // Samples one tolerance apart along the segment: a point within 0.87 tolerance of it is always found.
    const double step = o.sight_tolerance;
    for (double t = o.sight_margin; t <= d - o.sight_margin; t += step) {
      const pcl::PointXYZ q(static_cast<float>(v->x + dx * t / d), static_cast<float>(v->y + dy * t / d), 0.0f);
      const int m = plane_tree.radiusSearch(q, o.sight_tolerance, idx, d2);
      for (int i = 0; i < m; ++i)
        if (plane_rcs[static_cast<size_t>(idx[static_cast<size_t>(i)])] >= o.sight_min_rcs)
          hit.insert(idx[static_cast<size_t>(i)]);
      if (hit.size() >= static_cast<size_t>(o.sight_min_points)) break;
    }
    if (hit.size() >= static_cast<size_t>(o.sight_min_points)) ++info.blocked;
  }
}
}  // namespace

void LandmarkDetector::cluster() {
  dirty_ = false;
  ++stats_.clusterings;
  last_clusters_.clear();
  // Every finite window point in the plane (the isolation ring), and those at or above min_point_rcs
  // (clustered), each with its index among the first.
  pcl::PointCloud<pcl::PointXYZ>::Ptr plane(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<Pt> pts;
  std::vector<int> plane_of;
  std::vector<float> plane_rcs;
  for (const auto& s : all_)
    for (const auto& p : s) {
      if (p.rcs >= o_.min_point_rcs) {
        pts.push_back(p);
        plane_of.push_back(static_cast<int>(plane->size()));
      }
      plane->push_back(pcl::PointXYZ(p.x, p.y, 0.0f));
      plane_rcs.push_back(p.rcs);
    }
  if (pts.empty()) return;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(pts.size());
  for (const auto& p : pts)
    cloud->push_back(pcl::PointXYZ(p.x, p.y, static_cast<float>(o_.rcs_scale * p.rcs)));
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ece;
  ece.setClusterTolerance(o_.cluster_tolerance);
  ece.setMinClusterSize(1);  // the small ones are counted here, not dropped unseen
  ece.setMaxClusterSize(std::numeric_limits<int>::max());
  ece.setSearchMethod(tree);
  ece.setInputCloud(cloud);
  ece.extract(clusters);

  // First the gates that need only the cluster itself.
  using V = ClusterInfo::Verdict;
  const uint32_t first_scan = scan_index_ - static_cast<uint32_t>(views_.size());  // index of views_[0]
  std::vector<ClusterInfo> infos(clusters.size());
  std::vector<double> rcs_sums(clusters.size(), 0.0);
  std::vector<std::vector<uint32_t>> cluster_scans(clusters.size());  // distinct scans, ascending
  std::vector<int> owner(plane->size(), -1);  // per plane point: the candidate cluster it belongs to
  for (size_t ci = 0; ci < clusters.size(); ++ci) {
    const auto& c = clusters[ci];
    ++stats_.clusters;
    const size_t n = c.indices.size();
    ClusterInfo& info = infos[ci];
    info.points = n;
    if (n < static_cast<size_t>(o_.min_points)) continue;
    std::set<uint32_t> scans;
    double sx = 0, sy = 0, sr = 0, srr = 0;
    for (int i : c.indices) {
      const Pt& p = pts[static_cast<size_t>(i)];
      scans.insert(p.scan);
      sx += p.x;
      sy += p.y;
      sr += p.rcs;
      srr += static_cast<double>(p.rcs) * p.rcs;
    }
    rcs_sums[ci] = sr;
    cluster_scans[ci].assign(scans.begin(), scans.end());
    info.cycles = scans.size();
    info.x = sx / n;
    info.y = sy / n;
    info.rcs = sr / n;
    info.rcs_sd = std::sqrt(std::max(srr / n - info.rcs * info.rcs, 0.0));
    double ss = 0;
    for (int i : c.indices) {
      const Pt& p = pts[static_cast<size_t>(i)];
      ss += (p.x - info.x) * (p.x - info.x) + (p.y - info.y) * (p.y - info.y);
    }
    info.extent = std::sqrt(ss / n);
    // The mean range from the vehicle over the cluster's scans with a viewpoint.
    double range_sum = 0;
    size_t ranged = 0;
    for (uint32_t sc : cluster_scans[ci])
      if (sc >= first_scan && sc - first_scan < views_.size() && views_[sc - first_scan]) {
        range_sum += std::hypot(views_[sc - first_scan]->x - info.x, views_[sc - first_scan]->y - info.y);
        ++ranged;
      }
    if (ranged) info.range = range_sum / static_cast<double>(ranged);
    const double allowed_extent =
        std::isfinite(info.range) ? std::max(o_.max_extent, o_.extent_per_metre * info.range) : o_.max_extent;
    if (info.cycles < static_cast<size_t>(o_.min_cycles))
      info.verdict = V::kFewCycles;
    else if (info.extent > allowed_extent)
      info.verdict = V::kExtent;
    else if (info.rcs < o_.min_mean_rcs)
      info.verdict = V::kWeak;
    if (info.verdict == V::kAccepted)
      for (int i : c.indices) owner[static_cast<size_t>(plane_of[static_cast<size_t>(i)])] = static_cast<int>(ci);
  }

  pcl::KdTreeFLANN<pcl::PointXYZ> plane_tree;
  plane_tree.setInputCloud(plane);
  std::vector<int> idx;
  std::vector<float> d2;
  const double r_in2 = o_.ring_inner * o_.ring_inner;
  for (size_t ci = 0; ci < clusters.size(); ++ci) {
    ClusterInfo info = infos[ci];
    const size_t n = info.points;
    if (n < static_cast<size_t>(o_.min_points)) {
      ++stats_.rejected_few_points;
      continue;
    }
    const double cx = info.x, cy = info.y;
    const size_t within_outer = static_cast<size_t>(
        plane_tree.radiusSearch(pcl::PointXYZ(static_cast<float>(cx), static_cast<float>(cy), 0.0f), o_.ring_outer,
                                idx, d2));
    // The ring's points; those of other candidate clusters by cluster.
    double ring_rcs = 0;
    std::map<int, std::pair<size_t, double>> others;  // candidate cluster -> its ring points, their RCS sum
    for (size_t k = 0; k < within_outer; ++k) {
      if (d2[k] <= r_in2) continue;
      const size_t j = static_cast<size_t>(idx[k]);
      ++info.ring;
      ring_rcs += plane_rcs[j];
      if (owner[j] >= 0 && owner[j] != static_cast<int>(ci)) {
        auto& e = others[owner[j]];
        ++e.first;
        e.second += plane_rcs[j];
      }
    }
    if (!others.empty() && others.size() <= static_cast<size_t>(o_.ring_skip_candidates))
      for (const auto& e : others) {
        info.ring -= e.second.first;
        ring_rcs -= e.second.second;
      }
    info.ring_rcs = info.ring ? ring_rcs / info.ring : -100.0;
    if (info.verdict == V::kAccepted && static_cast<double>(info.ring) > o_.max_ring_ratio * static_cast<double>(n))
      info.verdict = V::kCrowded;
    if (info.verdict == V::kAccepted && o_.max_blocked_views < 1.0) {
      judgeSight(o_, plane_tree, plane_rcs, cluster_scans[ci], views_, first_scan, info);
      if (info.views == 0)
        ++stats_.unjudged_sight;
      else if (static_cast<double>(info.blocked) > o_.max_blocked_views * static_cast<double>(info.views))
        info.verdict = V::kBehindSurface;
    }
    switch (info.verdict) {
      case V::kFewCycles: ++stats_.rejected_few_cycles; break;
      case V::kExtent: ++stats_.rejected_extent; break;
      case V::kWeak: ++stats_.rejected_weak; break;
      case V::kCrowded: ++stats_.rejected_crowded; break;
      case V::kBehindSurface: ++stats_.rejected_behind_surface; break;
      case V::kAccepted: break;
    }
    if (info.verdict != V::kAccepted) {
      last_clusters_.push_back(info);
      continue;
    }
    ++stats_.accepted;
    // The nearest landmark within association_distance (few landmarks: a linear search).
    int best = -1;
    double best_d = o_.association_distance;
    for (size_t k = 0; k < landmarks_.size(); ++k) {
      const double d = std::hypot(landmarks_[k].x - cx, landmarks_[k].y - cy);
      if (d <= best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) {
      ++stats_.created;
      Landmark l;
      l.id = static_cast<int>(landmarks_.size());
      landmarks_.push_back(l);
      observations_.emplace_back();
      best = l.id;
    } else {
      ++stats_.associated;
    }
    info.landmark = best;
    last_clusters_.push_back(info);
    // Its position, covariance and RCS from all its observations, as placedLandmarks() computes them.
    observations_[static_cast<size_t>(best)].push_back({last_stamp_, cx, cy, n, rcs_sums[ci]});
    summarise(landmarks_[static_cast<size_t>(best)], observations_[static_cast<size_t>(best)]);
  }
}

std::vector<Landmark> LandmarkDetector::placedLandmarks(const ObservationPlacer& place) const {
  // Each landmark's observations, placed.
  std::vector<Landmark> placed;
  std::vector<std::vector<LandmarkObservation>> obs;
  for (size_t k = 0; k < landmarks_.size(); ++k) {
    std::vector<LandmarkObservation> o;
    for (LandmarkObservation ob : observations_[k])
      if (place(ob.stamp, ob.x, ob.y) && std::isfinite(ob.x) && std::isfinite(ob.y)) o.push_back(ob);
    if (o.empty()) continue;
    Landmark l;
    l.id = landmarks_[k].id;
    summarise(l, o);
    placed.push_back(l);
    obs.push_back(std::move(o));
  }
  // Merge landmarks that the placement brought together, lowest id first, until none is within reach.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t a = 0; a < placed.size() && !merged; ++a)
      for (size_t b = a + 1; b < placed.size() && !merged; ++b)
        if (std::hypot(placed[a].x - placed[b].x, placed[a].y - placed[b].y) <= o_.association_distance) {
          obs[a].insert(obs[a].end(), obs[b].begin(), obs[b].end());
          std::sort(obs[a].begin(), obs[a].end(),
                    [](const LandmarkObservation& p, const LandmarkObservation& q) { return p.stamp < q.stamp; });
          summarise(placed[a], obs[a]);
          placed.erase(placed.begin() + static_cast<std::ptrdiff_t>(b));
          obs.erase(obs.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  std::vector<Landmark> out;
  for (const auto& l : placed)
    if (l.observations >= o_.min_observations) out.push_back(l);
  return out;
}

std::vector<Landmark> LandmarkDetector::landmarks() const {
  std::vector<Landmark> out;
  for (const auto& l : landmarks_)
    if (l.observations >= o_.min_observations) out.push_back(l);
  return out;
}

}  // namespace radar_slam
