// LandmarkDetector (PCL clustering in x, y, RCS with time consistency and
// isolation) and the precision/recall scoring, on synthetic DDAF points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "radar_slam/landmarks/landmark_detector.h"
#include "radar_slam/landmarks/landmark_eval.h"

using namespace radar_slam;

namespace {

// A point reflector at (x, y): one DDAF point per scan, jittered by `sd`.
void addReflector(std::vector<LandmarkInput>& s, std::mt19937& rng, double x, double y, double rcs, double sd) {
  std::normal_distribution<double> n(0.0, sd), r(0.0, 1.5);
  s.push_back({static_cast<float>(x + n(rng)), static_cast<float>(y + n(rng)), static_cast<float>(rcs + r(rng))});
}

// A car side: points every 0.25 m along x from x0 to x1 at y, of the given RCS.
void addCarSide(std::vector<LandmarkInput>& s, double x0, double x1, double y, double rcs) {
  for (double x = x0; x <= x1 + 1e-9; x += 0.25)
    s.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(rcs)});
}

}  // namespace

TEST(LandmarkDetector, FindsAnIsolatedStrongReflectorAndNotAWallOrACar) {
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(3);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 5.0, 2.0, 15.0, 0.05);  // three beams hit it
    addCarSide(s, 10.0, 14.5, -3.0, 13.0);    // a car side as strong as the reflector, extended
    addCarSide(s, -20.0, 20.0, 8.0, -2.0);    // a weak wall
    det.addScan(1.0 + 0.05 * k, s);
  }
  det.flush();
  const auto lms = det.landmarks();
  ASSERT_EQ(lms.size(), 1u);
  EXPECT_NEAR(lms[0].x, 5.0, 0.05);
  EXPECT_NEAR(lms[0].y, 2.0, 0.05);
  EXPECT_NEAR(lms[0].rcs, 15.0, 1.0);
  EXPECT_GE(lms[0].observations, o.min_observations);
  EXPECT_GT(lms[0].cov[0], 0.0);
  EXPECT_GT(lms[0].cov[2], 0.0);
  const LandmarkStats& st = det.stats();
  EXPECT_EQ(st.scans, 200u);
  EXPECT_GT(st.rejected_extent + st.rejected_crowded, 0u);  // the car side and the wall were judged and refused
  EXPECT_GT(st.points_weak, 0u);                            // the wall is below min_point_rcs
  EXPECT_EQ(st.created, 1u);
}

TEST(LandmarkDetector, TimeConsistencyRefusesAFlash) {
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(5);
  std::vector<LandmarkInput> s;
  // 60 points at one spot, but all in 3 scans (a glint): below min_cycles = 10.
  for (int k = 0; k < 40; ++k) {
    s.clear();
    if (k < 3)
      for (int i = 0; i < 20; ++i) addReflector(s, rng, 1.0, 1.0, 20.0, 0.03);
    det.addScan(k * 0.05, s);
  }
  det.flush();
  EXPECT_TRUE(det.landmarks().empty());
  EXPECT_GT(det.stats().rejected_few_cycles, 0u);
  EXPECT_EQ(det.stats().accepted, 0u);
}

TEST(LandmarkDetector, WeakReflectorIsRefusedByMeanRcs) {
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(7);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 3.0, 0.0, o.min_mean_rcs - 4.0, 0.05);
    det.addScan(k * 0.05, s);
  }
  det.flush();
  EXPECT_TRUE(det.landmarks().empty());
  EXPECT_GT(det.stats().rejected_weak, 0u);
}

TEST(LandmarkDetector, ReflectorBesideACarIsCrowdedButRcsAxisKeepsItApart) {
  // A reflector 0.5 m from a car's side of equal RCS: the ring holds the car's points.
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(9);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 12.0, -2.5, 15.0, 0.03);
    addCarSide(s, 10.0, 14.5, -3.0, 8.0);
    det.addScan(k * 0.05, s);
  }
  det.flush();
  EXPECT_TRUE(det.landmarks().empty());
  EXPECT_GT(det.stats().rejected_crowded, 0u);
  // Without the isolation test the same reflector is found, apart from the car.
  o.max_ring_ratio = 1e6;
  LandmarkDetector loose(o);
  std::mt19937 rng2(9);
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng2, 12.0, -2.5, 15.0, 0.03);
    addCarSide(s, 10.0, 14.5, -3.0, 8.0);
    loose.addScan(k * 0.05, s);
  }
  loose.flush();
  ASSERT_EQ(loose.landmarks().size(), 1u);
  EXPECT_NEAR(loose.landmarks()[0].y, -2.5, 0.05);
}

