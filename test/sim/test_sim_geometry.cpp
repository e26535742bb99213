// Analytic geometry of the radar model (noise-free cycles): a metal wall's
// glint and its multi-bounce ghosts, mirror images behind metal, occlusion.
#include <gtest/gtest.h>

#include <cmath>

#include "radar_slam/sim/visibility.h"
#include "sim_test_util.h"

using namespace radar_slam;
using namespace radar_slam::sim;
using namespace radar_slam::sim::testutil;

namespace {
RadarModelOptions noiseFreeOptions() {
  RadarModelOptions o;
  o.max_order = 3;
  o.peak_detection = false;
  return o;
}
std::vector<SimDetection> ofClass(const std::vector<SimDetection>& d, DetectionClass c) {
  std::vector<SimDetection> out;
  for (const auto& x : d)
    if (x.cls == c) out.push_back(x);
  return out;
}
}  // namespace

// A metal wall at distance R straight ahead, approached at 1.5 m/s with a
// sideways component 0.8 m/s: the glint is at R with the normal component of
// the velocity as range rate, the ghosts at 2R and 3R with 2x and 3x of it.
TEST(SimGeometry, MetalWallGivesGhostsAtMultiplesOfRangeAndRangeRate) {
  const double R = 7.3;
  World w = emptyWorld();
  const int wall = addWall(w, "door", {-20, R}, {20, R}, kMetal, ObjectKind::kDoor);
  RadarModel radar(w, noiseFreeOptions());
  Rng rng(1);
  std::vector<SimDetection> d;
  const SensorState s = sensorAt({0, 0}, kPi / 2, {0.8, 1.5});
  radar.cycle(s, rng, d, true);

  const double rr1 = -1.5;  // only the component along the wall normal
  bool direct_at_r = false;
  for (const auto& x : ofClass(d, DetectionClass::kDirect))
    if (std::fabs(x.range - R) < 1e-9 && std::fabs(x.azimuth) < 1e-9) {
      direct_at_r = true;
      EXPECT_NEAR(x.range_rate, rr1, 1e-9);
      EXPECT_EQ(x.object, wall);
    }
  EXPECT_TRUE(direct_at_r);
  const auto ghosts = ofClass(d, DetectionClass::kMultibounce);
  ASSERT_EQ(ghosts.size(), 2u);
  EXPECT_NEAR(ghosts[0].range, 2 * R, 1e-9);
  EXPECT_NEAR(ghosts[0].range_rate, 2 * rr1, 1e-9);
  EXPECT_NEAR(ghosts[1].range, 3 * R, 1e-9);
  EXPECT_NEAR(ghosts[1].range_rate, 3 * rr1, 1e-9);
  for (const auto& g : ghosts) {
    EXPECT_NEAR(g.azimuth, 0.0, 1e-9);  // along the normal, behind the wall
    EXPECT_EQ(g.object, wall);
  }
}

// Each bounce off concrete loses more than off metal: the same geometry gives
// ghosts weaker by exactly the difference of the glints and of the bounce losses.
TEST(SimGeometry, ConcreteGhostsAreWeakerThanMetalGhosts) {
  const double R = 4.0;
  auto ghostSnr = [&](int mat) {
    World w = emptyWorld();
    addWall(w, "wall", {-20, R}, {20, R}, mat);
    RadarModelOptions o = noiseFreeOptions();
    o.threshold_db = -100;  // report every echo
    RadarModel radar(w, o);
    Rng rng(1);
    std::vector<SimDetection> d;
    radar.cycle(sensorAt({0, 0}, kPi / 2, {0, 1}), rng, d, true);
    for (const auto& x : d)
      if (x.cls == DetectionClass::kMultibounce && std::fabs(x.range - 2 * R) < 1e-9) return x.snr_db;
    return -1e9;
  };
  const World w = emptyWorld();
  const Material& m = w.materials[kMetal];
  const Material& c = w.materials[kConcrete];
  const double expected = (m.specular_rcs_dbsm - m.reflection_loss_db) - (c.specular_rcs_dbsm - c.reflection_loss_db);
  const double metal = ghostSnr(kMetal), concrete = ghostSnr(kConcrete);
  ASSERT_GT(metal, -1e8);
  ASSERT_GT(concrete, -1e8);
  EXPECT_NEAR(metal - concrete, expected, 1e-9);
  EXPECT_GT(metal - concrete, 10.0);
}

