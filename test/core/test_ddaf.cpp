// DDAF and the closest converter on synthetic scenes with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "radar_slam/ddaf/scan_converter.h"

using namespace radar_slam;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Constant speed v and yaw rate w from the origin at t = 0.
Pose2D truePose(double t, double v, double w) {
  if (std::fabs(w) < 1e-12) return {v * t, 0.0, 0.0};
  return {v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t)), w * t};
}

PoseHistory trajectory(double v, double w, double t0, double t1, double dt = 0.02) {
  PoseHistory h(1e9);
  for (double t = t0; t <= t1 + 1e-9; t += dt) h.add(t, truePose(t, v, w));
  return h;
}

// One cloud at `stamp`: world points seen by `unit` at stamp + t_unit.
struct Obs {
  double x, y;  // world (odom)
  float rcs;
  uint8_t unit;
};
Cloud cloudOf(double stamp, const std::vector<Obs>& obs, double v, double w) {
  Cloud c;
  c.stamp = stamp;
  for (const auto& o : obs) {
    const double t = 0.0125 * o.unit;
    const Pose2D p = truePose(stamp + t, v, w);
    const Point2D b = transform(inverse(p), o.x, o.y);
    RadarPoint q;
    q.x = static_cast<float>(b.x);
    q.y = static_cast<float>(b.y);
    q.rcs = o.rcs;
    q.t = static_cast<float>(t);
    q.unit = o.unit;
    c.points.push_back(q);
  }
  return c;
}

int sectorOf(double angle, double alpha_deg = 2.0) {
  return static_cast<int>(std::floor((angle + kPi) / deg2rad(alpha_deg)));
}

ConverterOptions ddafOptions() {
  ConverterOptions o;
  o.scan_timing = ScanTiming::kInstant;
  return o;
}

}  // namespace

TEST(SectorLookup, AgreesWithAtan2) {
  SectorLookup lut(180);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(-kPi, kPi), r(0.1, 20.0);
  int mismatches = 0;
  for (int i = 0; i < 200000; ++i) {
    const double th = a(rng), rr = r(rng);
    const float x = static_cast<float>(rr * std::cos(th)), y = static_cast<float>(rr * std::sin(th));
    const double th_f = std::atan2(static_cast<double>(y), static_cast<double>(x));
    const int expected = std::min(179, sectorOf(th_f));
    const int got = lut.sector(x, y);
    if (got != expected) {
      // Only allowed within float precision of a sector boundary.
      const double frac = (th_f + kPi) / deg2rad(2.0);
      EXPECT_LT(std::fabs(frac - std::round(frac)), 1e-4) << "theta " << th_f << " got " << got << " want " << expected;
      ++mismatches;
    }
  }
  EXPECT_LT(mismatches, 20);
  EXPECT_EQ(lut.sector(-1.0f, -1e-9f), 0);   // just above -pi
  EXPECT_EQ(lut.sector(-1.0f, 1e-9f), 179);  // just below +pi
  EXPECT_EQ(lut.sector(1.0f, 0.0f), 90);     // 0 rad
}