namespace {
// The garage's north-east pair (0.78 m apart, 0.08 m edges): each is inside the other's ring.
std::vector<Landmark> runPair(const LandmarkOptions& o, LandmarkStats* st = nullptr) {
  LandmarkDetector det(o);
  std::mt19937 rng(11);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) {
      addReflector(s, rng, 41.2, 19.6, 14.0, 0.04);
      addReflector(s, rng, 42.0, 19.0, 14.0, 0.04);
    }
    det.addScan(k * 0.05, s);
  }
  det.flush();
  if (st) *st = det.stats();
  return det.landmarks();
}
}  // namespace

TEST(LandmarkDetector, TwoReflectorsOneMetreApartStayTwo) {
  LandmarkOptions o;  // the defaults: the ring leaves out the other reflector's points
  ASSERT_EQ(o.ring_skip_candidates, 1);
  LandmarkStats st;
  const auto lms = runPair(o, &st);
  ASSERT_EQ(lms.size(), 2u);
  EXPECT_EQ(st.rejected_crowded, 0u);
  const DetectionScore sc = scoreLandmarks({{lms[0].x, lms[0].y}, {lms[1].x, lms[1].y}}, {{41.2, 19.6}, {42.0, 19.0}}, 0.3);
  EXPECT_EQ(sc.true_positives, 2u);
  EXPECT_DOUBLE_EQ(sc.precision, 1.0);
  EXPECT_DOUBLE_EQ(sc.recall, 1.0);
  // Counting them in each other's ring, the isolation test refuses both.
  o.ring_skip_candidates = 0;
  EXPECT_TRUE(runPair(o, &st).empty());
  EXPECT_GT(st.rejected_crowded, 0u);
  // ... unless the ring is not tested at all.
  o.max_ring_ratio = 1e6;
  EXPECT_EQ(runPair(o).size(), 2u);
}

TEST(LandmarkDetector, ACarCornerStaysCrowdedWhenTheRingSkipsCandidates) {
  // A corner as strong as a reflector where two car sides meet: its ring holds the sides' weaker
  // points, which are no candidates (below min_mean_rcs), so skipping candidates does not free it.
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(13);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 10.0, -3.0, 15.0, 0.03);
    addCarSide(s, 10.5, 14.5, -3.0, 6.0);                 // the long side, east of the corner
    for (double y = -2.5; y <= -1.2 + 1e-9; y += 0.25)    // the short side, north of it
      s.push_back({10.0f, static_cast<float>(y), 6.0f});
    det.addScan(k * 0.05, s);
  }
  det.flush();
  EXPECT_TRUE(det.landmarks().empty());
  EXPECT_GT(det.stats().rejected_crowded, 0u);
  EXPECT_EQ(det.stats().accepted, 0u);
}

