// The simulator's /ground_truth/odom samples (sim::groundTruthAt) and its
// options' key table (SimulatorOptions::table(): simulate_garage's --laps,
// --speed, --seed, --start-time and --set sim.KEY).
#include <gtest/gtest.h>

#include <cmath>

#include "radar_slam/sim/outputs.h"
#include "radar_slam/sim/trajectory.h"

using namespace radar_slam;
using namespace radar_slam::sim;

namespace {
// A square of four 90° turns that starts away from the world origin, so that
// the ground-truth frame (the start pose) differs from the world frame.
RouteSpec square() {
  RouteSpec r;
  r.start = {5.0, -3.0, 0.7};
  for (int i = 0; i < 4; ++i) {
    r.pieces.push_back({10.0, 0, 0, 0});
    r.pieces.push_back({0, kPi / 2, 3.0, 1.5});
  }
  return r;
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

TEST(SimGroundTruth, StartsAtTheOdomOriginAndFollowsTheTrueMotion) {
  const Trajectory traj(square(), 2, 2.5, 0.0);
  const double start = 1700000000.0;
  std::vector<OdometrySample> odo;
  for (double s = 0; s <= traj.endTime(); s += 0.02) {
    OdometrySample o;
    o.t = start + s;
    odo.push_back(o);
  }
  const std::vector<GroundTruthSample> gt = groundTruthAt(traj, odo, start);
  ASSERT_EQ(gt.size(), odo.size());
  // The first sample is the start pose: the origin of the ground-truth frame.
  EXPECT_NEAR(gt.front().pose.x, 0.0, 1e-9);
  EXPECT_NEAR(gt.front().pose.y, 0.0, 1e-9);
  EXPECT_NEAR(gt.front().pose.yaw, 0.0, 1e-9);
  // Two closed laps end where they began.
  EXPECT_NEAR(gt.back().pose.x, 0.0, 0.05);
  EXPECT_NEAR(gt.back().pose.y, 0.0, 0.05);
  double max_step_error = 0, max_speed = 0;
  for (size_t i = 0; i < gt.size(); ++i) {
    EXPECT_EQ(gt[i].t, odo[i].t);
    max_speed = std::max(max_speed, gt[i].speed);
    if (i == 0) continue;
    // Each pose follows from the one before by the sample's true speed and
    // yaw rate, in the ground-truth frame (midpoint rule over 20 ms).
    const double dt = gt[i].t - gt[i - 1].t;
    const double v = 0.5 * (gt[i].speed + gt[i - 1].speed), w = 0.5 * (gt[i].yaw_rate + gt[i - 1].yaw_rate);
    const double yaw_mid = gt[i - 1].pose.yaw + 0.5 * w * dt;
    const double x = gt[i - 1].pose.x + v * dt * std::cos(yaw_mid), y = gt[i - 1].pose.y + v * dt * std::sin(yaw_mid);
    max_step_error = std::max({max_step_error, std::hypot(x - gt[i].pose.x, y - gt[i].pose.y),
                               std::fabs(wrap(gt[i - 1].pose.yaw + w * dt - gt[i].pose.yaw))});
  }
  EXPECT_LT(max_step_error, 1e-3);
  EXPECT_NEAR(max_speed, 2.5, 0.01);
}

TEST(SimGroundTruth, NoOdometryNoGroundTruth) {
  const Trajectory traj(square(), 1, 2.5, 0.0);
  EXPECT_TRUE(groundTruthAt(traj, {}, 0.0).empty());
}

TEST(SimulatorOptionsTable, BoundsEveryOptionAndNamesIt) {
  const auto& t = SimulatorOptions::table();
  SimulatorOptions o;
  EXPECT_NO_THROW(t.checkBounds(o));  // the defaults, speed 0 ("route") included
  t.set(o, "laps", "5");
  t.set(o, "speed", "3.5");
  t.set(o, "seed", "42");
  t.set(o, "start_time", "1600000000.5");
  EXPECT_EQ(o.laps, 5);
  EXPECT_EQ(o.speed, 3.5);
  EXPECT_EQ(o.seed, 42);
  EXPECT_EQ(o.start_time, 1600000000.5);
  t.set(o, "speed", "route");
  EXPECT_EQ(o.speed, 0.0);
  // A number is held to the bounds: 0 and 0.001 are not "route" (--speed 0.001
  // once wrote ~33 h of data).
  for (const char* v : {"0", "0.001", "0.19", "8.01", "nan", "inf", "-1", "fast"}) {
    try {
      t.set(o, "speed", v, "--set sim.");
      ADD_FAILURE() << "speed " << v << " accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--set sim.speed: ", 0), 0u) << e.what();
    }
  }
  for (const auto& kv : std::vector<std::pair<std::string, std::string>>{
           {"laps", "0"}, {"laps", "1001"}, {"seed", "-1"}, {"seed", "99999999999"}, {"start_time", "0"},
           {"start_time", "5e9"}, {"nope", "1"}})
    EXPECT_THROW(t.set(o, kv.first, kv.second), OptionError) << kv.first << "=" << kv.second;
  // --help shows the word for the default.
  bool shown = false;
  for (const ParamDoc& d : t.docs(false))
    if (d.name == "speed") shown = d.value == "route";
  EXPECT_TRUE(shown);
}