TEST(Ddaf, OptionsOutOfRangeAreRefusedByName) {
  auto refused = [](auto mutate, const char* name) {
    ConverterOptions o;
    mutate(o);
    try {
      ScanConverter c(o);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + name + "'"), std::string::npos) << e.what();
    }
  };
  refused([](ConverterOptions& o) { o.buffer_size = 0; }, "buffer_size");
  refused([](ConverterOptions& o) { o.angular_resolution = 7.0; }, "angular_resolution");
  refused([](ConverterOptions& o) { o.bin_length = 0.0; }, "bin_length");
  refused([](ConverterOptions& o) { o.max_range = -1.0; }, "max_range");
  refused([](ConverterOptions& o) { o.lnib = 0; }, "lnib");
  refused([](ConverterOptions& o) { o.min_rcs = -70.0; }, "min_rcs");
  refused([](ConverterOptions& o) { o.min_rcs = std::numeric_limits<double>::quiet_NaN(); }, "min_rcs");
  // The modes are enums: a name that is not one is refused where it is parsed,
  // and a value that names none (a cast) by validate().
  for (const auto& kv : std::vector<std::pair<std::string, std::string>>{{"converter", "median"}, {"scan_timing", "late"}}) {
    ConverterOptions o;
    try {
      ConverterOptions::table().set(o, kv.first, kv.second);
      ADD_FAILURE() << kv.first << "=" << kv.second << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + kv.first + "'"), std::string::npos) << e.what();
    }
  }
  refused([](ConverterOptions& o) { o.kind = static_cast<ConverterKind>(7); }, "converter");
  refused([](ConverterOptions& o) { o.scan_timing = static_cast<ScanTiming>(-1); }, "scan_timing");
  ConverterOptions d;
  EXPECT_EQ(d.buffer_size, 20);
  EXPECT_DOUBLE_EQ(d.angular_resolution, 2.0);
  EXPECT_DOUBLE_EQ(d.bin_length, 0.5);
  EXPECT_DOUBLE_EQ(d.max_range, 12.0);
  EXPECT_EQ(d.lnib, 2);
  EXPECT_EQ(d.scan_timing, ScanTiming::kSweep);
  EXPECT_EQ(d.timingName(), "sweep");
  EXPECT_EQ(d.converterName(), "ddaf");
  ConverterOptions::table().set(d, "converter", "closest");
  ConverterOptions::table().set(d, "scan_timing", "instant");
  EXPECT_EQ(d.kind, ConverterKind::kClosest);
  EXPECT_EQ(d.scan_timing, ScanTiming::kInstant);
  for (const auto& doc : ConverterOptions::table().docs(false))
    if (doc.name == "converter") EXPECT_EQ(doc.value, "ddaf");  // --help shows the default by name
  EXPECT_EQ(d.beams(), 180);
}

// Thesis Tables 6.1 / 6.2: a straight wall 6.5 m to the left. DDAF gives
// consecutive ranges along the wall; the closest converter, which sees only
// the latest cloud's few detections, gives gaps and jumps.
TEST(Ddaf, StraightWallGivesConsecutiveRangesWhereClosestHasGapsAndJumps) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> along(-3.0, 3.0), u01(0.0, 1.0);
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 10.0);
  ConverterOptions od = ddafOptions();
  ConverterOptions oc = od;
  oc.kind = ConverterKind::kClosest;
  ScanConverter ddaf(od), closest(oc);
  ScanOutput sd, sc;
  int ddaf_scans = 0;
  double worst_ddaf = 0.0;
  int closest_gaps = 0, closest_jumps = 0, ddaf_gaps = 0;
  for (int k = 0; k < 60; ++k) {
    std::vector<Obs> obs;
    for (int i = 0; i < 16; ++i) {  // detections per cycle on this stretch of wall
      const double x = along(rng);
      if (u01(rng) < 0.1) {
        // a ghost behind the wall, inside the 12 m range (like Table 6.2's 10.53 and 11.45)
        obs.push_back({0.5 * x, 10.5 + u01(rng), 0.0f, 0});
      } else {
        obs.push_back({x, 6.5 + noise(rng), 5.0f, 0});
      }
    }
    const Cloud c = cloudOf(0.05 * k, obs, 0.0, 0.0);
    const auto st_d = ddaf.addCloud(c, odom, sd);
    const auto st_c = closest.addCloud(c, odom, sc);
    ASSERT_EQ(st_c, ScanConverter::Status::kScan);
    if (k < 19) {
      EXPECT_EQ(st_d, ScanConverter::Status::kBuffering);
      continue;
    }
    ASSERT_EQ(st_d, ScanConverter::Status::kScan);
    ++ddaf_scans;
    // Sectors fully inside the wall's angular span (about 70..110 deg).
    for (int s = sectorOf(deg2rad(72)); s <= sectorOf(deg2rad(108)); ++s) {
      const double th = sd.scan.angle(static_cast<size_t>(s));
      const double truth = 6.5 / std::sin(th);
      const double rd = sd.scan.ranges[static_cast<size_t>(s)];
      if (!std::isfinite(rd)) {
        ++ddaf_gaps;
      } else {
        worst_ddaf = std::max(worst_ddaf, std::fabs(rd - truth));
      }
      const double rc = sc.scan.ranges[static_cast<size_t>(s)];
      if (!std::isfinite(rc)) ++closest_gaps;
      else if (std::fabs(rc - truth) > 1.0) ++closest_jumps;
    }
  }
  EXPECT_EQ(ddaf_scans, 41);
  EXPECT_EQ(ddaf_gaps, 0);
  // Bias bound: the chosen 0.5 m bin truncates the sigma = 0.1 m noise (<= ~0.1 m
  // off the mean) and the wall's range changes by up to 0.08 m across a 2 deg sector.
  EXPECT_LT(worst_ddaf, 0.25);
  const int wall_sectors = 41 * (sectorOf(deg2rad(108)) - sectorOf(deg2rad(72)) + 1);
  EXPECT_GT(closest_gaps, wall_sectors / 5);  // many sectors of the latest cloud alone are empty
  EXPECT_GT(closest_jumps, 0);       // and some hold a ghost far behind the wall
}