TEST(LandmarkDetector, PlacedAgainTheLandmarksFollowABetterPoseEstimate) {
  // One reflector at (5, 2), but the input frame drifts 0.6 m along x from scan 200 on (more than
  // association_distance): in the input frame it is two landmarks.
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::mt19937 rng(17);
  std::vector<LandmarkInput> s;
  const double t_jump = 1.0 + 0.05 * 200;
  for (int k = 0; k < 400; ++k) {
    s.clear();
    const double drift = k < 200 ? 0.0 : 0.6;
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 5.0 + drift, 2.0, 15.0, 0.03);
    det.addScan(1.0 + 0.05 * k, s);
  }
  det.flush();
  const auto raw = det.landmarks();
  ASSERT_EQ(raw.size(), 2u);
  // Placed by the identity, they are landmarks() exactly.
  const auto same = det.placedLandmarks([](Time, double&, double&) { return true; });
  ASSERT_EQ(same.size(), raw.size());
  for (size_t k = 0; k < raw.size(); ++k) {
    EXPECT_EQ(same[k].id, raw[k].id);
    EXPECT_EQ(same[k].observations, raw[k].observations);
    EXPECT_EQ(same[k].points, raw[k].points);
    EXPECT_NEAR(same[k].x, raw[k].x, 1e-9);
    EXPECT_NEAR(same[k].y, raw[k].y, 1e-9);
    EXPECT_NEAR(same[k].rcs, raw[k].rcs, 1e-9);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(same[k].cov[c], raw[k].cov[c], 1e-9);
  }
  // Placed by a pose estimate that knows the drift, they are one, at the reflector, with every observation.
  // (A clustering just after the jump still holds scans of before it: placed by its stamp it is off by
  // up to 0.6 m, and the 40-scan window makes a few such.)
  const auto fixed = det.placedLandmarks([&](Time t, double& x, double&) {
    if (t >= t_jump) x -= 0.6;
    return true;
  });
  ASSERT_EQ(fixed.size(), 1u);
  EXPECT_EQ(fixed[0].id, raw[0].id);
  EXPECT_EQ(fixed[0].observations, raw[0].observations + raw[1].observations);
  EXPECT_NEAR(fixed[0].x, 5.0, 0.1);
  EXPECT_NEAR(fixed[0].y, 2.0, 0.02);
  // Observations without a pose are left out; with none, no landmark.
  const auto first_half = det.placedLandmarks([&](Time t, double&, double&) { return t < t_jump; });
  ASSERT_EQ(first_half.size(), 1u);
  EXPECT_NEAR(first_half[0].x, 5.0, 0.02);
  EXPECT_LT(first_half[0].last_seen, t_jump);
  EXPECT_TRUE(det.placedLandmarks([](Time, double&, double&) { return false; }).empty());
  // A placer that returns NaN is as one that cannot place.
  EXPECT_TRUE(det.placedLandmarks([](Time, double& x, double&) {
                   x = std::nan("");
                   return true;
                 }).empty());
}

namespace {
// A reflector at (5, 2) in front of a wall along y = 8 (jittered points every 0.25 m, 2 dBsm), and its mirror
// image at (5, 14) behind the wall, seen from a vehicle driving along y = 0; `views`: give the scans'
// viewpoints.
LandmarkDetector runMirror(const LandmarkOptions& o, bool views, float wall_rcs = 2.0f) {
  LandmarkDetector det(o);
  std::mt19937 rng(17);
  std::normal_distribution<double> j(0.0, 0.03);
  std::vector<LandmarkInput> s;
  for (int k = 0; k < 200; ++k) {
    s.clear();
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 5.0, 2.0, 15.0, 0.03);
    for (int i = 0; i < 3; ++i) addReflector(s, rng, 5.0, 14.0, 15.0, 0.03);
    for (double x = -10.0; x <= 20.0 + 1e-9; x += 0.25)
      s.push_back({static_cast<float>(x + j(rng)), static_cast<float>(8.0 + j(rng)), wall_rcs});
    const Point2D at{-5.0 + 0.05 * k, 0.0};
    det.addScan(k * 0.05, s, views ? std::optional<Point2D>(at) : std::nullopt);
  }
  det.flush();
  return det;
}
}  // namespace

TEST(LandmarkDetector, TheSightGateRefusesAMirrorImageBehindAWall) {
  LandmarkOptions o;
  o.max_blocked_views = 1.0;  // the gate off: both are landmarks
  EXPECT_EQ(runMirror(o, true).landmarks().size(), 2u);
  o = LandmarkOptions();  // the defaults
  ASSERT_LT(o.max_blocked_views, 1.0);
  const LandmarkDetector det = runMirror(o, true);
  const auto lms = det.landmarks();
  ASSERT_EQ(lms.size(), 1u);
  EXPECT_NEAR(lms[0].x, 5.0, 0.05);
  EXPECT_NEAR(lms[0].y, 2.0, 0.05);  // the one in front of the wall
  EXPECT_GT(det.stats().rejected_behind_surface, 0u);
  EXPECT_EQ(det.stats().unjudged_sight, 0u);
  bool seen = false;
  for (const auto& c : det.lastClusters())
    if (c.verdict == ClusterInfo::Verdict::kBehindSurface) {
      seen = true;
      EXPECT_NEAR(c.y, 14.0, 0.1);
      EXPECT_GT(c.blocked, c.views / 2);
      EXPECT_STREQ(clusterVerdictName(c.verdict), "behind_surface");
    }
  EXPECT_TRUE(seen);
  // Without viewpoints nothing is judged: counted, and both stay.
  const LandmarkDetector blind = runMirror(o, false);
  EXPECT_EQ(blind.landmarks().size(), 2u);
  EXPECT_GT(blind.stats().unjudged_sight, 0u);
  EXPECT_EQ(blind.stats().rejected_behind_surface, 0u);
  // A wall of weak clutter (snow, below sight_min_rcs) does not block.
  EXPECT_EQ(runMirror(o, true, -15.0f).landmarks().size(), 2u);
  // Margins that leave nothing of the lines of sight (both clusters within 2 x 9 m): not judged either.
  o.sight_margin = 9.0;
  const LandmarkDetector near = runMirror(o, true);
  EXPECT_EQ(near.landmarks().size(), 2u);
  EXPECT_GT(near.stats().unjudged_sight, 0u);
}

