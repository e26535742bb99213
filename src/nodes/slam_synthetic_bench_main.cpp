// slam_synthetic_bench: the SLAM pipeline (the node's code, without ROS) on
// the synthetic garage; prints ATE of odometry and SLAM and the wall time.
#include <chrono>
#include <cstdio>
#include <cmath>
#include <iostream>

#include "radar_slam/cli.h"
#include "radar_slam/package_paths.h"
#include "radar_slam/slam/metrics.h"
#include "radar_slam/slam/slam_pipeline.h"
#include "radar_slam/slam/synthetic_garage.h"
#include "radar_slam/slam/trajectory_io.h"

using namespace radar_slam;

static const char* kHelp =
    "usage: slam_synthetic_bench [options]\n"
    "  --ini FILE        MRPT .ini (default: the package's config/graphslam.ini)\n"
    "  --nrd NAME --erd NAME --gso NAME   deciders and optimiser (default CRadarNRD CRadarERD CRadarGSO)\n"
    "  --stock           keep MRPT's spanning-tree rebuild after every node (upstream #985)\n"
    "  --no-deskew       the timing-blind conversion (as mrpt::ros1bridge)\n"
    "  --laps N --speed V --seed S   the drive (default 5 laps, 2.5 m/s, seed 1)\n"
    "  --outliers P --detection P --sector-dropout P   per-beam outlier and detection, per-scan sector loss\n"
    "  --range-sigma M --azimuth-sigma DEG --odom-scale F --odom-yaw-walk DEG_PER_SQRT_M   noise\n"
    "  --map-resolution M --map-certainty P --map-decimation N --map-widening   map insertion\n"
    "  --full-opt-xy M --full-opt-yaw DEG   closure disagreement that triggers a full optimisation\n"
    "  --out DIR         write trajectory.tum, odometry.tum, gt.tum, map.pgm/.yaml, graph.graph\n"
    "prints one line: key=value pairs (ATE in m, wall time in s)\n";