TEST(Ddaf, LnibRemovesASingleDetection) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  for (int lnib : {1, 2}) {
    ConverterOptions o = ddafOptions();
    o.lnib = lnib;
    o.buffer_size = 1;
    ScanConverter c(o);
    ScanOutput out;
    ASSERT_EQ(c.addCloud(cloudOf(1.0, {{0.0, 5.0, 1.0f, 0}}, 0, 0), odom, out), ScanConverter::Status::kScan);
    const int s = sectorOf(kPi / 2);
    if (lnib == 1) {
      EXPECT_NEAR(out.scan.ranges[static_cast<size_t>(s)], 5.0, 1e-5);
    } else {
      EXPECT_TRUE(std::isinf(out.scan.ranges[static_cast<size_t>(s)]));
    }
    EXPECT_EQ(out.points.size(), lnib == 1 ? 1u : 0u);
  }
}

TEST(Ddaf, DensityNotCountPicksTheNearBin) {
  // 2 detections in the bin [1.0, 1.5) against 4 in [10.0, 10.5), all at 0 rad:
  // densities 2 / (2*2+1) vs 4 / (2*20+1): the near bin wins although it holds fewer.
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 1;
  ScanConverter c(o);
  ScanOutput out;
  const double a = deg2rad(0.5);
  std::vector<Obs> obs = {{1.1 * std::cos(a), 1.1 * std::sin(a), 1.0f, 0},
                          {1.3 * std::cos(a), 1.3 * std::sin(a), 3.0f, 0}};
  for (double r : {10.1, 10.2, 10.3, 10.4}) obs.push_back({r * std::cos(a), r * std::sin(a), 9.0f, 0});
  ASSERT_EQ(c.addCloud(cloudOf(1.0, obs, 0, 0), odom, out), ScanConverter::Status::kScan);
  const size_t s = static_cast<size_t>(sectorOf(a));
  EXPECT_NEAR(out.scan.ranges[s], 1.2, 1e-5);     // the mean of 1.1 and 1.3
  EXPECT_FLOAT_EQ(out.scan.intensities[s], 3.0f);  // the bin's maximum RCS, not the far bin's 9
}