TEST(LandmarkDetector, NonFinitePointsAreCountedNotClustered) {
  LandmarkOptions o;
  LandmarkDetector det(o);
  std::vector<LandmarkInput> s{{NAN, 1.0f, 20.0f}, {1.0f, INFINITY, 20.0f}, {1.0f, 1.0f, NAN}};
  for (int k = 0; k < 50; ++k) det.addScan(k * 0.05, s);
  det.flush();
  EXPECT_EQ(det.stats().points, 150u);
  EXPECT_EQ(det.stats().points_weak, 150u);
  EXPECT_EQ(det.stats().clusters, 0u);
  EXPECT_TRUE(det.landmarks().empty());
}

TEST(LandmarkOptions, TableRefusesOutOfRangeAndInconsistentValues) {
  LandmarkOptions o;
  EXPECT_NO_THROW(o.validate());
  EXPECT_THROW(LandmarkOptions::table().set(o, "cluster_tolerance", "0", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "window", "0", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "nope", "1", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "max_extent", "abc", "--set landmarks."), OptionError);
  LandmarkOptions bad;
  bad.min_cycles = bad.window + 1;
  try {
    LandmarkDetector d(bad);
    FAIL() << "min_cycles > window accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("landmarks.min_cycles"), std::string::npos) << e.what();
  }
  LandmarkOptions ring;
  ring.ring_outer = ring.ring_inner / 2;
  EXPECT_THROW(ring.validate(), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "max_blocked_views", "1.5", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "sight_tolerance", "0", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "sight_min_points", "0", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "sight_margin", "nan", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "sight_min_rcs", "inf", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(o, "sight_views", "0", "--set landmarks."), OptionError);
  LandmarkOptions set;
  LandmarkOptions::table().set(set, "min_mean_rcs", "7.5", "--set landmarks.");
  EXPECT_DOUBLE_EQ(set.min_mean_rcs, 7.5);
}

TEST(LandmarkEval, OneToOneMatchingCountsDuplicatesAsFalsePositives) {
  const std::vector<Point2D> truth{{0, 0}, {10, 0}};
  // Two detections of the first truth, none of the second, one far away.
  const DetectionScore s = scoreLandmarks({{0.1, 0}, {-0.2, 0.1}, {5, 5}}, truth, 0.3);
  EXPECT_EQ(s.detected, 3u);
  EXPECT_EQ(s.true_positives, 1u);
  EXPECT_EQ(s.truths_found, 1u);
  EXPECT_NEAR(s.precision, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.recall, 0.5, 1e-12);
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_NEAR(s.errors[0], 0.1, 1e-12);  // the nearer one is the match
  // Exactly at the radius matches; beyond does not.
  EXPECT_EQ(scoreLandmarks({{0.3, 0}}, truth, 0.3).true_positives, 1u);
  EXPECT_EQ(scoreLandmarks({{0.31, 0}}, truth, 0.3).true_positives, 0u);
  const DetectionScore none = scoreLandmarks({}, truth, 0.3);
  EXPECT_EQ(none.precision, 0.0);
  EXPECT_EQ(none.recall, 0.0);
}

TEST(LandmarkEval, PointScoringIsManyToOne) {
  const std::vector<Point2D> truth{{0, 0}, {10, 0}};
  const DetectionScore s = scorePoints({{0.1, 0}, {-0.2, 0.1}, {5, 5}, {10.25, 0}}, truth, 0.3);
  EXPECT_EQ(s.true_positives, 3u);
  EXPECT_EQ(s.truths_found, 2u);
  EXPECT_NEAR(s.precision, 0.75, 1e-12);
  EXPECT_NEAR(s.recall, 1.0, 1e-12);
}

