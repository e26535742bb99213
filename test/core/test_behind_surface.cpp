// BehindSurfaceFilter: a detection behind a mapped wall along its own ray is
// dropped; in front of it, beside a silhouette edge or with no map it is kept.
#include <gtest/gtest.h>

#include <limits>

#include "radar_slam/ghost/behind_surface_filter.h"

using namespace radar_slam;

namespace {

class FixedPose : public PoseLookup {
 public:
  explicit FixedPose(Pose2D p, bool ok = true) : p_(p), ok_(ok) {}
  bool at(Time, Pose2D& out) const override {
    out = p_;
    return ok_;
  }
  bool empty() const override { return !ok_; }
  Time earliest() const override { return 0.0; }
  Time latest() const override { return 1e12; }

 private:
  Pose2D p_;
  bool ok_;
};

// A wall along y = 5 from x = -5 to 5 as DDAF beam points (odom), `times` scans.
void mapWall(BehindSurfaceFilter& f, double x0, double x1, double y, int times, Time t0 = 10.0) {
  std::vector<Point2D> pts;
  for (double x = x0; x <= x1 + 1e-9; x += 0.1) pts.push_back({x, y});
  for (int k = 0; k < times; ++k) f.addMapPoints(t0 + 0.05 * k, pts);
}

RadarPoint det(float x, float y) {
  RadarPoint p;
  p.x = x;
  p.y = y;
  p.unit = 0;
  return p;
}

std::vector<Mount> oneUnitAtOrigin() { return {Mount{}}; }

}  // namespace

TEST(BehindSurface, DropsBehindTheWallKeepsInFront) {
  BehindSurfaceOptions o;
  o.enabled = true;
  BehindSurfaceFilter f(oneUnitAtOrigin(), o);
  mapWall(f, -5, 5, 5.0, 3);
  Cloud c;
  c.stamp = 10.2;
  c.points = {det(0.f, 4.0f), det(0.f, 7.0f), det(2.f, 9.f), det(0.f, 5.3f)};
  std::vector<uint8_t> kept;
  f.apply(c, FixedPose({0, 0, 0}), &kept);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept[0], 1);  // in front of the wall
  EXPECT_EQ(kept[1], 0);  // 2 m behind it: a mirror image
  EXPECT_EQ(kept[2], 0);  // behind it, off the axis
  EXPECT_EQ(kept[3], 1);  // the wall itself (within the margin)
  EXPECT_EQ(c.points.size(), 2u);
  EXPECT_EQ(f.stats().dropped_behind_surface, 2u);
  EXPECT_EQ(f.stats().kept, 2u);
}

TEST(BehindSurface, TheRayIsTheUnitsAndThePoseMovesIt) {
  BehindSurfaceOptions o;
  o.enabled = true;
  // The unit 3 m to the left of base_link; the vehicle at x = 10 facing +y (yaw 90 deg).
  Mount m;
  m.y = 3.0;
  BehindSurfaceFilter f({m}, o);
  mapWall(f, 0, 4.5, 5.0, 3);  // a short wall, x in [0, 4.5] at y = 5 (odom)
  Cloud c;
  c.stamp = 10.2;
  // base_link (x fwd = +y odom, y left = -x odom): the unit is at odom (7, 0).
  // A detection at base (8, 6) is odom (4, 8): the ray (7,0)->(4,8) crosses y = 5 at x = 5.1: 0.6 m past the wall's end.
  // A detection at base (8, 8) is odom (2, 8): the ray crosses y = 5 at x = 3.9: through the wall, 0.6 m from its end.
  c.points = {det(8.f, 6.f), det(8.f, 8.f)};
  std::vector<uint8_t> kept;
  f.apply(c, FixedPose({10, 0, kPi / 2}), &kept);
  EXPECT_EQ(kept[0], 1);
  EXPECT_EQ(kept[1], 0);
}

