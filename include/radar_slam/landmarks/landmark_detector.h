// Corner-reflector landmarks from DDAF points, free of ROS (PCL's kd-tree and
// Euclidean clustering; thesis §6.2.1: a reflector is told from a car or a
// column by its cluster, not by the RCS of single detections).
//
// The DDAF points of the last `window` scans (odom or map frame) are
// clustered every `cluster_every` scans in (x, y, rcs_scale * RCS): two points
// are neighbours when that 3-D distance is at most `cluster_tolerance`, so a
// strong reflector does not join the weaker wall or car points beside it. A
// cluster is a reflector when it is seen in at least `min_cycles` distinct
// scans (time consistency), is compact (RMS radius <= max_extent) and strong
// (mean RCS >= min_mean_rcs) and isolated: the ring ring_inner..ring_outer
// around its centroid holds at most max_ring_ratio points (of the whole window,
// weak ones too) per cluster point, which a car's or a wall's scattering
// centres do not leave empty. The ring leaves out the points of up to
// ring_skip_candidates other clusters that pass the scan, extent and RCS
// gates themselves: a second reflector 0.8 m away is not clutter, a row of
// strong scatterers (a car side, a corrugated wall) is. A cluster can also be refused as behind a
// surface (a mirror image seen via a wall): for up to sight_views of the scans that saw it, the segment
// from that scan's viewpoint (the vehicle, when the caller gives it) to the centroid, short by
// sight_margin at both ends, is blocked when sight_min_points window points of at least sight_min_rcs
// lie within sight_tolerance of it; more than max_blocked_views of the judged views blocked and the cluster is refused (1: off).
// Accepted clusters are associated with the
// nearest landmark within association_distance (its position: the mean of its
// accepted clusters' centroids) or start a new one. Every cluster is counted
// by what happened to it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "radar_slam/conventions.h"
#include "radar_slam/geometry.h"
#include "radar_slam/options_table.h"

namespace radar_slam {

struct LandmarkOptions {
  int window = 40;                     // scans whose points are clustered together
  int cluster_every = 5;               // scans between clusterings
  double cluster_tolerance = 0.2;      // m, neighbour distance in (x, y, rcs_scale * RCS)
  double rcs_scale = 0.02;             // m per dB: the RCS axis of the clustering metric
  double min_point_rcs = 0.0;          // dBsm: weaker points are not clustered at all
  int min_points = 40;                 // points a cluster needs
  int min_cycles = 10;                 // distinct scans a cluster needs (time consistency)
  double max_extent = 0.2;            // m, RMS distance of a cluster's points from its centroid ...
  double extent_per_metre = 0.0;      // ... or this much per m of the cluster's mean range from the vehicle,
                                      // when more (cross-range error grows with range; 0: off)
  double min_mean_rcs = 12.0;         // dBsm, mean RCS a cluster needs
  double ring_inner = 0.3;             // m: the ring around a cluster's centroid ...
  double ring_outer = 1.0;             // m: ... out to here, over all window points (weak ones too) ...
  double max_ring_ratio = 0.4;         // ... may hold at most this many points per cluster point (isolation)
  int ring_skip_candidates = 1;        // up to this many other clusters in the ring that pass the scan,
                                       // extent and RCS gates are left out of it (a second reflector
                                       // beside one); more, and the ring counts them all (a row of
                                       // strong scatterers is clutter)
  double max_blocked_views = 0.6;      // fraction of a cluster's judged views that may be blocked (1: gate off)
  double sight_tolerance = 0.15;       // m: window points this near the line of sight block it ...
  double sight_margin = 0.5;           // m: ... except within this of the viewpoint and of the centroid
  int sight_min_points = 3;            // points that block a view ...
  double sight_min_rcs = 0.0;          // dBsm: ... counting only those of at least this RCS (weak clutter: no)
  int sight_views = 8;                 // at most this many of a cluster's scans are judged (evenly spread)
  double association_distance = 0.5;   // m, a cluster within this of a landmark updates it
  int min_observations = 7;            // accepted clusters before a landmark is reported (7 clusterings
                                       // 5 scans apart: 2.5 s at the 72 ms cycle)