TEST(Ddaf, RangeIsTheBinMeanAndRcsTheBinMaximum) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 1;
  ScanConverter c(o);
  ScanOutput out;
  const double a = deg2rad(-45.5);
  std::vector<Obs> obs;
  const double rs[] = {5.05, 5.2, 5.45};
  const float rcs[] = {-3.0f, 12.5f, 4.0f};
  for (int i = 0; i < 3; ++i) obs.push_back({rs[i] * std::cos(a), rs[i] * std::sin(a), rcs[i], 0});
  ASSERT_EQ(c.addCloud(cloudOf(1.0, obs, 0, 0), odom, out), ScanConverter::Status::kScan);
  const size_t s = static_cast<size_t>(sectorOf(a));
  EXPECT_NEAR(out.scan.ranges[s], (5.05 + 5.2 + 5.45) / 3.0, 1e-5);
  EXPECT_FLOAT_EQ(out.scan.intensities[s], 12.5f);
  for (size_t i = 0; i < out.scan.size(); ++i)
    if (i != s) EXPECT_TRUE(std::isinf(out.scan.ranges[i]));
}

// A world-fixed post seen while driving at 6 m/s and turning at 1 rad/s: in
// both timing modes the beam's point, placed in odom with the pose at the
// beam's own time, is where the post is.
TEST(Ddaf, BeamPointsLandOnTheWorldWhileMovingInBothTimingModes) {
  const double v = 6.0, w = 1.0;
  const PoseHistory odom = trajectory(v, w, -0.5, 6.0, 0.005);
  for (const ScanTiming timing : {ScanTiming::kSweep, ScanTiming::kInstant}) {
    ConverterOptions o;
    o.scan_timing = timing;
    o.buffer_size = 10;
    o.lnib = 1;
    ScanConverter c(o);
    ScanOutput out;
    std::vector<Obs> posts;
    for (int i = 0; i < 12; ++i) {
      const double ang = 2.0 * kPi * i / 12.0;
      posts.push_back({4.0 + 5.0 * std::cos(ang), 3.0 + 5.0 * std::sin(ang), 1.0f, static_cast<uint8_t>(i % 4)});
    }
    int checked = 0;
    for (int k = 0; k < 40; ++k) {
      // Only posts within 12 m of the vehicle are binned.
      // A cloud every scan period (the default: the documented 72 ms cycle).
      if (c.addCloud(cloudOf(o.scan_time * k, posts, v, w), odom, out) != ScanConverter::Status::kScan) continue;
      EXPECT_DOUBLE_EQ(out.scan.time_increment, timing == ScanTiming::kSweep ? o.scan_time / 180 : 0.0);
      for (const auto& bp : out.points) {
        // The beam point is at the sector centre: within half a sector of the post.
        double best = 1e9;
        for (const auto& p : posts) best = std::min(best, std::hypot(bp.x - p.x, bp.y - p.y));
        const double r_max = 12.0;
        EXPECT_LT(best, r_max * deg2rad(1.0) + 0.02) << static_cast<int>(timing);
        ++checked;
      }
    }
    EXPECT_GT(checked, 100) << static_cast<int>(timing);
  }
}

TEST(Ddaf, OdometryMustCoverTheDetectionTimes) {
  const PoseHistory odom = trajectory(1.0, 0.0, 0.0, 1.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 1;
  ScanConverter c(o);
  ScanOutput out;
  EXPECT_EQ(c.addCloud(cloudOf(1.0, {{5, 0, 0, 3}}, 1, 0), odom, out), ScanConverter::Status::kNeedOdometry);
  EXPECT_EQ(c.addCloud(cloudOf(-2.0, {{5, 0, 0, 0}}, 1, 0), odom, out), ScanConverter::Status::kNoOdometry);
  EXPECT_EQ(c.stats().dropped_no_odom, 1u);
  EXPECT_EQ(c.addCloud(cloudOf(0.5, {{5, 0, 0, 0}, {5, 1, 0, 0}}, 1, 0), odom, out), ScanConverter::Status::kScan);
}

TEST(Ddaf, NonFiniteDetectionsAreDroppedAndCounted) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 1;
  o.lnib = 1;
  ScanConverter c(o);
  ScanOutput out;
  Cloud cl = cloudOf(1.0, {{3, 0, 0, 0}, {0, 3, 0, 0}}, 0, 0);
  cl.points[0].x = std::numeric_limits<float>::quiet_NaN();
  ASSERT_EQ(c.addCloud(cl, odom, out), ScanConverter::Status::kScan);
  EXPECT_EQ(c.stats().non_finite, 1u);
  EXPECT_EQ(out.points.size(), 1u);
}

