// Moving objects: where they are (moverState), the Doppler of their own
// velocity against hand-computed values, occlusion by them, and in a whole
// simulated run the range rate of every "moving" detection against the
// ground truth of its mover.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "radar_slam/can/radar_protocol.h"
#include "radar_slam/config.h"
#include "radar_slam/sim/scenario.h"
#include "radar_slam/sim/simulator.h"
#include "sim_test_util.h"

using namespace radar_slam;
using namespace radar_slam::sim;
using namespace radar_slam::sim::testutil;

namespace {
const VehicleConfig& vehicle() {
  static const VehicleConfig v = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  return v;
}

// A 4.5 x 1.8 m car driving from (20, 0) towards (4, 0) at 3 m/s, back and forth.
int addMovingCar(World& w, std::vector<Point2D> path, double speed, bool loop = false, double delay = 0.0) {
  WorldObject o;
  o.name = "mover";
  o.kind = ObjectKind::kCar;
  o.material = kCar;
  o.outline = {{-2.25, -0.9}, {2.25, -0.9}, {2.25, 0.9}, {-2.25, 0.9}};
  addMover(w, o, path, speed, loop, delay, 1);
  return w.objects.back().id;
}
}  // namespace

TEST(SimMovers, StateFollowsThePathBackAndForthAfterItsDelay) {
  World w = emptyWorld();
  addMovingCar(w, {{20, 0}, {4, 0}, {4, 6}}, 2.0, false, 1.0);
  const Mover& m = w.movers.at(0);
  MoverState s = moverState(m, 0.5);  // before its start: at rest at path[0]
  EXPECT_NEAR(s.pose.x, 20.0, 1e-12);
  EXPECT_NEAR(s.velocity.x, 0.0, 1e-12);
  s = moverState(m, 1.0 + 3.0);  // 6 m along the first leg, heading west
  EXPECT_NEAR(s.pose.x, 14.0, 1e-9);
  EXPECT_NEAR(s.pose.y, 0.0, 1e-9);
  EXPECT_NEAR(std::fabs(s.pose.yaw), kPi, 1e-9);
  EXPECT_NEAR(s.velocity.x, -2.0, 1e-9);
  s = moverState(m, 1.0 + 9.0);  // 18 m: 2 m up the second leg, heading north
  EXPECT_NEAR(s.pose.x, 4.0, 1e-9);
  EXPECT_NEAR(s.pose.y, 2.0, 1e-9);
  EXPECT_NEAR(s.pose.yaw, 0.5 * kPi, 1e-9);
  EXPECT_NEAR(s.velocity.y, 2.0, 1e-9);
  s = moverState(m, 1.0 + 12.0);  // 24 m of 22: 2 m back down the second leg
  EXPECT_NEAR(s.pose.y, 4.0, 1e-9);
  EXPECT_NEAR(s.velocity.y, -2.0, 1e-9);
  EXPECT_NEAR(s.pose.yaw, -0.5 * kPi, 1e-9);
  s = moverState(m, 1.0 + 22.0 + 1e-6);  // back at the start after 44 m, leaving again
  EXPECT_NEAR(s.pose.x, 20.0, 1e-4);
  EXPECT_NEAR(s.velocity.x, -2.0, 1e-9);
}

