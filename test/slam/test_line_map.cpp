// The grid index of our point-to-line ICP (src/slam/line_map.h) is exact:
// nearest and k-nearest within a radius agree with brute force, whatever the
// cell size, for queries inside, at the edge of and outside the points' box,
// and the margin nearest() reports holds for every other point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "line_map.h"

using namespace radar_slam::slam;

namespace {

// Walls (as radar samples them: sparse, noisy) plus scattered outliers.
LineMap garageLike(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> u(-12.f, 12.f), t(0.f, 1.f);
  std::normal_distribution<float> noise(0.f, 0.05f);
  LineMap m;
  for (size_t i = 0; i < n; ++i) {
    if (i % 10 == 0) {
      m.add(u(rng), u(rng));
    } else if (i % 2) {
      m.add(u(rng), float(int(i % 7) * 3 - 9) + noise(rng));
    } else {
      m.add(float(int(i % 5) * 4 - 8) + noise(rng), u(rng));
    }
  }
  return m;
}

std::vector<std::pair<float, uint32_t>> bruteK(const LineMap& m, float x, float y, size_t k, float max_d2) {
  std::vector<std::pair<float, uint32_t>> all;
  for (size_t i = 0; i < m.size(); ++i) {
    const float dx = x - m.point(i).x, dy = y - m.point(i).y;
    const float d = dx * dx + dy * dy;
    if (d <= max_d2) all.push_back({d, uint32_t(i)});
  }
  std::sort(all.begin(), all.end());
  if (all.size() > k) all.resize(k);
  return all;
}

}  // namespace

TEST(LineMap, NearestAgreesWithBruteForce) {
  std::mt19937 rng(7);
  for (float cell : {0.05f, 0.3f, 1.0f, 5.0f}) {
    LineMap m = garageLike(rng, 2000);
    m.index(cell);
    std::uniform_real_distribution<float> q(-16.f, 16.f);
    for (int i = 0; i < 3000; ++i) {
      const float x = q(rng), y = q(rng);
      for (float r : {0.1f, 0.3f, 1.5f, 30.f}) {
        float d2 = -1, others = -1;
        const long j = m.nearest(x, y, r * r, &d2, &others);
        const auto b = bruteK(m, x, y, 1, r * r);
        // every other point is at least `others` away
        for (size_t q = 0; q < m.size(); ++q)
          if (long(q) != j) {
            ASSERT_GE(std::hypot(x - m.point(q).x, y - m.point(q).y), others - 1e-5f);
          }
        SCOPED_TRACE(testing::Message() << "cell " << cell << " radius " << r << " at " << x << ", " << y);
        if (b.empty()) {
          EXPECT_EQ(j, -1);
        } else {
          ASSERT_GE(j, 0);
          EXPECT_EQ(d2, b[0].first);
          EXPECT_EQ(uint32_t(j), b[0].second);  // ties go to the lowest index, as here
        }
      }
    }
  }
}

TEST(LineMap, NearestKAgreesWithBruteForce) {
  std::mt19937 rng(11);
  LineMap m = garageLike(rng, 1500);
  m.index(0.3f);
  std::uniform_real_distribution<float> q(-13.f, 13.f);
  std::vector<std::pair<float, uint32_t>> got;
  for (int i = 0; i < 3000; ++i) {
    // half the queries on points of the map (the normal estimate's case)
    const bool on = i % 2 == 0;
    const size_t p = size_t(i) % m.size();
    const float x = on ? m.point(p).x : q(rng), y = on ? m.point(p).y : q(rng);
    // 16 and 17: either side of nearestK's local buffer
    for (size_t k : {1u, 6u, 16u, 17u, 20u}) {
      m.nearestK(x, y, k, 0.64f, &got);
      const auto b = bruteK(m, x, y, k, 0.64f);
      ASSERT_EQ(got.size(), b.size());
      for (size_t j = 0; j < b.size(); ++j) {
        EXPECT_EQ(got[j].first, b[j].first);
        EXPECT_EQ(got[j].second, b[j].second);  // the same points, ties by the lower index
      }
    }
  }
}

