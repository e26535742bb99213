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
