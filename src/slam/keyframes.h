// Shared pieces of our deciders (internal to src/slam): per-node point
// clouds ("keyframes": the scans between two nodes, placed by odometry), the
// submaps built from them at the graph's current poses, and ICP with a fit
// measure of our own (inlier fraction and RMS, not MRPT's "goodness" alone).
#pragma once

#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPosePDFGaussianInf.h>

#include <map>
#include <vector>

#include "line_map.h"

namespace radar_slam {
namespace slam {

using Graph2D = mrpt::graphs::CNetworkOfPoses2DInf;
using NodeId = mrpt::graphs::TNodeID;

class Keyframes {
 public:
  // A scan measured after moving `odom_increment` since the previous one.
  void addScan(const mrpt::obs::CObservation2DRangeScan* scan, const mrpt::poses::CPose2D& odom_increment);
  // Closes the points gathered since the last keyframe as node `id`'s cloud,
  // in the frame of the latest scan (which is the node's); with scans > 0,
  // only the latest `scans` scans form the cloud (less odometry distortion).
  void close(NodeId id, size_t scans = 0);
  // Odometry since the last closed keyframe.
  const mrpt::poses::CPose2D& sinceLast() const { return since_; }
  // Scans added since the last closed keyframe.
  size_t scansSinceLast() const { return scans_since_; }
  // The points of the latest `scans` scans in the latest scan's frame.
  void recentScans(size_t scans, std::vector<XY>* out) const;
  // How many of the latest scans were measured less than `seconds` before the
  // latest one (at least 1 once a scan is in; at most the scans kept).
  size_t scansWithin(double seconds) const;
  bool has(NodeId id) const { return clouds_.count(id) > 0; }
  const std::vector<XY>& cloud(NodeId id) const { return clouds_.at(id); }
  size_t size() const { return clouds_.size(); }
  // The union of the clouds of `ids` (those present) in the frame of node
  // `frame`, placed at the graph's current poses.
  void submap(const Graph2D& g, const std::vector<NodeId>& ids, NodeId frame, std::vector<XY>* out) const;
  // The same as a reference for matching (normals not set).
  void submap(const Graph2D& g, const std::vector<NodeId>& ids, NodeId frame, LineMap* out) const;
  // Drops the clouds of the nodes before `id` (for a decider that never
  // looks further back).
  void forgetBefore(NodeId id);

 private:
  std::map<NodeId, std::vector<XY>> clouds_;  // in each node's frame
  std::vector<XY> pending_;  // in the frame of the last keyframe
  struct Recent {
    mrpt::poses::CPose2D since;  // pose in the last keyframe's frame when measured
    double t = 0.0;              // s, the scan's time
    std::vector<XY> points;      // in its own robot frame
  };
  std::vector<Recent> recent_;   // newest last, at most kRecent
  static constexpr size_t kRecent = 8;
  mrpt::poses::CPose2D since_;
  size_t scans_since_ = 0;
};

// Point-to-line ICP (ours): MRPT's icpClassic matches point to point, which on
// sparse radar samplings of a wall snaps to the sample spacing (several cm of
// bias per match, measured) and converges poorly from offset guesses. Here
// each reference point carries the normal of its local line (PCA of its
// neighbours); the residual of a query point is its distance to that line,
// with a Huber weight; Gauss-Newton over (x, y, yaw), with a shrinking
// correspondence distance, optionally with a Gaussian prior on the pose (the
// odometry increment).
struct MatchOptions {
  double max_dist = 1.0;       // m: first correspondence distance ...
  double min_dist = 0.3;       // m: ... shrinking to this
  int iterations = 30;
  double huber = 0.15;         // m
  double sigma = 0.1;          // m: point-to-line noise
  int normal_neighbours = 6;
  double normal_radius = 0.8;  // m: neighbours farther away are not used for the normal
  double inlier_distance = 0.3;  // m: for the fit measure
  // match_iterations in [1, 1000] and match_normal_neighbours in [3, 100]
  // (a line needs 3 points), the distances above 0 and min_dist at most
  // max_dist; refused by name (ini_values.h) otherwise.
  void load(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section,
            const std::string& prefix);
};

struct IcpFit {
  mrpt::poses::CPose2D pose;   // the query's frame in the reference's
  double inlier_fraction = 0;  // query points within inlier_distance of a reference line
  double rms = 0;              // m, over the inliers
  size_t query_points = 0;
  size_t inliers = 0;
  int iterations = 0;
  // Information of the data term alone (sum of J^T W J / sigma^2) and its
  // smallest eigenvalue relative to the largest translational one: ~0 when a
  // direction is unconstrained (a single wall).
  mrpt::math::CMatrixDouble33 information;
  double conditioning = 0;
};

struct PosePrior {
  mrpt::poses::CPose2D mean;
  mrpt::math::CMatrixDouble33 information;
};

// `ref` must be indexed (LineMap::index) and carry its normals.
IcpFit matchPointToLine(const LineMap& ref, const std::vector<XY>& query, const mrpt::poses::CPose2D& guess,
                        const MatchOptions& options, const PosePrior* prior = nullptr);

// The fraction of `query` points that are inliers (as IcpFit::inlier_fraction
// counts them) at `pose`, without matching; of every `stride`-th point only.
double inlierFractionAt(const LineMap& ref, const std::vector<XY>& query, const mrpt::poses::CPose2D& pose,
                        double inlier_distance, size_t stride = 1);
// What a fit at `pose` would count by chance: the mean inlier fraction with
// the query moved by +-shift along the reference's x and y axes. Where the
// inliers are structure the shifted query misses it; where they are clutter
// (snow, open space) about as many points find a neighbour anywhere. Taken
// over at most about `max_points` evenly strided query points per shift (a
// fraction of ~128 points is good to ~0.02 in the mean of four; all of a
// closure's ~600 cost as much again as the match's own final count, 4x over).
double chanceInlierFraction(const LineMap& ref, const std::vector<XY>& query, const mrpt::poses::CPose2D& pose,
                            double shift, double inlier_distance, size_t max_points = 128);

mrpt::poses::CPosePDFGaussianInf makeEdge(const mrpt::poses::CPose2D& mean, double sigma_xy, double sigma_yaw);
// An edge whose covariance is inflation · information⁻¹ plus a floor
// (sigma_xy², sigma_xy², sigma_yaw²): weak directions stay weak.
mrpt::poses::CPosePDFGaussianInf edgeFromInformation(const mrpt::poses::CPose2D& mean,
                                                     const mrpt::math::CMatrixDouble33& information, double inflation,
                                                     double floor_xy, double floor_yaw);

// The odometry increment carried by an action, identity when there is none.
mrpt::poses::CPose2D odometryIncrement(const mrpt::obs::CActionCollection::Ptr& action);

// Odometry edge uncertainty from a drift model over `dist` metres travelled.
struct OdometryNoise {
  double xy_rel = 0.02;            // sigma per metre travelled
  double xy_min = 0.01;            // m
  double yaw_per_sqrt_m = 0.0087;  // rad per sqrt(m) (0.5 deg)
  double yaw_min = 0.002;          // rad
  double yaw_per_rad = 0.0;        // rad per rad turned (a gyro's scale error)
  // xy_min and yaw_min above 0 (the floor of a zero-length edge's sigma),
  // the rest in ranges as readReal; refused by name otherwise.
  void load(const mrpt::config::CConfigFileBase& c, const std::string& fname, const std::string& section);
  mrpt::poses::CPosePDFGaussianInf edge(const mrpt::poses::CPose2D& mean, double dist) const;
};

}  // namespace slam
}  // namespace radar_slam