int main(int argc, char** argv) {
  try {
    Cli cli(argc, argv, {"ini", "nrd", "erd", "gso", "laps", "speed", "seed", "out", "outliers",
                         "detection", "range-sigma", "azimuth-sigma", "odom-scale", "odom-yaw-walk", "sector-dropout", "map-resolution", "map-certainty", "map-decimation",
                         "full-opt-xy", "full-opt-yaw"},
            {"stock", "no-deskew", "map-widening"});
    if (cli.help()) {
      std::cout << kHelp;
      return 0;
    }
    slam::SlamOptions opt;
    opt.engine.ini_file = cli.get("ini", configDir() + "/graphslam.ini");
    opt.engine.nrd = cli.get("nrd", opt.engine.nrd);
    opt.engine.erd = cli.get("erd", opt.engine.erd);
    opt.engine.gso = cli.get("gso", opt.engine.gso);
    opt.engine.spanning_tree_rebuild = cli.flag("stock");
    opt.deskew.deskew = !cli.flag("no-deskew");
    opt.engine.map_resolution = cli.getDouble("map-resolution", opt.engine.map_resolution);
    opt.engine.map_update_certainty = cli.getDouble("map-certainty", opt.engine.map_update_certainty);
    opt.engine.map_beam_widening = cli.flag("map-widening");
    opt.engine.map_scan_decimation = int(cli.getInt("map-decimation", opt.engine.map_scan_decimation));
    opt.engine.full_optimization_min_residual_xy = cli.getDouble("full-opt-xy", opt.engine.full_optimization_min_residual_xy);
    opt.engine.full_optimization_min_residual_yaw =
        deg2rad(cli.getDouble("full-opt-yaw", rad2deg(opt.engine.full_optimization_min_residual_yaw)));
    slam::GarageOptions g;
    g.laps = cli.getDouble("laps", g.laps);
    g.speed = cli.getDouble("speed", g.speed);
    g.seed = uint32_t(cli.getInt("seed", g.seed));
    g.outlier_prob = cli.getDouble("outliers", g.outlier_prob);
    g.detection_prob = cli.getDouble("detection", g.detection_prob);
    g.range_sigma = cli.getDouble("range-sigma", g.range_sigma);
    g.azimuth_sigma = deg2rad(cli.getDouble("azimuth-sigma", rad2deg(g.azimuth_sigma)));
    g.odom_scale_error = cli.getDouble("odom-scale", g.odom_scale_error);
    g.odom_yaw_walk = deg2rad(cli.getDouble("odom-yaw-walk", rad2deg(g.odom_yaw_walk)));
    g.sector_dropout_prob = cli.getDouble("sector-dropout", g.sector_dropout_prob);
    const slam::GarageData d = slam::simulateGarage(g);

    const auto t0 = std::chrono::steady_clock::now();
    slam::SlamPipeline p(opt);
    size_t oi = 0;
    for (const Scan& s : d.scans) {
      Time first, last;
      slam::beamTimeSpan(s, &first, &last);
      while (oi < d.odometry.size() && d.odometry[oi].t <= last + 0.02) {
        p.addOdometry(d.odometry[oi].t, d.odometry[oi].pose);
        ++oi;
      }
      p.addScan(s, Pose2D{}, s.stamp);
      p.process(s.stamp);
    }
    p.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const auto traj = p.engine().trajectory();
    std::vector<StampedPose> odo;
    for (const StampedPose& s : traj) {
      Pose2D q;
      if (p.odometry().at(s.t, q)) odo.push_back({s.t, q});
    }
    // the odometry history keeps 30 s: use the full odometry for its ATE
    odo.clear();
    for (const auto& o : d.odometry)
      if (o.t >= traj.front().t && o.t <= traj.back().t) odo.push_back(o);
    const auto a_odo = slam::computeAte(odo, d.ground_truth);
    const auto a_slam = slam::computeAte(traj, d.ground_truth);
    const auto st = p.engine().stats();
    std::printf(
        "nrd=%s erd=%s gso=%s stock=%d deskew=%d laps=%g speed=%g seed=%u valid=%.3f scans=%zu used=%zu nodes=%zu "
        "edges=%zu lc=%zu odom_ate=%.3f odom_ate_aligned=%.3f ate=%.3f ate_aligned=%.3f wall=%.1f data=%.1f\n",
        opt.engine.nrd.c_str(), opt.engine.erd.c_str(), opt.engine.gso.c_str(), int(opt.engine.spanning_tree_rebuild),
        int(opt.deskew.deskew), g.laps, g.speed, g.seed, d.valid_fraction, d.scans.size(), p.counters().scans_used,
        st.nodes, st.edges, st.loop_closures, a_odo.unaligned, a_odo.aligned, a_slam.unaligned, a_slam.aligned, wall,
        d.scans.back().stamp - d.scans.front().stamp);
    {  // relative error between consecutive nodes: SLAM vs odometry (m, deg)
      PoseHistory gh(1e12), oh(1e12);
      for (const auto& q : d.ground_truth) gh.add(q.t, q.pose);
      for (const auto& q : d.odometry) oh.add(q.t, q.pose);
      const auto nodes = p.engine().nodePoses();
      double es = 0, eo = 0, ys = 0, yo = 0;
      size_t n = 0;
      for (size_t i = 1; i < nodes.size(); ++i) {
        Pose2D g0, g1, o0, o1;
        if (!gh.at(nodes[i - 1].t, g0) || !gh.at(nodes[i].t, g1) || !oh.at(nodes[i - 1].t, o0) || !oh.at(nodes[i].t, o1)) continue;
        const Pose2D rg = between(g0, g1), rs = between(nodes[i - 1].pose, nodes[i].pose), ro = between(o0, o1);
        es += std::hypot(rs.x - rg.x, rs.y - rg.y), eo += std::hypot(ro.x - rg.x, ro.y - rg.y);
        ys += std::fabs(wrapAngle(rs.yaw - rg.yaw)), yo += std::fabs(wrapAngle(ro.yaw - rg.yaw));
        ++n;
      }
      if (n) std::printf("  node-to-node error: slam %.3f m %.2f deg, odometry %.3f m %.2f deg\n", es / n, rad2deg(ys / n), eo / n, rad2deg(yo / n));
    }
    {  // map: occupied cells (>= 65) within 0.2 m of a wall or column
      const slam::GridMap m = p.engine().map();
      size_t occ = 0, near2 = 0, near3 = 0;
      for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
          if (m.data[size_t(y) * m.width + x] >= 65) {
            ++occ;
            const double dd = slam::distanceToStructure(g, m.origin_x + (x + 0.5) * m.resolution, m.origin_y + (y + 0.5) * m.resolution);
            near2 += dd <= 0.2, near3 += dd <= 0.3;
          }
      std::printf("  map: %zu occupied cells, precision %.3f within 0.2 m, %.3f within 0.3 m\n", occ,
                  occ ? double(near2) / occ : 0.0, occ ? double(near3) / occ : 0.0);
    }
    for (const auto& e : st.edge_types) std::printf("  edges %s=%d\n", e.first.c_str(), e.second);
    if (cli.has("out")) {
      const std::string dir = cli.get("out");
      std::string err;
      if (!slam::writeTum(dir + "/trajectory.tum", traj, &err) || !slam::writeTum(dir + "/odometry.tum", odo, &err) ||
          !slam::writeTum(dir + "/gt.tum", d.ground_truth, &err) ||
          !slam::writeMap(p.engine().map(), dir + "/map.pgm", dir + "/map.yaml", &err)) {
        std::cerr << "slam_synthetic_bench: " << err << "\n";
        return 1;
      }
      p.engine().saveGraph(dir + "/graph.graph");
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "slam_synthetic_bench: " << e.what() << "\n";
    return 2;
  }
}
