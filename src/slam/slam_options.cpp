#include "radar_slam/slam/slam_options.h"

namespace radar_slam {
namespace slam {

const OptionTable<SlamOptions>& slamOptionsTable() {
  using O = SlamOptions;
  static const OptionTable<O> t = [] {
    OptionTable<O> t;
    t.text("ini_file", [](O& o) -> std::string& { return o.engine.ini_file; },
           "MRPT .ini of the engine, deciders and optimiser")
        .shownAs("config/graphslam.ini");
    t.choice("nrd", [](O& o) -> std::string& { return o.engine.nrd; },
             {"CRadarNRD", "CICPCriteriaNRD", "CFixedIntervalsNRD", "CEmptyNRD"},
             "node registration decider (CRadarNRD, CICPCriteriaNRD, CFixedIntervalsNRD, CEmptyNRD)")
        .param("deciders_optimizers/NRD");
    t.choice("erd", [](O& o) -> std::string& { return o.engine.erd; },
             {"CRadarERD", "CICPCriteriaERD", "CLoopCloserERD", "CEmptyERD"},
             "edge registration decider (CRadarERD, CICPCriteriaERD, CLoopCloserERD, CEmptyERD)")
        .param("deciders_optimizers/ERD");
    t.choice("gso", [](O& o) -> std::string& { return o.engine.gso; }, {"CRadarGSO", "CLevMarqGSO", "CEmptyGSO"},
             "optimiser (CRadarGSO, CLevMarqGSO, CEmptyGSO)")
        .param("deciders_optimizers/GSO");
    t.flag("deskew", [](O& o) -> bool& { return o.deskew.deskew; },
           "per-beam deskew; false = the timing-blind mrpt ros1bridge conversion");
    t.real("max_join_jump", [](O& o) -> double& { return o.deskew.max_join_jump; }, 0.0, 100.0, "m",
           "neighbouring beams join into a map segment if their ranges differ by at most this ...");
    t.real("max_join_ratio", [](O& o) -> double& { return o.deskew.max_join_ratio; }, 0.0, 10.0, "",
           "... plus this times the smaller range ...");
    t.real("max_join_steps", [](O& o) -> double& { return o.deskew.max_join_steps; }, 0.0, 1000.0, "cells",
           "... and lie at most this many grid steps apart");
    t.real("odom_wait_tolerance", [](O& o) -> double& { return o.pipeline.odom_wait_tolerance; }, 0.0, 60.0, "s",
           "how long a scan waits for odometry before it is dropped", false, /*min_open=*/true);
    t.flag("spanning_tree_rebuild", [](O& o) -> bool& { return o.engine.spanning_tree_rebuild; },
           "true = stock MRPT 2.5.8 step (poses rebuilt from a spanning tree, #985)");
    t.flag("full_optimization_on_loop_closure", [](O& o) -> bool& { return o.engine.full_optimization_on_loop_closure; },
           "a whole-graph optimisation after a loop closure that disagrees with the graph");
    t.real("full_optimization_min_residual_xy", [](O& o) -> double& { return o.engine.full_optimization_min_residual_xy; },
           0.0, 100.0, "m", "... by more than this (0: after every closure) ...");
    t.real("full_optimization_min_residual_yaw_deg",
           [](O& o) -> double& { return o.engine.full_optimization_min_residual_yaw; }, 0.0, 180.0, "deg",
           "... or this")
        .degrees();
    t.choice("full_optimizer", [](O& o) -> std::string& { return o.engine.full_optimizer; }, {"levmarq", "mrpt_levmarq", "ceres"},
             "back end of the whole-graph optimisations: levmarq (MRPT's steps on CHOLMOD, the same "
             "result), mrpt_levmarq (MRPT's own function) or ceres (sparse Cholesky, kept factor)");
    t.real("map_resolution", [](O& o) -> double& { return o.engine.map_resolution; }, 0.01, 1.0, "m",
           "occupancy grid cell size");
    t.real("map_max_insertion_range", [](O& o) -> double& { return o.engine.map_max_insertion_range; }, 0.0, 250.0,
           "m", "longer beams are not inserted into the map", false, /*min_open=*/true);
    t.real("map_margin", [](O& o) -> double& { return o.engine.map_margin; }, 0.0, 250.0, "m",
           "map extent around the node poses");
    t.integer("map_scan_decimation", [](O& o) -> int& { return o.engine.map_scan_decimation; }, 0, 1000, "scans",
              "build the map from every n-th scan at the SLAM trajectory (0: node scans only)");
    t.flag("map_beam_widening", [](O& o) -> bool& { return o.engine.map_beam_widening; },
           "MRPT's wideningBeamsWithDistance");
    t.real("map_update_certainty", [](O& o) -> double& { return o.engine.map_update_certainty; }, 0.5, 1.0, "",
           "MRPT's maxOccupancyUpdateCertainty per observation");
    t.integer("map_min_scans", [](O& o) -> int& { return o.engine.map_min_scans; }, 1, 1000, "scans",
              "an occupied map cell needs beam ends of this many inserted scans within map_support_radius (1: every hit) ...");
    t.real("map_support_radius", [](O& o) -> double& { return o.engine.map_support_radius; }, 0.0, 5.0, "m",
           "... of it; the others become unknown");
    t.integer("lc_match_threads", [](O& o) -> int& { return o.engine.lc_match_threads; }, 0, 16, "threads",
              "CRadarERD: threads matching a node's loop-closure candidates, the same result with any count "
              "(0: the .ini's lc_match_threads)");
    t.flag("mrpt_log", [](O& o) -> bool& { return o.engine.mrpt_log; },
           "MRPT's own console log (engine, deciders, optimiser)");
    return t;
  }();
  return t;
}

void validate(const SlamOptions& o) {
  slamOptionsTable().checkBounds(o);
  // The map holds at most 2 * (extent + margin) / resolution cells a side; MRPT
  // allocates them at once (map_resolution 1e-5 ran out of memory inside MRPT).
  if (o.engine.map_margin / o.engine.map_resolution > 50000.0)
    throw OptionError("parameter 'map_margin': " + std::to_string(o.engine.map_margin) +
                      " m at map_resolution " + std::to_string(o.engine.map_resolution) +
                      " m gives more than 50000 cells");
}

}  // namespace slam
}  // namespace radar_slam