// The wall's glint only exists while the foot of the perpendicular is on it.
TEST(SimGeometry, NoGlintWhenTheNormalMissesTheSurface) {
  World w = emptyWorld();
  addWall(w, "door", {3, 5}, {8, 5}, kMetal, ObjectKind::kDoor);
  RadarModel radar(w, noiseFreeOptions());
  Rng rng(1);
  std::vector<SimDetection> d;
  radar.cycle(sensorAt({0, 0}, kPi / 2, {0, 1}), rng, d, true);
  EXPECT_TRUE(ofClass(d, DetectionClass::kMultibounce).empty());
  radar.cycle(sensorAt({4, 0}, kPi / 2, {0, 1}), rng, d, true);
  EXPECT_EQ(ofClass(d, DetectionClass::kMultibounce).size(), 2u);
}

// A corner reflector in front of a metal wall, turned towards the radar's
// mirror image: its image appears at the reflection of its position.
TEST(SimGeometry, ReflectorInFrontOfMetalWallHasMirrorImageAtReflectedPosition) {
  for (int mat : {kMetal, kConcrete}) {
    World w = emptyWorld();
    addWall(w, "metal_wall", {-30, 10}, {30, 10}, mat);
    // The radar at the origin has its image at (0, 20); the reflector faces it.
    const Point2D X{3, 6};
    const int refl = addReflector(w, "reflector", X, std::atan2(20.0 - 6.0, 0.0 - 3.0));
    RadarModel radar(w, noiseFreeOptions());
    Rng rng(1);
    std::vector<SimDetection> d;
    const SensorState s = sensorAt({0, 0}, kPi / 2, {0, 1});
    radar.cycle(s, rng, d, true);
    const auto mirrors = ofClass(d, DetectionClass::kMirror);
    if (mat == kConcrete) {  // 8 dB a bounce: no mirror images off concrete
      EXPECT_TRUE(mirrors.empty());
      continue;
    }
    ASSERT_EQ(mirrors.size(), 1u);
    EXPECT_EQ(mirrors[0].object, refl);
    const Point2D p = worldPoint(s, mirrors[0]);
    EXPECT_NEAR(p.x, 3.0, 1e-9);
    EXPECT_NEAR(p.y, 14.0, 1e-9);  // 2 * 10 - 6
    EXPECT_NEAR(mirrors[0].range, std::hypot(3.0, 14.0), 1e-9);
    // The image is static: its range rate is that of a static point there.
    EXPECT_NEAR(mirrors[0].range_rate, -14.0 / std::hypot(3.0, 14.0), 1e-9);
  }
}

// A column right behind a parked car is hidden; without the car it is seen,
// and a column beside the car stays visible.
TEST(SimGeometry, OcclusionHidesColumnBehindCar) {
  for (bool with_car : {true, false}) {
    World w = emptyWorld();
    int car = -1;
    if (with_car) car = addBox(w, "car", ObjectKind::kCar, kCar, {8, 0}, 4.5, 1.8);
    const int hidden = addBox(w, "column_behind", ObjectKind::kColumn, kCar, {16, 0}, 0.6, 0.6);
    const int beside = addBox(w, "column_beside", ObjectKind::kColumn, kCar, {16, 6}, 0.6, 0.6);
    RadarModel radar(w, noiseFreeOptions());
    Rng rng(1);
    std::vector<SimDetection> d;
    radar.cycle(sensorAt({0, 0}, 0.0, {1, 0}), rng, d, true);
    int n_car = 0, n_hidden = 0, n_beside = 0;
    for (const auto& x : d) {
      n_car += x.object == car;
      n_hidden += x.object == hidden;
      n_beside += x.object == beside;
    }
    EXPECT_GT(n_beside, 0) << with_car;
    if (with_car) {
      EXPECT_GT(n_car, 0);
      EXPECT_EQ(n_hidden, 0);
    } else {
      EXPECT_GT(n_hidden, 0);
    }
  }
}

TEST(SimGeometry, AngularIndexMatchesBruteForceRayCasting) {
  World w = emptyWorld();
  addBox(w, "a", ObjectKind::kCar, kCar, {5, 1}, 2, 1);
  addBox(w, "b", ObjectKind::kCar, kCar, {-4, -3}, 1, 3);
  addWall(w, "c", {-10, 8}, {10, 7}, kConcrete);
  addWall(w, "d", {-9, -9}, {9, -9.5}, kConcrete);
  AngularIndex index;
  const Point2D o{0.3, -0.2};
  index.build(w.segments, o, 100.0);
  Rng rng(3);
  int blocked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Point2D p{rng.uniform(-12, 12), rng.uniform(-12, 12)};
    bool brute = true;
    for (const auto& s : w.segments) {
      const double t = segmentCrossing(o, p, s.a, s.b);
      if (t > 1e-9 && t < 1.0 - 0.02 / std::hypot(p.x - o.x, p.y - o.y)) brute = false;
    }
    EXPECT_EQ(index.visible(p), brute) << p.x << " " << p.y;
    blocked += !brute;
  }
  EXPECT_GT(blocked, 100);  // the test covers both outcomes
  EXPECT_LT(blocked, 1900);
}