// min_rcs: a weaker detection is not binned, so the sector's densest bin is
// chosen among the rest (here the far, strong one), and it is counted; the
// default (-64 dBsm, the ARS408's lowest) bins every detection it can send.
TEST(Ddaf, DetectionsBelowMinRcsAreNotBinnedAndCounted) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  const double a = deg2rad(0.5);
  std::vector<Obs> obs = {{1.1 * std::cos(a), 1.1 * std::sin(a), -15.0f, 0},
                          {1.3 * std::cos(a), 1.3 * std::sin(a), -14.5f, 0}};
  for (double r : {10.1, 10.2, 10.3, 10.4}) obs.push_back({r * std::cos(a), r * std::sin(a), 9.0f, 0});
  obs.push_back({0.0, 4.0, -64.0f, 0});
  obs.push_back({0.0, 4.1, -64.0f, 0});
  const size_t s = static_cast<size_t>(sectorOf(a)), up = static_cast<size_t>(sectorOf(kPi / 2));
  for (double floor : {-64.0, -14.0}) {
    ConverterOptions o = ddafOptions();
    o.buffer_size = 1;
    o.min_rcs = floor;
    ScanConverter c(o);
    ScanOutput out;
    ASSERT_EQ(c.addCloud(cloudOf(1.0, obs, 0, 0), odom, out), ScanConverter::Status::kScan);
    if (floor < -63.0) {
      EXPECT_NEAR(out.scan.ranges[s], 1.2, 1e-5);  // the near, weak bin is the densest
      EXPECT_NEAR(out.scan.ranges[up], 4.05, 1e-5);
      EXPECT_EQ(c.stats().below_min_rcs, 0u);
    } else {
      EXPECT_NEAR(out.scan.ranges[s], 10.25, 1e-5);  // without the weak ones: the strong far bin
      EXPECT_FLOAT_EQ(out.scan.intensities[s], 9.0f);
      EXPECT_TRUE(std::isinf(out.scan.ranges[up]));
      EXPECT_EQ(c.stats().below_min_rcs, 4u);
    }
  }
}

TEST(Ddaf, TimeGoingBackwardsClearsTheBuffer) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 20.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 3;
  ScanConverter c(o);
  ScanOutput out;
  for (int k = 0; k < 3; ++k) c.addCloud(cloudOf(5.0 + 0.05 * k, {{3, 0, 0, 0}}, 0, 0), odom, out);
  EXPECT_EQ(c.bufferFill(), 3u);
  EXPECT_EQ(c.addCloud(cloudOf(1.0, {{3, 0, 0, 0}}, 0, 0), odom, out), ScanConverter::Status::kTimeBackwards);
  EXPECT_EQ(c.bufferFill(), 1u);
  EXPECT_EQ(c.stats().resets, 1u);
  EXPECT_EQ(c.addCloud(cloudOf(1.05, {{3, 0, 0, 0}}, 0, 0), odom, out), ScanConverter::Status::kBuffering);
}

