#include "radar_slam/ghost/behind_surface_filter.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

namespace radar_slam {

const OptionTable<BehindSurfaceOptions>& BehindSurfaceOptions::table() {
  using O = BehindSurfaceOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.flag("enabled", [](O& o) -> bool& { return o.enabled; },
           "drop detections that lie behind a mapped surface along their ray");
    t.choice<GhostMapSource>("map_source", [](O& o) -> GhostMapSource& { return o.map_source; },
                             {{"detections", GhostMapSource::kDetections}, {"ddaf_points", GhostMapSource::kDdafPoints}},
                             "the map: the kept detections (the DDAF buffer's content) or DDAF's beam points");
    t.real("map_window", [](O& o) -> double& { return o.map_window; }, 0.0, 3600.0, "s",
           "DDAF points older than this leave the map", false, true);
    t.real("voxel", [](O& o) -> double& { return o.voxel; }, 0.0, 10.0, "m", "map voxel size", false, true);
    t.integer("min_hits", [](O& o) -> int& { return o.min_hits; }, 1, 1000000, "points",
              "DDAF points a voxel needs to be a surface");
    t.real("lateral_tolerance", [](O& o) -> double& { return o.lateral_tolerance; }, 0.0, 10.0, "m",
           "a surface this near the ray blocks it", false, true);
    t.real("margin", [](O& o) -> double& { return o.margin; }, 0.0, 100.0, "m",
           "... when at least this much nearer than the detection");
    t.real("min_range", [](O& o) -> double& { return o.min_range; }, 0.0, 100.0, "m",
           "surfaces nearer to the unit are ignored");
    t.real("crossing_width", [](O& o) -> double& { return o.crossing_width; }, 0.0, 10.0, "m",
           "a blocking surface must cross the ray: map points within this of the blocking point ...");
    t.real("crossing_offset", [](O& o) -> double& { return o.crossing_offset; }, 0.0, 10.0, "m",
           "... on both sides of the ray, at least this far from it (0: no crossing test)");
    t.real("shadow_angle", [](O& o) -> double& { return o.shadow_angle; }, 0.0, 30.0, "deg",
           "the rays this far beside the detection's, both sides, must be blocked too (0: its own ray only)");
    t.integer("shadow_rays", [](O& o) -> int& { return o.shadow_rays; }, 1, 20, "rays",
              "rays per side, evenly spread out to shadow_angle");
    t.integer("min_support", [](O& o) -> int& { return o.min_support; }, 1, 1000, "voxels",
              "surface voxels on the ray that make a detection a ghost");
    t.integer("rebuild_every", [](O& o) -> int& { return o.rebuild_every; }, 1, 100000, "clouds",
              "clouds between rebuilds of the map's kd-tree");
    return t;
  }();
  return t;
}

void BehindSurfaceOptions::validate() const { table().checkBounds(*this, "ghost."); }

struct BehindSurfaceFilter::Index {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  bool ready = false;
  std::vector<int> idx;
  std::vector<float> d2;
};

BehindSurfaceFilter::BehindSurfaceFilter(const std::vector<Mount>& mounts, const BehindSurfaceOptions& o)
    : mounts_(mounts), o_(o), index_(std::make_unique<Index>()) {
  o_.validate();
  if (o_.shadow_angle > 0.0)
    for (int k = 1; k <= o_.shadow_rays; ++k) {
      const double a = deg2rad(o_.shadow_angle) * k / o_.shadow_rays;
      shadow_turns_.push_back({std::cos(a), std::sin(a)});
    }
}

BehindSurfaceFilter::~BehindSurfaceFilter() = default;

void BehindSurfaceFilter::addMapPoints(Time stamp, const std::vector<Point2D>& pts) {
  newest_ = std::max(newest_, stamp);
  for (const auto& p : pts) {
    // The cell indices must be finite and fit in 32 bits (a NaN or an absurd coordinate is refused, counted).
    const double cx = std::floor(p.x / o_.voxel), cy = std::floor(p.y / o_.voxel);
    if (!(std::fabs(cx) < 2147483647.0) || !(std::fabs(cy) < 2147483647.0)) {
      ++stats_.map_points_refused;
      continue;
    }
    const auto ix = static_cast<uint32_t>(static_cast<int32_t>(cx));
    const auto iy = static_cast<uint32_t>(static_cast<int32_t>(cy));
    Voxel& v = voxels_[(static_cast<uint64_t>(ix) << 32) | iy];
    v.sx += p.x;
    v.sy += p.y;
    ++v.hits;
    v.last = stamp;
  }
}