TEST(LineMap, NearestKAsksForNoMoreRoomThanThePoints) {
  // k far above the map's size (an .ini's match_normal_neighbours of 2e9):
  // every point within the radius, and no buffer of k entries.
  std::mt19937 rng(5);
  for (size_t n : {5u, 16u, 17u, 300u}) {
    LineMap m = garageLike(rng, n);
    m.index(0.3f);
    std::vector<std::pair<float, uint32_t>> got;
    for (size_t k : {size_t(1) << 40, size_t(2000000000)}) {
      m.nearestK(0.f, 0.f, k, 400.f, &got);
      EXPECT_EQ(got, bruteK(m, 0.f, 0.f, k, 400.f)) << "n " << n << " k " << k;
      EXPECT_LE(got.capacity(), std::max<size_t>(n, 16)) << "n " << n;
    }
  }
}

TEST(LineMap, NearestKKeepsTheLowerIndexAmongEqualDistances) {
  // Every point eight times over: each distance ties eight ways.
  LineMap m;
  for (int copy = 0; copy < 8; ++copy)
    for (int i = 0; i < 30; ++i) m.add(0.1f * float(i % 6), 0.1f * float(i / 6));
  m.index(0.3f);
  std::vector<std::pair<float, uint32_t>> got;
  for (size_t k : {3u, 6u, 16u, 17u, 40u}) {
    for (int p = 0; p < 30; ++p) {
      m.nearestK(m.point(size_t(p)).x + 0.01f, m.point(size_t(p)).y, k, 0.25f, &got);
      const auto b = bruteK(m, m.point(size_t(p)).x + 0.01f, m.point(size_t(p)).y, k, 0.25f);
      ASSERT_EQ(got, b) << "k " << k << " point " << p;
    }
  }
}

TEST(LineMap, NormalOfAWallIsPerpendicular) {
  LineMap m;
  for (int i = 0; i < 50; ++i) m.add(0.2f * float(i), 0.5f * 0.2f * float(i) + 0.01f * float(i % 3));
  m.add(100.f, 100.f);  // alone: no line
  m.index(0.3f);
  m.estimateNormals(6, 0.8);
  const double dir = std::atan(0.5);
  for (size_t i = 0; i < 50; ++i) {
    ASSERT_TRUE(m.hasNormal(i));
    const double along = m.normal(i).x * std::cos(dir) + m.normal(i).y * std::sin(dir);
    EXPECT_LT(std::fabs(along), 0.05);
  }
  EXPECT_FALSE(m.hasNormal(50));
}

TEST(LineMap, EmptyAndDegenerateMaps) {
  LineMap m;
  m.index(0.3f);
  float d2;
  EXPECT_EQ(m.nearest(0.f, 0.f, 1.f, &d2), -1);
  m.add(1.f, 1.f);
  m.add(1.f, 1.f);  // duplicates: the lowest index
  m.index(0.3f);
  EXPECT_EQ(m.nearest(1.1f, 1.f, 1.f, &d2), 0);
  EXPECT_EQ(m.nearest(5.f, 5.f, 1.f, &d2), -1);
  EXPECT_EQ(m.nearest(NAN, 1.f, 1.f, &d2), -1);
}

// A keyframe by time (CRadarERD's keyframe_time): the scans measured less than
// the window before the latest, the same span at any scan rate.
#include "keyframes.h"
namespace {
size_t scansWithinAt(double period, double window) {
  radar_slam::slam::Keyframes k;
  for (int i = 0; i < 8; ++i) {
    mrpt::obs::CObservation2DRangeScan s;
    s.aperture = 1.0f;
    s.resizeScan(3);
    for (size_t b = 0; b < 3; ++b) {
      s.setScanRange(b, 5.0f);
      s.setScanRangeValidity(b, true);
    }
    s.timestamp = mrpt::Clock::fromDouble(1700000000.0 + period * i);
    k.addScan(&s, mrpt::poses::CPose2D(0.1, 0.0, 0.0));
  }
  return k.scansWithin(window);
}
}  // namespace

