// Geometric ghost rejection, a stage before the converters (after the
// Doppler filter), free of ROS; on PCL's kd-tree. The map is, by default,
// DDAF's output: the beam points of the scans of the last map_window seconds
// (odom), merged into voxels; or (map_source detections) the kept detections
// themselves, what the DDAF buffer holds (measured worse: single noisy
// detections make more false surfaces). A raw detection whose ray from its unit passes a mapped surface
// (a voxel with min_hits DDAF points, within lateral_tolerance of the ray,
// at least `margin` nearer than the detection, and whose neighbouring rays
// within +-shadow_angle are blocked the same way on both sides (the detection
// is in the map's shadow with its azimuth uncertainty: one seen just past a
// nearer object's edge has a free side) lies behind that surface: the
// mirror image of an object seen via a wall, or a vehicle-wall multi-bounce
// return at 2R, 3R. It is dropped and counted.
//
// Every point is counted: kept, dropped behind a surface, or kept unjudged
// (no odometry at its time, no mount for its unit, or no map yet).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "radar_slam/cloud.h"
#include "radar_slam/conventions.h"
#include "radar_slam/geometry.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

// What the stage's map is made of: the DDAF scans' beam points ("ddaf_points"),
// or the kept detections themselves ("detections": the DDAF buffer's content, in odom).
enum class GhostMapSource { kDdafPoints, kDetections };

struct BehindSurfaceOptions {
  bool enabled = false;            // the stage runs at all
  GhostMapSource map_source = GhostMapSource::kDdafPoints;  // key "map_source": ddaf_points or detections
  double map_window = 3.0;         // s: DDAF points older than this leave the map
  double voxel = 0.1;              // m: map points are merged into voxels of this size
  int min_hits = 2;                // DDAF points a voxel needs to be a surface
  double lateral_tolerance = 0.2;  // m: a surface this near the ray blocks it
  double margin = 0.8;             // m: ... when at least this much nearer than the detection
  double min_range = 0.5;          // m: surfaces nearer to the unit than this are ignored
  double crossing_width = 0.4;     // m: a blocking surface must cross the ray: map points within this of the
  double crossing_offset = 0.0;    // m: blocking point on both sides of the ray, at least this far from it
                                   //    (0: no crossing test, the default: the shadow test below replaces it;
                                   //    it refused oblique walls, whose points near the ray are all on one side)
  double shadow_angle = 7.0;       // deg: the rays at +-k/n of this beside the detection's (k = 1..n, n = shadow_rays)
  int shadow_rays = 3;             //    must be blocked as well: the detection is in the map's shadow with its
                                   //    azimuth uncertainty (shadow_angle 0: its own ray only). A detection seen
                                   //    just past a nearer object's edge has one side free; a mirror image
                                   //    behind a wall, however oblique, has both sides blocked.
  int min_support = 1;             // surface voxels on the ray that make a detection a ghost
  int rebuild_every = 10;          // clouds between rebuilds of the kd-tree

  // The keys of `radar_slam_offline --set ghost.KEY`.
  static const OptionTable<BehindSurfaceOptions>& table();
  void validate() const;  // throws OptionError naming the option
};

struct BehindSurfaceStats {
  uint64_t clouds = 0, kept = 0, dropped_behind_surface = 0;
  uint64_t kept_no_map = 0, kept_no_odometry = 0, kept_no_mount = 0;
  uint64_t map_points = 0, rebuilds = 0;
  uint64_t map_points_refused = 0;  // NaN/Inf or beyond the voxel grid's 32-bit cells: not mapped
};

class BehindSurfaceFilter {
 public:
  BehindSurfaceFilter(const std::vector<Mount>& mounts, const BehindSurfaceOptions& o);
  ~BehindSurfaceFilter();

  // Removes the detections behind a mapped surface from `c` (order kept);
  // `kept` (optional) gets one flag per input point.
  void apply(Cloud& c, const PoseLookup& odom, std::vector<uint8_t>* kept = nullptr);
  // Adds a DDAF scan's beam points (odom) at `stamp` to the map.
  void addMapPoints(Time stamp, const std::vector<Point2D>& odom_points);

  const BehindSurfaceStats& stats() const { return stats_; }
  const BehindSurfaceOptions& options() const { return o_; }

 private:
  struct Voxel {
    double sx = 0, sy = 0;
    int hits = 0;
    Time last = 0;
  };
  struct Index;  // the kd-tree (PCL), behind a pimpl
  void rebuild(Time now);
  bool behind(double sx, double sy, double px, double py);
  // A surface voxel on the ray from (sx, sy) along the unit vector (ux, uy), from min_range to `end`.
  bool blocked(double sx, double sy, double ux, double uy, double end);

  std::vector<Mount> mounts_;
  BehindSurfaceOptions o_;
  std::vector<std::pair<double, double>> shadow_turns_;  // cos, sin of each shadow ray's angle (from the options)
  std::unordered_map<uint64_t, Voxel> voxels_;  // key: 32-bit cell x, 32-bit cell y
  std::unique_ptr<Index> index_;
  int since_rebuild_ = 0;
  Time newest_ = 0;
  BehindSurfaceStats stats_;
};

}  // namespace radar_slam