  // The keys of `--set landmarks.KEY` and the radar_landmarks node's parameters.
  static const OptionTable<LandmarkOptions>& table();
  // Throws OptionError naming the first option out of bounds.
  void validate() const;
};

// One DDAF point: odom/map frame, RCS of its beam.
struct LandmarkInput {
  float x = 0, y = 0;  // m
  float rcs = 0;       // dBsm
};

struct Landmark {
  int id = 0;
  double x = 0, y = 0;                 // m: mean of the accepted clusters' centroids
  std::array<double, 3> cov{{0, 0, 0}};  // m^2: xx, xy, yy of that mean (spread / observations, floored)
  double rcs = 0;                      // dBsm, mean RCS of its points
  int observations = 0;                // accepted clusters
  uint64_t points = 0;                 // points of those clusters
  Time first_seen = 0, last_seen = 0;  // stamps of the scans that closed the first and last cluster
};

// One accepted cluster of a landmark, in the input frame, kept so that the landmark can be placed again
// when a better estimate of the poses comes (SLAM's loop closures).
struct LandmarkObservation {
  Time stamp = 0;          // the scan that closed the clustering
  double x = 0, y = 0;     // m, centroid in the input frame
  uint64_t points = 0;
  double rcs_sum = 0;      // dBsm, summed over the points
};

// Moves a point of the input frame at time t into the output frame; false: no pose there.
using ObservationPlacer = std::function<bool(Time t, double& x, double& y)>;

// What the last clustering found, one entry per cluster of min_points or more.
struct ClusterInfo {
  enum class Verdict { kFewCycles, kExtent, kWeak, kCrowded, kBehindSurface, kAccepted };
  double x = 0, y = 0;    // m, centroid
  size_t points = 0, cycles = 0, ring = 0;
  double extent = 0, rcs = 0, rcs_sd = 0;  // m, dBsm, dB
  double ring_rcs = -100;                  // dBsm, mean RCS of the ring's points (-100: none)
  size_t views = 0, blocked = 0;           // lines of sight judged, and blocked (gate on, isolated clusters only)
  double range = std::nan("");             // m, mean distance from the vehicle over its scans (NaN: no viewpoint)
  Verdict verdict = Verdict::kAccepted;
  int landmark = -1;      // the landmark it updated or started (accepted only)
};
const char* clusterVerdictName(ClusterInfo::Verdict v);

struct LandmarkStats {
  uint64_t scans = 0, points = 0, points_weak = 0;  // points_weak: below min_point_rcs, not clustered
  uint64_t clusterings = 0, clusters = 0;
  uint64_t rejected_few_points = 0;  // below min_points (PCL's extraction drops them; counted as the remainder)
  uint64_t rejected_few_cycles = 0, rejected_extent = 0, rejected_weak = 0, rejected_crowded = 0;
  uint64_t rejected_behind_surface = 0;
  uint64_t unjudged_sight = 0;  // clusters the sight gate could not judge (no viewpoint of their scans, or too near)
  uint64_t accepted = 0, associated = 0, created = 0;
};

class LandmarkDetector {
 public:
  explicit LandmarkDetector(const LandmarkOptions& o);  // throws OptionError

  // One scan's DDAF points at `stamp`. Non-finite points are skipped (counted as weak). `viewpoint`: where
  // the vehicle was, in the points' frame (the sight gate's rays start there; none: this scan's views
  // are not judged).
  void addScan(Time stamp, const std::vector<LandmarkInput>& points,
               const std::optional<Point2D>& viewpoint = std::nullopt);
  // Clusters the current window now (the end of a run).
  void flush();

  // Landmarks with at least min_observations, by id.
  std::vector<Landmark> landmarks() const;
  // The same, each observation placed again by `place` (input frame at its stamp -> output frame;
  // observations it cannot place are left out). Landmarks whose placed means come within
  // association_distance of each other are one (odometry drift can have split one in the input
  // frame): merged into the lower id. Position, covariance and RCS as landmarks() computes them.
  std::vector<Landmark> placedLandmarks(const ObservationPlacer& place) const;
  const std::vector<std::vector<LandmarkObservation>>& observations() const { return observations_; }
  const std::vector<Landmark>& all() const { return landmarks_; }
  const LandmarkStats& stats() const { return stats_; }
  const std::vector<ClusterInfo>& lastClusters() const { return last_clusters_; }
  const LandmarkOptions& options() const { return o_; }

 private:
  struct Pt {
    float x, y, rcs;
    uint32_t scan;
  };
  void cluster();

  LandmarkOptions o_;
  std::deque<std::vector<Pt>> all_;  // the last `window` scans' finite points (those at or above
                                     // min_point_rcs are clustered; all of them make the isolation ring)
  std::deque<std::optional<Point2D>> views_;  // per scan of all_: its viewpoint
  uint32_t scan_index_ = 0;
  Time last_stamp_ = 0;
  bool dirty_ = false;  // scans since the last clustering
  std::vector<Landmark> landmarks_;
  std::vector<std::vector<LandmarkObservation>> observations_;  // per landmark: its accepted clusters
  LandmarkStats stats_;
  std::vector<ClusterInfo> last_clusters_;
};

}  // namespace radar_slam