TEST(Ddaf, TagsOfTheChosenBinComeBack) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 5.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 1;
  ScanConverter c(o);
  ScanOutput out;
  // Sector at 0.5 deg: tags 10, 11 in the dense near bin, tag 12 alone far away.
  const double a = deg2rad(0.5);
  const Cloud cl = cloudOf(1.0, {{2.1 * std::cos(a), 2.1 * std::sin(a), 0, 0},
                                 {2.2 * std::cos(a), 2.2 * std::sin(a), 0, 0},
                                 {9.0 * std::cos(a), 9.0 * std::sin(a), 0, 0}},
                           0, 0);
  const std::vector<uint32_t> tags = {10, 11, 12};
  ASSERT_EQ(c.addCloud(cl, odom, out, &tags), ScanConverter::Status::kScan);
  std::sort(out.used_tags.begin(), out.used_tags.end());
  EXPECT_EQ(out.used_tags, (std::vector<uint32_t>{10, 11}));

  ConverterOptions oc = o;
  oc.kind = ConverterKind::kClosest;
  ScanConverter cc(oc);
  ASSERT_EQ(cc.addCloud(cl, odom, out, &tags), ScanConverter::Status::kScan);
  EXPECT_EQ(out.used_tags, (std::vector<uint32_t>{10}));
}

// The sweep fixed point, checked against the definition in double precision:
// while turning at 1 rad/s (a detection's bearing moves by 1.4 sectors over
// the 50 ms sweep) each lone detection must come out in the one sector s
// whose beam, at stamp + s * time_increment, sees it inside sector s, at the
// range it has at that time.
TEST(Ddaf, SweepPutsEachDetectionInTheSectorOfItsOwnBeamTime) {
  const double v = 6.0, w = 1.0;
  const PoseHistory odom = trajectory(v, w, -0.5, 3.0, 0.005);
  ConverterOptions o;
  o.buffer_size = 1;
  o.lnib = 1;
  ScanConverter c(o);
  ScanOutput out;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> rr(1.0, 11.0);
  const int N = o.beams();
  const double alpha = deg2rad(o.angular_resolution);
  int checked = 0;
  for (int k = 0; k < 20; ++k) {
    const double stamp = 0.05 * k;
    // One detection every 9 sectors, none sharing a sector.
    std::vector<Obs> obs;
    const Pose2D p0 = truePose(stamp, v, w);
    for (int i = 0; i < N; i += 9) {
      const double th = -kPi + (i + 0.5 + 0.37 * (k % 3)) * alpha, r = rr(rng);
      const Point2D q = transform(p0, r * std::cos(th), r * std::sin(th));
      obs.push_back({q.x, q.y, 1.0f, static_cast<uint8_t>(i % 4)});
    }
    const Cloud cl = cloudOf(stamp, obs, v, w);
    std::vector<uint32_t> tags(obs.size());
    for (size_t i = 0; i < tags.size(); ++i) tags[i] = static_cast<uint32_t>(i);
    ASSERT_EQ(c.addCloud(cl, odom, out, &tags), ScanConverter::Status::kScan);
    for (size_t i = 0; i < obs.size(); ++i) {
      // The definition: the sectors s in which the detection lies at beam s's time.
      std::vector<int> fixed;
      double range = 0.0, margin = 0.0;
      for (int s = 0; s < N; ++s) {
        const Point2D b = transform(inverse(truePose(out.scan.beamTime(static_cast<size_t>(s)), v, w)), obs[i].x, obs[i].y);
        const double u = (std::atan2(b.y, b.x) + kPi) / alpha;
        if (static_cast<int>(std::floor(u)) != s) continue;
        fixed.push_back(s);
        range = std::hypot(b.x, b.y);
        margin = std::min(u - s, s + 1 - u) * alpha;
      }
      if (fixed.size() != 1 || margin < 1e-4) continue;  // on an edge: either answer is right
      const size_t s = static_cast<size_t>(fixed[0]);
      EXPECT_NEAR(out.scan.ranges[s], range, 2e-4) << "detection " << i << " scan " << k;
      ++checked;
    }
    EXPECT_EQ(out.used_tags.size(), out.points.size());
  }
  EXPECT_GT(checked, 300);
}