TEST(SimMovers, StateLoopsFromTheLastPointToTheFirst) {
  World w = emptyWorld();
  addMovingCar(w, {{0, 0}, {10, 0}, {10, 10}}, 1.0, true);
  const Mover& m = w.movers.at(0);
  // The closing leg (10, 10) -> (0, 0) is 14.14 m; 25 m in: 5 m along it.
  const MoverState s = moverState(m, 25.0);
  EXPECT_NEAR(s.pose.x, 10.0 - 5.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(s.pose.y, 10.0 - 5.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(s.velocity.x, -1.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(s.velocity.y, -1.0 / std::sqrt(2.0), 1e-9);
  const MoverState again = moverState(m, 25.0 + 20.0 + 10.0 * std::sqrt(2.0));  // one loop later
  EXPECT_NEAR(again.pose.x, s.pose.x, 1e-9);
  EXPECT_NEAR(again.pose.y, s.pose.y, 1e-9);
}

// Noise-free: every echo of the car has the range rate of the relative
// velocity, -(v_sensor - v_car) . u; hand-computed on the car's axis.
TEST(SimMovers, RangeRateIsTheRelativeVelocityAlongTheLineOfSight) {
  World w = emptyWorld();
  const int car = addMovingCar(w, {{20, 0}, {4, 0}}, 3.0);
  RadarModelOptions o;
  RadarModel radar(w, o);
  const SensorState s = sensorAt({0, 0}, 0.0, {1.0, 0.5});  // the unit moves too
  radar.moveTo(1.0);                                        // the car's centre at x = 17
  Rng rng(1);
  std::vector<SimDetection> d;
  radar.cycle(s, rng, d, true);
  int moving = 0, front = 0;
  for (const SimDetection& x : d) {
    ASSERT_EQ(x.cls, DetectionClass::kMoving);
    EXPECT_EQ(x.object, car);
    const Point2D p = worldPoint(s, x);
    const double ux = std::cos(x.azimuth), uy = std::sin(x.azimuth);
    EXPECT_NEAR(x.range_rate, -((1.0 + 3.0) * ux + 0.5 * uy), 1e-9);
    // Against the static world's prediction it differs by the car's own radial velocity.
    EXPECT_NEAR(x.range_rate - staticRangeRate(s, p), -3.0 * ux, 1e-9);
    EXPECT_LT(x.range_rate, 0.0);  // closing
    front += std::fabs(p.x - 14.75) < 1e-9;  // the front face (heading west: at 17 - 2.25)
    ++moving;
  }
  EXPECT_GE(moving, 2);
  EXPECT_GE(front, 1);
  // Later on its way back it recedes: positive range rate for a unit at rest.
  radar.moveTo(5.33 + 2.0);  // 16 m out, 6 m back: centre at x = 10, heading east
  radar.cycle(sensorAt({0, 0}, 0.0, {0, 0}), rng, d, true);
  ASSERT_FALSE(d.empty());
  for (const SimDetection& x : d) EXPECT_NEAR(x.range_rate, 3.0 * std::cos(x.azimuth), 1e-9);
}

// The car hides the wall behind it; without it the wall is seen there.
TEST(SimMovers, AMovingCarOccludesTheWallBehindIt) {
  auto wallEchoes = [](bool with_car) {
    World w = emptyWorld();
    const int wall = addWall(w, "wall", {12, -10}, {12, 10}, kCar);
    // Standing (its start delay) at (6, 0), heading north: it covers |y| < 2.25 at x = 5.1..6.9.
    if (with_car) addMovingCar(w, {{6, 0}, {6.0, 5.0}}, 0.1, false, 100.0);
    RadarModel radar(w, RadarModelOptions());
    radar.moveTo(0.0);
    Rng rng(1);
    std::vector<SimDetection> d;
    const SensorState s = sensorAt({0, 0}, 0.0, {0, 0});
    radar.cycle(s, rng, d, true);
    int behind = 0;  // wall echoes well inside the car's shadow (|y| < 5.3 at the wall)
    for (const SimDetection& x : d)
      if (x.object == wall && std::fabs(worldPoint(s, x).y) < 1.5) ++behind;
    return behind;
  };
  EXPECT_GE(wallEchoes(false), 1);
  EXPECT_EQ(wallEchoes(true), 0);
}

// A simulated lap of garage_cars1_moving: every "moving" detection's range
// rate is the Doppler of its mover's true velocity (within the model's
// noise), not the static world's; the static classes keep the static Doppler.
TEST(SimMovers, SimulatedLapGivesTheMoversTrueRangeRate) {
  const SimSetup setup = loadSetup(defaultWorldsDir(), "garage_cars1_moving", vehicle(), 3);
  const can::RadarProtocol protocol = can::RadarProtocol::load(vehicle().dbc_file, vehicle().mapping_file);
  SimulatorOptions so;
  so.seed = 3;
  Simulator sim(setup, vehicle(), protocol, so);
  std::map<int, const Mover*> by_object;
  for (const Mover& m : setup.world.movers) by_object[m.object] = &m;
  double se_rel = 0.0, se_static = 0.0;
  long n = 0, radial = 0, radial_sign_ok = 0;
  std::map<int, long> per_object;
  sim.run(nullptr, nullptr, nullptr, {},
          [&](int, double t, const SensorState& s, const std::vector<SimDetection>& dets) {
            for (const SimDetection& d : dets) {
              if (d.cls != DetectionClass::kMoving) continue;
              ASSERT_EQ(by_object.count(d.object), 1u);
              const MoverState m = moverState(*by_object[d.object], t - sim.startTime());
              const Point2D p = worldPoint(s, d);
              const double r = std::hypot(p.x - s.pose.x, p.y - s.pose.y);
              const Point2D u{(p.x - s.pose.x) / r, (p.y - s.pose.y) / r};
              const double rel = -((s.velocity.x - m.velocity.x) * u.x + (s.velocity.y - m.velocity.y) * u.y);
              const double stat = staticRangeRate(s, p);
              se_rel += (d.range_rate - rel) * (d.range_rate - rel);
              se_static += (d.range_rate - stat) * (d.range_rate - stat);
              ++n;
              ++per_object[d.object];
              const double own = m.velocity.x * u.x + m.velocity.y * u.y;  // the mover's radial velocity
              if (std::fabs(own) > 0.5) {
                ++radial;
                radial_sign_ok += (d.range_rate - stat) * own > 0.0;
              }
            }
          });
  ASSERT_GT(n, 500);
  EXPECT_EQ(per_object.size(), 2u);  // the car and the pedestrian are both seen
  const double rmse_rel = std::sqrt(se_rel / n), rmse_static = std::sqrt(se_static / n);
  // Noise: 0.05 m/s in range rate, and the azimuth noise (<= 1.5 deg) tilts the
  // line of sight of a relative velocity of up to ~6 m/s.
  EXPECT_LT(rmse_rel, 0.1) << rmse_static;
  EXPECT_GT(rmse_static, 5.0 * rmse_rel);
  EXPECT_GT(radial, 200);
  EXPECT_GE(radial_sign_ok, 0.99 * radial);
}