TEST(Keyframes, ScansWithinATimeWindow) {
  EXPECT_EQ(scansWithinAt(0.05, 0.125), 3u);   // 20 Hz: 0, 50, 100 ms
  EXPECT_EQ(scansWithinAt(0.072, 0.125), 2u);  // the ARS408's 72 ms: 0, 72 ms
  EXPECT_EQ(scansWithinAt(0.5, 0.125), 1u);    // sparse: the latest alone
  EXPECT_EQ(scansWithinAt(0.01, 10.0), 8u);    // at most the scans kept
  radar_slam::slam::Keyframes empty;
  EXPECT_EQ(empty.scansWithin(1.0), 0u);
}

// CRadarERD's inlier-excess gate (chanceInlierFraction): walls that the
// query matches exactly are missed once the query is moved by 1.2 m, so the
// inliers exceed chance by most of the query; a query of clutter drawn like
// the reference's finds about as many neighbours at any offset, so its
// inliers are chance. The excess tells the two apart where the inlier
// fraction alone does not (both are well above a 0.5 gate here).
namespace {
std::vector<radar_slam::slam::XY> wallsSample(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  std::normal_distribution<float> noise(0.f, 0.03f);
  std::vector<radar_slam::slam::XY> p;
  for (size_t i = 0; i < n; ++i) {
    if (i % 3 == 0) p.push_back({u(rng), -4.f + noise(rng)});
    else if (i % 3 == 1) p.push_back({u(rng), 5.f + noise(rng)});
    else p.push_back({7.f + noise(rng), u(rng)});
  }
  return p;
}
std::vector<radar_slam::slam::XY> clutterSample(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  std::vector<radar_slam::slam::XY> p;
  for (size_t i = 0; i < n; ++i) p.push_back({u(rng), u(rng)});
  return p;
}
}  // namespace

TEST(Matching, InlierExcessTellsStructureFromClutter) {
  std::mt19937 rng(11);
  const mrpt::poses::CPose2D at(0, 0, 0);
  auto measure = [&](const std::vector<radar_slam::slam::XY>& ref_pts, const std::vector<radar_slam::slam::XY>& query,
                     double* inliers, double* chance) {
    LineMap ref;
    for (const auto& q : ref_pts) ref.add(q.x, q.y);
    ref.index(0.3f);
    ref.estimateNormals(6, 0.8);
    *inliers = radar_slam::slam::inlierFractionAt(ref, query, at, 0.3);
    *chance = radar_slam::slam::chanceInlierFraction(ref, query, at, 1.2, 0.3);
    // the shipped estimate takes ~128 of the query's points (here every
    // second one), within a few hundredths of all of them
    const double all = radar_slam::slam::chanceInlierFraction(ref, query, at, 1.2, 0.3, query.size());
    EXPECT_NEAR(*chance, all, 0.05);
    EXPECT_EQ(radar_slam::slam::chanceInlierFraction(ref, query, at, 1.2, 0.3, 0),
              radar_slam::slam::chanceInlierFraction(ref, query, at, 1.2, 0.3, 1));  // 0 points: as for one
  };
  double inl = 0, ch = 0;
  measure(wallsSample(rng, 1500), wallsSample(rng, 300), &inl, &ch);
  EXPECT_GT(inl, 0.95);
  // A shift along x keeps the two walls along x (2/3 of the points) and
  // misses the third; along y the reverse: chance = (2/3 + 2/3 + 1/3 + 1/3) / 4.
  EXPECT_NEAR(ch, 0.5, 0.05);
  EXPECT_GT(inl - ch, 0.4) << inl << " " << ch;
  measure(clutterSample(rng, 6000), clutterSample(rng, 300), &inl, &ch);
  EXPECT_GT(inl, 0.5);                            // dense clutter: most points find a neighbour ...
  EXPECT_LT(std::fabs(inl - ch), 0.1) << inl << " " << ch;  // ... as often anywhere
  // An empty query counts nothing (no division by zero).
  LineMap ref;
  ref.add(0, 0);
  ref.index(0.3f);
  EXPECT_EQ(radar_slam::slam::inlierFractionAt(ref, {}, at, 0.3), 0.0);
  EXPECT_EQ(radar_slam::slam::chanceInlierFraction(ref, {}, at, 1.2, 0.3), 0.0);
}