// The vector path of the cell locator matches the scalar reference bit for
// bit, in both timing modes, over random detections and a turning sweep.
TEST(CellLocator, VectorPathMatchesTheScalarReference) {
  const PoseHistory odom = trajectory(6.0, 1.0, -0.5, 3.0, 0.005);
  const int N = 180;
  SectorLookup sectors(N);
  std::vector<BeamRecord> records(N);
  copyEdges(sectors, records.data());
  for (int i = 0; i < N; ++i) {
    Pose2D p;
    ASSERT_TRUE(odom.at(1.0 + i * 0.05 / N, p));
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    records[i].frame = {static_cast<float>(c), static_cast<float>(s), static_cast<float>(-(c * p.x + s * p.y)),
                        static_cast<float>(s * p.x - c * p.y)};
  }
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> ang(-kPi, kPi), rr(0.0, 14.0);
  const size_t n = 4001;  // not a multiple of 4
  std::vector<float> x(n + 7, 1.0f), y(n + 7, 0.0f);
  const Pose2D mid = [&] { Pose2D p; odom.at(1.025, p); return p; }();
  for (size_t j = 0; j < n; ++j) {
    const double a = ang(rng), r = j % 97 == 0 ? 0.0 : rr(rng);  // a few exactly at the vehicle
    const Point2D q = transform(mid, r * std::cos(a), r * std::sin(a));
    x[j] = static_cast<float>(q.x);
    y[j] = static_cast<float>(q.y);
  }
  for (bool sweep : {true, false}) {
    CellGrid g;
    g.beams = N;
    g.bins = 24;
    g.row_stride = 24;
    g.min_r2 = 0.01f;
    g.max_r2 = 144.0f;
    g.inv_bin = 2.0f;
    g.sweep = sweep;
    g.records = records.data();
    g.mid = N / 2;
    g.yaw_step = sweep ? static_cast<float>(0.05 / N) : 0.0f;
    g.vx = sweep ? static_cast<float>(6.0 * 0.05 / N) : 0.0f;
    std::vector<int32_t> cs(n + 8);
    std::vector<float> rs(n + 8);
    locateCells(g, sectors, x.data(), y.data(), n, cs.data(), rs.data(), LocatorPath::kScalar);
    int in_grid = 0;
    for (size_t j = 0; j < n; ++j) in_grid += cs[j] != g.outside();
    EXPECT_GT(in_grid, 3000);
    for (LocatorPath path : {LocatorPath::kSse2, LocatorPath::kAvx2, LocatorPath::kFastest}) {
      if (!locatorPathAvailable(path)) continue;
      std::vector<int32_t> cv(n + 8);
      std::vector<float> rv(n + 8);
      locateCells(g, sectors, x.data(), y.data(), n, cv.data(), rv.data(), path);
      for (size_t j = 0; j < n; ++j) {
        ASSERT_EQ(cv[j], cs[j]) << j << (sweep ? " sweep" : " instant") << " path " << static_cast<int>(path);
        ASSERT_EQ(rv[j], rs[j]) << j;
      }
    }
  }
}

