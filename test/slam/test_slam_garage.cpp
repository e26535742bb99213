// SLAM on the synthetic radar-like garage (slam/synthetic_garage.h: 54 x 30 m, 180
// beams over 360°, 12 m, sigma 0.1 m, dropouts, 5 % outliers, odometry drifting
// 2 % and 0.5 deg/sqrt(m)): ours must beat odometry clearly and the stock
// MRPT engine with its stock deciders.
#include <gtest/gtest.h>

#include <cmath>

#include "garage_run.h"

using namespace radar_slam;
using namespace radar_slam::slam;

namespace {

struct GarageRun {
  AteResult slam, odom;
  GridMap map;
};

GarageRun run(const SlamOptions& o, const GarageData& d) {
  auto p = runGarage(o, d);
  GarageRun r;
  const auto traj = p->engine().trajectory();
  r.slam = computeAte(traj, d.ground_truth);
  r.odom = computeAte(odometryOver(d, traj), d.ground_truth);
  r.map = p->engine().map();
  return r;
}

}  // namespace

TEST(SlamGarage, BeatsOdometryAndTheStockEngine) {
  GarageOptions g;
  g.laps = 2;
  const GarageData d = simulateGarage(g);
  ASSERT_GT(d.valid_fraction, 0.3);
  ASSERT_LT(d.valid_fraction, 0.5);

  const GarageRun ours = run(defaultOptions(), d);
  SlamOptions stock = defaultOptions();
  stock.engine.nrd = "CICPCriteriaNRD";
  stock.engine.erd = "CICPCriteriaERD";
  stock.engine.spanning_tree_rebuild = true;
  const GarageRun theirs = run(stock, d);

  std::printf("ATE aligned / unaligned (m): odometry %.3f / %.3f, stock %.3f / %.3f, ours %.3f / %.3f\n",
              ours.odom.aligned, ours.odom.unaligned, theirs.slam.aligned, theirs.slam.unaligned, ours.slam.aligned,
              ours.slam.unaligned);
  EXPECT_GT(ours.slam.matched, d.scans.size() * 9 / 10);
  EXPECT_LT(ours.slam.aligned, 0.5 * ours.odom.aligned);
  EXPECT_LT(ours.slam.unaligned, 0.5 * ours.odom.unaligned);
  EXPECT_LT(ours.slam.aligned, 0.5 * theirs.slam.aligned);

  // The map's occupied cells lie on the structure.
  size_t occ = 0, near = 0;
  for (int y = 0; y < ours.map.height; ++y)
    for (int x = 0; x < ours.map.width; ++x)
      if (ours.map.data[size_t(y) * ours.map.width + x] >= 65) {
        ++occ;
        const double mx = ours.map.origin_x + (x + 0.5) * ours.map.resolution;
        const double my = ours.map.origin_y + (y + 0.5) * ours.map.resolution;
        if (distanceToStructure(g, mx, my) <= 0.3) ++near;
      }
  ASSERT_GT(occ, 500u);
  EXPECT_GT(double(near) / double(occ), 0.8);
}

// The defect itself: at speed, the timing-blind conversion costs accuracy.
TEST(SlamGarage, DeskewBeatsTheTimingBlindConversionAtSpeed) {
  GarageOptions g;
  g.laps = 2;
  g.speed = 8.0;
  const GarageData d = simulateGarage(g);
  SlamOptions on = defaultOptions(), off = defaultOptions();
  off.deskew.deskew = false;
  const GarageRun a = run(on, d), b = run(off, d);
  std::printf("8 m/s ATE aligned: deskew %.3f, timing-blind %.3f (odometry %.3f)\n", a.slam.aligned, b.slam.aligned,
              a.odom.aligned);
  EXPECT_LT(a.slam.aligned, b.slam.aligned);
}

