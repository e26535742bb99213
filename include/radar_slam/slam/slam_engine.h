// The SLAM engine: MRPT's CGraphSlamEngine<CNetworkOfPoses2DInf> (2D,
// headless), patched where MRPT 2.5.8 falls short (src/slam/radar_graphslam_engine.h), with
// node/edge registration deciders and the optimiser chosen by name. This
// header is MRPT-free (pimpl) so that the ROS glue and the tools compile fast.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/slam/deskew.h"

namespace radar_slam {
namespace slam {

// Start-up errors: one line naming the parameter or the file.
class SlamConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EngineOptions {
  std::string ini_file;               // MRPT .ini with the deciders' and optimiser's sections (required)
  std::string nrd = "CRadarNRD";      // deciders_optimizers/NRD
  std::string erd = "CRadarERD";      // deciders_optimizers/ERD
  std::string gso = "CRadarGSO";      // deciders_optimizers/GSO
  // true reproduces stock MRPT 2.5.8: after every node the poses are rebuilt
  // from a spanning tree of the edges, which overwrites the optimiser's result
  // (upstream #985). false (ours): the optimised poses are the output.
  bool spanning_tree_rebuild = false;
  // A full levmarq optimisation of the graph after each accepted loop closure
  // (CRadarGSO never optimises the whole graph; CLevMarqGSO on its own does
  // after every other closure).
  bool full_optimization_on_loop_closure = true;
  // ... when one of the step's closures disagrees with the graph's poses by
  // more than this (m, rad); one that agrees is left to the optimiser's
  // local update (CRadarGSO: the recent nodes within optimization_distance) and
  // to the final full optimisation. 0: after every accepted closure. On the
  // five-lap garage the closures' disagreement is 4 cm / 0.27 deg (median),
  // 10 cm / 0.73 deg (99 %) once the loop is closed; the defaults keep the
  // full optimisations for the closures that move the graph (a handful).
  double full_optimization_min_residual_xy = 0.1;
  double full_optimization_min_residual_yaw = deg2rad(1.0);  // rad
  // The back end of those whole-graph optimisations (and of finish()'s):
  // "levmarq" (the steps of MRPT 2.5.8's optimize_graph_spa_levmarq on
  // CHOLMOD: its result, faster), "mrpt_levmarq" (MRPT's
  // function itself) or "ceres" (Ceres LM, sparse Cholesky on SuiteSparse).
  // Same cost, no robust kernel in any.
  std::string full_optimizer = "levmarq";
  double map_resolution = 0.05;         // m per cell
  double map_max_insertion_range = 12;  // m: longer beams are not inserted
  double map_margin = 13.0;             // m around the node poses
  // The map is built from every map_scan_decimation-th scan at the SLAM
  // trajectory (more hits per cell than the node scans alone); 0: node scans only.
  int map_scan_decimation = 0;
  bool map_beam_widening = false;       // MRPT's wideningBeamsWithDistance
  double map_update_certainty = 0.8;    // MRPT's maxOccupancyUpdateCertainty (0.5..1) per observation
  // Support: an occupied cell stays occupied only when beam ends of at least
  // map_min_scans of the inserted scans lie within map_support_radius (m) of
  // it (the scan that made it occupied counts); the others become unknown. A
  // wall or car is seen by every scan that passes it, a snow or clutter
  // return by one: in open space, with nothing else in range, DDAF's chosen
  // bin is often a snow return (issue 13). 1: every hit counts (MRPT's map).
  int map_min_scans = 1;
  double map_support_radius = 0.2;
  // CRadarERD's matching threads (lc_match_threads) instead of the .ini's; 0:
  // the .ini's. The matches are judged in the candidates' order after all are
  // done, so the result is the same with any count.
  int lc_match_threads = 0;
  bool mrpt_log = false;                // MRPT's own console log (its engine, deciders, optimiser)
};

// An occupancy grid in the map_server / nav_msgs::OccupancyGrid convention:
// row-major from the cell at the origin (lower left), -1 unknown, 0..100.
struct GridMap {
  double resolution = 0.05;
  double origin_x = 0.0, origin_y = 0.0;  // m, lower-left corner in map
  int width = 0, height = 0;
  std::vector<int8_t> data;
  size_t unsupported_cells = 0;  // occupied on fewer than map_min_scans scans, left unknown
  // The one occupancy convention of data (0..100, -1 unknown), as map.yaml
  // states it to map_server and the evaluator (occupied_thresh 0.65,
  // free_thresh 0.196): a cell is occupied from kOccupied on, free up to kFree.
  static constexpr int kOccupied = 65;
  static constexpr int kFree = 19;
  static bool occupied(int v) { return v >= kOccupied; }
  size_t occupiedCells() const {
    size_t n = 0;
    for (int8_t v : data) n += occupied(v) ? 1 : 0;
    return n;
  }
};

struct EngineStats {
  size_t scans = 0;
  size_t nodes = 0;
  size_t edges = 0;
  size_t loop_closures = 0;  // edges between nodes far apart in the chain
  size_t full_optimizations = 0;  // of the whole graph, by our engine (a GSO's own not counted)
  int lc_match_threads = 0;       // CRadarERD's matching threads in use (0: another edge decider)
  double full_optimization_seconds_total = 0.0, full_optimization_seconds_max = 0.0;  // wall clock
  // full_optimizer ceres: runs solved with the factor kept from the last one
  // (the rest by Ceres from scratch), and factors taken.
  size_t full_optimizations_incremental = 0, full_optimization_factorisations = 0;
  std::map<std::string, size_t> full_optimization_errors;  // refused graphs, by reason
  std::map<std::string, int> edge_types;  // as reported by the edge decider
  // "Say why", per decider of ours (CRadarNRD, CRadarERD): candidate
  // constraints "tried", "accepted" and "rejected_by_GATE" (the first gate
  // that refused it). Empty for MRPT's stock deciders.
  std::map<std::string, std::map<std::string, size_t>> decisions;
  // CRadarNRD's odometry noise in use (the .ini's prior, or the online
  // estimate within its bounds) and the number of matches it rests on.
  double odom_yaw_noise_deg_per_sqrt_m = 0.0;
  double odom_xy_noise_per_m = 0.0;
  size_t odom_noise_samples = 0;
  size_t odom_message_covariance_nodes = 0;  // edges whose yaw sigma the messages' covariance raised
  double odom_scale_error = 0.0;  // the odometry's distance scale error in use (odom_scale_estimate; 0: none)
  size_t odom_scale_samples = 0;
};

class SlamEngine {
 public:
  // Throws SlamConfigError: unreadable .ini, unknown decider or optimiser.
  // The MRPT engine is built with stdin pointed at /dev/null (its
  // constructor calls mrpt::system::pause()).
  explicit SlamEngine(const EngineOptions& options);
  ~SlamEngine();
  SlamEngine(const SlamEngine&) = delete;
  SlamEngine& operator=(const SlamEngine&) = delete;