TEST(LandmarkEval, AFalseLandmarkIsToldByItsNearestObject) {
  // A car (closed 4.5 m x 1.8 m rectangle), a pole (one point), a wall (an open polyline).
  const std::vector<NamedOutline> objects{
      {"car_a", "car", {{0, 0}, {1.8, 0}, {1.8, 4.5}, {0, 4.5}}, true},
      {"pole_m", "pole", {{10, 10}}, false},
      {"wall_n", "wall", {{-5, 20}, {5, 20}, {5, 25}}, false}};
  double d = -1;
  EXPECT_EQ(nearestObject({-0.1, 2.0}, objects, &d), 0);  // beside the car's west side
  EXPECT_NEAR(d, 0.1, 1e-12);
  EXPECT_EQ(nearestObject({0.9, 2.0}, objects, &d), 0);  // inside the car
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(nearestObject({2.0, 5.0}, objects, &d), 0);  // past a corner: to the corner
  EXPECT_NEAR(d, std::hypot(0.2, 0.5), 1e-12);
  EXPECT_EQ(nearestObject({10.1, 10.1}, objects, &d), 1);
  EXPECT_NEAR(d, std::hypot(0.1, 0.1), 1e-12);
  // The open wall has no inside: between its ends it is the distance to a segment.
  EXPECT_EQ(nearestObject({4.0, 22.0}, objects, &d), 2);
  EXPECT_NEAR(d, 1.0, 1e-12);
  // The wall is not closed: (-5, 20) to (5, 25) is no edge of it.
  EXPECT_NEAR(distanceToOutline({0.0, 22.5}, objects[2]), 2.5, 1e-12);
  EXPECT_EQ(nearestObject({0, 0}, {}, &d), -1);
  EXPECT_TRUE(std::isinf(d));
  EXPECT_TRUE(std::isinf(distanceToOutline({0, 0}, NamedOutline{})));
}

TEST(LandmarkDetector, TheExtentGateCanGrowWithTheRangeFromTheVehicle) {
  // A reflector 12 m from the vehicle along x, its points spread evenly over +-0.4 m across the line of sight
  // (cross-range error at range) and 2 cm along it: RMS radius about 0.23 m, over max_extent 0.2 m.
  auto run = [](double per_metre, bool with_viewpoint) {
    LandmarkOptions o;
    o.extent_per_metre = per_metre;
    LandmarkDetector det(o);
    std::mt19937 rng(5);
    std::vector<LandmarkInput> s;
    for (int k = 0; k < 200; ++k) {
      s.clear();
      std::uniform_real_distribution<double> across(-0.4, 0.4);
      std::normal_distribution<double> along(0.0, 0.02), rcs(15.0, 1.5);
      for (int i = 0; i < 3; ++i)
        s.push_back({static_cast<float>(12.0 + along(rng)), static_cast<float>(across(rng)),
                     static_cast<float>(rcs(rng))});
      det.addScan(1.0 + 0.05 * k, s, with_viewpoint ? std::optional<Point2D>(Point2D{0.0, 0.0}) : std::nullopt);
    }
    det.flush();
    return std::make_pair(det.landmarks().size(), det);
  };
  const auto off = run(0.0, true);
  EXPECT_EQ(off.first, 0u);
  EXPECT_GT(off.second.stats().rejected_extent, 0u);
  ASSERT_FALSE(off.second.lastClusters().empty());
  EXPECT_NEAR(off.second.lastClusters()[0].range, 12.0, 0.1);  // the mean range is measured either way
  EXPECT_GT(off.second.lastClusters()[0].extent, 0.2);
  const auto on = run(0.025, true);  // allowed: 0.025 * 12 = 0.3 m
  ASSERT_EQ(on.first, 1u);
  EXPECT_NEAR(on.second.landmarks()[0].x, 12.0, 0.05);
  EXPECT_EQ(on.second.stats().rejected_extent, 0u);
  const auto blind = run(0.025, false);  // no viewpoint, no range: max_extent alone
  EXPECT_EQ(blind.first, 0u);
  EXPECT_TRUE(std::isnan(blind.second.lastClusters()[0].range));
  const auto small = run(0.01, true);  // 0.12 m is less than max_extent: max_extent stands
  EXPECT_EQ(small.first, 0u);
  // The option is bounded.
  LandmarkOptions bad;
  EXPECT_THROW(LandmarkOptions::table().set(bad, "extent_per_metre", "-0.1", "--set landmarks."), OptionError);
  EXPECT_THROW(LandmarkOptions::table().set(bad, "extent_per_metre", "nan", "--set landmarks."), OptionError);
}