// One shipped configuration across odometry quality: the synthetic garage's
// odometry is 10x noisier in yaw (0.5 deg/sqrt(m)) than the gyro the shipped
// config/graphslam.ini describes. With the noise estimated online the shipped
// file must do clearly better than with its prior held fixed, and come near a
// file set to the true noise (measured: 0.163 m aligned against 0.264 m held
// and 0.121 m with the true noise written in; the estimate 0.59 deg/sqrt(m)).
TEST(SlamGarage, ShippedConfigurationFollowsTheOdometrysNoise) {
  GarageOptions g;
  g.laps = 2;
  const GarageData d = simulateGarage(g);
  SlamOptions shipped;
  shipped.engine.ini_file = CONFIG_DIR "/graphslam.ini";
  const std::string fixed_path = std::string(::testing::TempDir()) + "graphslam_fixed_prior.ini";
  {
    std::ifstream in(CONFIG_DIR "/graphslam.ini");
    std::ofstream out(fixed_path);
    for (std::string line; std::getline(in, line);)
      out << (line.rfind("odom_noise_estimate", 0) == 0 ? std::string("odom_noise_estimate = false") : line) << "\n";
  }
  SlamOptions fixed = shipped;
  fixed.engine.ini_file = fixed_path;
  auto p = runGarage(shipped, d);
  const auto traj = p->engine().trajectory();
  const AteResult est = computeAte(traj, d.ground_truth);
  const EngineStats st = p->engine().stats();
  const GarageRun held = run(fixed, d), matched = run(defaultOptions(), d);
  std::printf("ATE aligned / unaligned (m): prior held %.3f / %.3f, estimated (%.3f deg/sqrt(m) from %zu matches) %.3f / %.3f, "
              "true noise set %.3f / %.3f\n",
              held.slam.aligned, held.slam.unaligned, st.odom_yaw_noise_deg_per_sqrt_m, st.odom_noise_samples, est.aligned,
              est.unaligned, matched.slam.aligned, matched.slam.unaligned);
  EXPECT_GT(st.odom_yaw_noise_deg_per_sqrt_m, 3 * 0.05);  // it left the prior
  EXPECT_LT(st.odom_yaw_noise_deg_per_sqrt_m, 1.0);
  EXPECT_LT(est.aligned, 0.75 * held.slam.aligned);
  EXPECT_LT(est.unaligned, 0.75 * held.slam.unaligned);
  EXPECT_LT(est.aligned, 1.5 * matched.slam.aligned);
}

namespace {
struct MapShare {
  size_t occupied = 0, near = 0;
};
MapShare onStructure(const GarageOptions& g, const GridMap& m) {
  MapShare s;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      if (GridMap::occupied(m.data[size_t(y) * m.width + x])) {
        ++s.occupied;
        if (distanceToStructure(g, m.origin_x + (x + 0.5) * m.resolution, m.origin_y + (y + 0.5) * m.resolution) <= 0.3)
          ++s.near;
      }
  return s;
}
}  // namespace

// Issue 13: a clutter return (snow) is one scan's word, a wall every passing
// scan's. With map_min_scans, a cell that only one scan's beam ends support
// is left unknown: the clutter cells go, the structure stays.
TEST(SlamGarage, MapCellsNeedSupportFromSeveralScans) {
  GarageOptions g;
  g.laps = 2;
  g.outlier_prob = 0.2;  // a return in five is a ghost at 2R or clutter anywhere in range
  const GarageData d = simulateGarage(g);
  SlamOptions every = defaultOptions();
  every.engine.map_min_scans = 1;
  SlamOptions supported = every;
  supported.engine.map_min_scans = 3;
  supported.engine.map_support_radius = 0.2;
  // The same drive and the same graph: only the map differs.
  const GridMap all = runGarage(every, d)->engine().map();
  const GridMap kept = runGarage(supported, d)->engine().map();
  const MapShare a = onStructure(g, all), k = onStructure(g, kept);
  std::printf("occupied cells: every hit %zu (%.3f on structure), 3 scans within 0.2 m %zu (%.3f), %zu left unknown\n",
              a.occupied, double(a.near) / double(a.occupied), k.occupied, double(k.near) / double(k.occupied),
              kept.unsupported_cells);
  EXPECT_EQ(all.unsupported_cells, 0u);
  EXPECT_GT(kept.unsupported_cells, 0u);
  ASSERT_GT(a.occupied, 500u);
  ASSERT_GT(k.occupied, 500u);
  // The cells off the structure mostly go (2,490 -> 1,253 when written) ...
  EXPECT_LT(double(k.occupied - k.near), 0.6 * double(a.occupied - a.near));
  // ... and the structure's stay (5,871 -> 5,785)
  EXPECT_GT(double(k.near), 0.95 * double(a.near));
}