TEST(BehindSurface, SilhouetteEdgeDoesNotBlockButTheCrossingTestIsWhatKeepsIt) {
  BehindSurfaceOptions o;
  o.enabled = true;
  BehindSurfaceFilter f(oneUnitAtOrigin(), o);
  // A car side from x = 0.1 to 4 at y = 5: its end is 0.1 m beside the ray x = 0 (within lateral_tolerance).
  mapWall(f, 0.1, 4, 5.0, 3);
  Cloud c;
  c.stamp = 10.2;
  c.points = {det(0.f, 8.f)};
  f.apply(c, FixedPose({0, 0, 0}));
  EXPECT_EQ(c.points.size(), 1u) << "a one-sided surface beside the ray blocked it";
  o.shadow_angle = 0.0;  // without the shadow test (and no crossing test) the same point is dropped
  BehindSurfaceFilter g(oneUnitAtOrigin(), o);
  mapWall(g, 0.1, 4, 5.0, 3);
  Cloud d;
  d.stamp = 10.2;
  d.points = {det(0.f, 8.f)};
  g.apply(d, FixedPose({0, 0, 0}));
  EXPECT_TRUE(d.points.empty());
}

// The direct detections the stage used to drop (measured on five simulated laps:
// 61 % of them lie, as measured, just behind a nearer car or column, a median
// 0.8 deg past its edge: the radar's azimuth noise): the ray passes 0.3 m inside
// a car's end, where the crossing test saw map points on both sides.
TEST(BehindSurface, DetectionJustPastAnEdgeIsKeptByTheShadowTest) {
  BehindSurfaceOptions o;
  o.enabled = true;
  auto run = [&](const BehindSurfaceOptions& oo) {
    BehindSurfaceFilter f(oneUnitAtOrigin(), oo);
    mapWall(f, -4, 0.3, 5.0, 3);  // a car's end face, x in [-4, 0.3] at y = 5
    Cloud c;
    c.stamp = 10.2;
    c.points = {det(0.f, 9.f)};
    f.apply(c, FixedPose({0, 0, 0}));
    return c.points.size();
  };
  EXPECT_EQ(run(o), 1u) << "the rays beside it on the free side are not blocked";
  BehindSurfaceOptions old = o;  // the previous test: own ray only, with the crossing test
  old.shadow_angle = 0.0;
  old.crossing_offset = 0.2;
  EXPECT_EQ(run(old), 0u);
}

// A mirror image behind a wall seen at 20 deg to the ray: the crossing test found
// the wall's points near the ray all on one side and kept it; the shadow test drops it.
TEST(BehindSurface, MirrorBehindAnObliqueWallIsDropped) {
  BehindSurfaceOptions o;
  o.enabled = true;
  auto run = [&](const BehindSurfaceOptions& oo) {
    BehindSurfaceFilter f(oneUnitAtOrigin(), oo);
    std::vector<Point2D> wall;
    for (double t = -6; t <= 12; t += 0.1) wall.push_back({t * std::sin(deg2rad(20.0)), 5.0 + t * std::cos(deg2rad(20.0))});
    for (int k = 0; k < 3; ++k) f.addMapPoints(10.0 + 0.05 * k, wall);
    Cloud c;
    c.stamp = 10.2;
    c.points = {det(0.f, 12.f), det(0.f, 4.5f)};  // 7 m behind the wall; in front of it
    std::vector<uint8_t> kept;
    f.apply(c, FixedPose({0, 0, 0}), &kept);
    return kept;
  };
  const auto now = run(o);
  EXPECT_EQ(now[0], 0);
  EXPECT_EQ(now[1], 1);
  BehindSurfaceOptions old = o;
  old.shadow_angle = 0.0;
  old.crossing_offset = 0.2;
  EXPECT_EQ(run(old)[0], 1) << "the crossing test refused the oblique wall";
}

TEST(BehindSurface, NoMapNoOdometryNoMountAreKeptAndCounted) {
  BehindSurfaceOptions o;
  o.enabled = true;
  BehindSurfaceFilter f(oneUnitAtOrigin(), o);
  Cloud c;
  c.stamp = 10.0;
  c.points = {det(0.f, 7.f)};
  f.apply(c, FixedPose({0, 0, 0}));
  EXPECT_EQ(c.points.size(), 1u);
  EXPECT_EQ(f.stats().kept_no_map, 1u);
  mapWall(f, -5, 5, 5.0, 3);
  for (int i = 0; i < o.rebuild_every; ++i) {  // the kd-tree is rebuilt every rebuild_every clouds
    Cloud e;
    e.stamp = 10.1;
    f.apply(e, FixedPose({0, 0, 0}));
  }
  Cloud d;
  d.stamp = 10.2;
  RadarPoint far_unit = det(0.f, 7.f);
  far_unit.unit = 3;  // no mount
  d.points = {det(0.f, 7.f), far_unit};
  f.apply(d, FixedPose({0, 0, 0}, /*ok=*/false));
  EXPECT_EQ(d.points.size(), 2u);
  EXPECT_EQ(f.stats().kept_no_odometry, 1u);
  EXPECT_EQ(f.stats().kept_no_mount, 1u);
}