void BehindSurfaceFilter::rebuild(Time now) {
  ++stats_.rebuilds;
  index_->cloud->clear();
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    if (now - it->second.last > o_.map_window) {
      it = voxels_.erase(it);
      continue;
    }
    const Voxel& v = it->second;
    if (v.hits >= o_.min_hits)
      index_->cloud->push_back(pcl::PointXYZ(static_cast<float>(v.sx / v.hits), static_cast<float>(v.sy / v.hits), 0.f));
    ++it;
  }
  stats_.map_points = index_->cloud->size();
  index_->ready = !index_->cloud->empty();
  if (index_->ready) index_->tree.setInputCloud(index_->cloud);
}

bool BehindSurfaceFilter::behind(double sx, double sy, double px, double py) {
  const double dx = px - sx, dy = py - sy;
  const double len = std::hypot(dx, dy);
  const double end = len - o_.margin;
  if (!(end > o_.min_range)) return false;
  const double ux = dx / len, uy = dy / len;
  if (!blocked(sx, sy, ux, uy, end)) return false;
  // The detection's azimuth is uncertain: the rays beside it, on both sides, must be blocked as well.
  for (const auto& turn : shadow_turns_) {
    const double ca = turn.first, sa = turn.second;
    if (!blocked(sx, sy, ca * ux - sa * uy, sa * ux + ca * uy, end)) return false;
    if (!blocked(sx, sy, ca * ux + sa * uy, -sa * ux + ca * uy, end)) return false;
  }
  return true;
}

bool BehindSurfaceFilter::blocked(double sx, double sy, double ux, double uy, double end) {
  const double step = o_.lateral_tolerance;  // query spheres of that radius overlap along the ray
  int support = 0;
  for (double d = o_.min_range; d <= end; d += step) {
    const pcl::PointXYZ q(static_cast<float>(sx + ux * d), static_cast<float>(sy + uy * d), 0.f);
    const int n = index_->tree.radiusSearch(q, o_.lateral_tolerance, index_->idx, index_->d2,
                                            static_cast<unsigned>(o_.min_support));
    if (n > 0 && o_.crossing_offset > 0.0) {
      // Only a surface that crosses the ray blocks it: map points on both sides.
      const int m = index_->tree.radiusSearch(q, o_.crossing_width, index_->idx, index_->d2);
      bool left = false, right = false;
      for (int k = 0; k < m && !(left && right); ++k) {
        const auto& v = index_->cloud->points[static_cast<size_t>(index_->idx[static_cast<size_t>(k)])];
        const double lat = ux * (v.y - sy) - uy * (v.x - sx);
        left = left || lat > o_.crossing_offset;
        right = right || lat < -o_.crossing_offset;
      }
      if (!(left && right)) continue;
    }
    if (n > 0) {
      // A voxel found from two neighbouring query points counts once: skip past it.
      support += n;
      if (support >= o_.min_support) return true;
      d += o_.lateral_tolerance;
    }
  }
  return false;
}

void BehindSurfaceFilter::apply(Cloud& c, const PoseLookup& odom, std::vector<uint8_t>* kept) {
  ++stats_.clouds;
  if (kept) kept->assign(c.points.size(), 1);
  if (++since_rebuild_ >= o_.rebuild_every || !index_->ready) {
    since_rebuild_ = 0;
    rebuild(newest_);
  }
  const bool self_map = o_.map_source == GhostMapSource::kDetections;
  if (!index_->ready && !self_map) {
    stats_.kept_no_map += c.points.size();
    return;
  }
  size_t w = 0;
  std::vector<Point2D> to_map;
  for (size_t i = 0; i < c.points.size(); ++i) {
    const RadarPoint& p = c.points[i];
    bool keep = true;
    Pose2D pose;
    if (p.unit >= mounts_.size()) {
      ++stats_.kept_no_mount;
    } else if (!odom.at(c.stamp + p.t, pose)) {
      ++stats_.kept_no_odometry;
    } else {
      const Mount& m = mounts_[p.unit];
      const Point2D s = transform(pose, m.x, m.y), q = transform(pose, p.x, p.y);
      if (index_->ready && behind(s.x, s.y, q.x, q.y)) {
        keep = false;
        ++stats_.dropped_behind_surface;
      } else {
        if (index_->ready) ++stats_.kept;
        else ++stats_.kept_no_map;
        if (self_map) to_map.push_back(q);
      }
    }
    if (kept) (*kept)[i] = keep;
    if (keep) c.points[w++] = p;
  }
  c.points.resize(w);
  if (self_map) addMapPoints(c.stamp, to_map);
}

}  // namespace radar_slam