  // One scan (already deskewed or not) with base_link's odometry pose at its
  // stamp; the odometry increment since the previous scan is fed to MRPT as
  // the action.
  // odom_yaw_variance: the odometry's yaw variance at the stamp (rad^2; < 0:
  // none); CRadarNRD takes its growth since the previous scan.
  void addScan(const UniformScan& scan, const Pose2D& odom_at_stamp, double odom_yaw_variance = -1.0);
  // One line per decision of our deciders since the last call, oldest first
  // (at most 10,000 are kept; `lost` counts those dropped before being taken).
  std::vector<std::string> takeDecisionLog(size_t* lost = nullptr);
  // A final full optimisation (none with CEmptyGSO or the stock behaviour).
  void finish();

  // Every output is in the map frame, which is the odometry frame's origin
  // (DESIGN.md): MRPT's graph starts at the first scan, and its poses are
  // composed with that scan's odometry pose, so a SLAM started after the
  // vehicle moved still puts the map where odom has it.
  std::vector<StampedPose> nodePoses() const;   // base_link in map at each node's scan
  std::vector<StampedPose> trajectory() const;  // base_link in map at every scan
  Pose2D mapToOdom() const;                     // the latest correction
  GridMap map() const;
  EngineStats stats() const;
  // The graph in MRPT's text format (VERTEX2 / EDGE2), as graph-slam reads it;
  // its vertices in the map frame.
  void saveGraph(const std::string& path) const;

  static std::vector<std::string> nodeDeciders();
  static std::vector<std::string> edgeDeciders();
  static std::vector<std::string> optimizers();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace slam
}  // namespace radar_slam