// densestBins against the definition (integer cross products over every
// bin), on every available path: random rows, exact ties (counts
// proportional to the bin areas) and large counts.
TEST(CellLocator, DensestBinsIsExactOnEveryPath) {
  const int stride = 24;
  std::mt19937 rng(29);
  std::vector<uint32_t> counts;
  for (int r = 0; r < 3000; ++r) {
    std::vector<uint32_t> row(stride, 0u);
    const int kind = r % 4;
    for (int j = 0; j < stride; ++j) {
      if (kind == 0) row[j] = rng() % 3 == 0 ? rng() % 4 : 0;             // sparse, small
      if (kind == 1) row[j] = rng() % 2 == 0 ? (rng() % 3 + 1) * (2 * j + 1) : 0;  // many exact ties
      if (kind == 2) row[j] = rng() % 2 == 0 ? 1000000u + rng() % 1000 : 0;  // large, near-equal
      if (kind == 3) row[j] = r % 8 == 3 ? 0 : rng() % 50;
    }
    counts.insert(counts.end(), row.begin(), row.end());
  }
  const size_t rows = counts.size() / stride;
  std::vector<int> expected(rows);
  for (size_t r = 0; r < rows; ++r) {
    int best = -1;
    for (int j = 0; j < stride; ++j) {
      const uint64_t c = counts[r * stride + j];
      if (c == 0) continue;
      if (best < 0 || c * static_cast<uint64_t>(2 * best + 1) >
                          static_cast<uint64_t>(counts[r * stride + best]) * static_cast<uint64_t>(2 * j + 1))
        best = j;
    }
    expected[r] = best;
  }
  for (LocatorPath path : {LocatorPath::kScalar, LocatorPath::kSse2, LocatorPath::kAvx2, LocatorPath::kFastest}) {
    if (!locatorPathAvailable(path)) continue;
    std::vector<int> got(rows, -2);
    std::vector<uint32_t> got_count(rows, 7u), taken = counts;
    densestBins(taken.data(), rows, stride, got.data(), got_count.data(), path);
    for (size_t r = 0; r < rows; ++r) {
      ASSERT_EQ(got[r], expected[r]) << "row " << r << " path " << static_cast<int>(path);
      ASSERT_EQ(got_count[r], expected[r] < 0 ? 0u : counts[r * stride + expected[r]]) << "row " << r;
    }
    EXPECT_EQ(std::count(taken.begin(), taken.end(), 0u), static_cast<long>(taken.size())) << "counts left zero";
  }
}

// The buffer holds exactly the last buffer_size clouds, whatever their sizes
// (clouds of 1 to 181 detections force the point store to wrap and compact
// many times): each cloud's detections sit in a sector of its own, and the
// scan shows exactly the sectors, and returns exactly the tags, of the last
// three clouds.
TEST(Ddaf, BufferHoldsExactlyTheLastCloudsOfAnySize) {
  const PoseHistory odom = trajectory(0.0, 0.0, -1.0, 30.0);
  ConverterOptions o = ddafOptions();
  o.buffer_size = 3;
  o.lnib = 1;
  ScanConverter c(o);
  ScanOutput out;
  auto sectorOfCloud = [](int k) { return (7 * k) % 180; };
  auto sizeOfCloud = [](int k) { return 1 + (k * 37) % 181; };
  for (int k = 0; k < 200; ++k) {
    const double th = -kPi + (sectorOfCloud(k) + 0.5) * deg2rad(2.0);
    std::vector<Obs> obs(static_cast<size_t>(sizeOfCloud(k)), {5.0 * std::cos(th), 5.0 * std::sin(th), 1.0f, 0});
    const std::vector<uint32_t> tags(obs.size(), static_cast<uint32_t>(k));
    const auto st = c.addCloud(cloudOf(0.05 * k, obs, 0, 0), odom, out, &tags);
    if (k < 2) {
      EXPECT_EQ(st, ScanConverter::Status::kBuffering);
      continue;
    }
    ASSERT_EQ(st, ScanConverter::Status::kScan);
    std::vector<int> want = {sectorOfCloud(k - 2), sectorOfCloud(k - 1), sectorOfCloud(k)};
    std::sort(want.begin(), want.end());
    std::vector<int> got;
    for (size_t i = 0; i < out.scan.size(); ++i)
      if (std::isfinite(out.scan.ranges[i])) got.push_back(static_cast<int>(i));
    ASSERT_EQ(got, want) << "scan after cloud " << k;
    size_t want_tags = 0;
    for (int j = k - 2; j <= k; ++j) want_tags += static_cast<size_t>(sizeOfCloud(j));
    ASSERT_EQ(out.used_tags.size(), want_tags);
    for (uint32_t t : out.used_tags) ASSERT_TRUE(t + 2 >= static_cast<uint32_t>(k) && t <= static_cast<uint32_t>(k));
  }
}