TEST(BehindSurface, OldMapPointsLeaveAndWeakVoxelsAreNoSurface) {
  BehindSurfaceOptions o;
  o.enabled = true;
  o.rebuild_every = 1;
  BehindSurfaceFilter f(oneUnitAtOrigin(), o);
  mapWall(f, -5, 5, 5.0, 1);  // one hit per voxel: below min_hits (2)
  Cloud c;
  c.stamp = 10.1;
  c.points = {det(0.f, 7.f)};
  f.apply(c, FixedPose({0, 0, 0}));
  EXPECT_EQ(c.points.size(), 1u);
  mapWall(f, -5, 5, 5.0, 3, 10.0);
  std::vector<Point2D> elsewhere{{50, 50}};
  f.addMapPoints(10.0 + o.map_window + 1.0, elsewhere);  // time moves on: the wall is too old
  Cloud d;
  d.stamp = 14.5;
  d.points = {det(0.f, 7.f)};
  f.apply(d, FixedPose({0, 0, 0}));
  EXPECT_EQ(d.points.size(), 1u);
}

TEST(BehindSurface, OptionsAreChecked) {
  BehindSurfaceOptions o;
  EXPECT_THROW(BehindSurfaceOptions::table().set(o, "voxel", "0", "--set ghost."), OptionError);
  EXPECT_THROW(BehindSurfaceOptions::table().set(o, "map_source", "slam", "--set ghost."), OptionError);
  EXPECT_THROW(BehindSurfaceOptions::table().set(o, "min_hits", "0", "--set ghost."), OptionError);
  EXPECT_THROW(BehindSurfaceOptions::table().set(o, "shadow_angle", "31", "--set ghost."), OptionError);
  EXPECT_THROW(BehindSurfaceOptions::table().set(o, "shadow_rays", "0", "--set ghost."), OptionError);
  BehindSurfaceOptions::table().set(o, "map_source", "detections", "--set ghost.");
  EXPECT_EQ(o.map_source, GhostMapSource::kDetections);
  BehindSurfaceOptions bad;
  bad.lateral_tolerance = -1.0;
  EXPECT_THROW(BehindSurfaceFilter(oneUnitAtOrigin(), bad), OptionError);
}

// Map points that are NaN, Inf or beyond the 32-bit voxel grid (a garbage
// cloud, a tiny voxel) are refused and counted, never turned into a cell; a
// wall at negative coordinates is mapped and blocks like one at positive ones.
TEST(BehindSurface, AbsurdMapPointsAreRefusedAndNegativeCellsWork) {
  BehindSurfaceOptions o;
  o.enabled = true;
  BehindSurfaceFilter f(oneUnitAtOrigin(), o);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  f.addMapPoints(10.0, {{nan, 1.0}, {1.0, inf}, {-inf, 0.0}, {1e30, 0.0}, {0.0, -1e12}});
  EXPECT_EQ(f.stats().map_points_refused, 5u);
  std::vector<Point2D> wall;  // y = -4.95, x from -4.95 to 4.95: the centres of 100 distinct 0.1 m cells
  for (int k = -50; k < 50; ++k) wall.push_back({(k + 0.5) * 0.1, -4.95});
  for (int n = 0; n < 3; ++n) f.addMapPoints(10.0 + 0.05 * n, wall);
  Cloud c;
  c.stamp = 10.2;
  c.points = {det(0.f, -4.0f), det(0.f, -7.0f)};
  std::vector<uint8_t> kept;
  f.apply(c, FixedPose({0, 0, 0}), &kept);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], 1);  // in front of the wall
  EXPECT_EQ(kept[1], 0);  // behind it
  EXPECT_EQ(f.stats().map_points, 100u);  // the wall's 100 voxels, nothing from the refused points
  EXPECT_EQ(f.stats().map_points_refused, 5u);
}
