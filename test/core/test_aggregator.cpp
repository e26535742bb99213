#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <fstream>
#include <random>
#include <sstream>

#include "radar_slam/aggregator/aggregator.h"

using namespace radar_slam;

namespace {

struct Fixture : ::testing::Test {
  VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  Aggregator agg{config, protocol, config.aggregation};
  Aggregator::Output out;
  std::vector<std::pair<Reject, std::string>> rejects;

  void SetUp() override {
    agg.setRejectHook([this](Reject r, const can::Received&, const std::string& d) { rejects.push_back({r, d}); });
    // As on the documented bus, every unit has told its state (clusters,
    // quality off) before the tests' cycles, so a cycle closes at its last
    // detection. Tests of quality learning build their own aggregator.
    for (int s = 0; s < 4; ++s) push(0.5, state(s, 0));
  }
  can::Frame state(int sensor, int send_quality, int output_type = 2) {
    can::RadarStateFields st;
    st.output_type = output_type;
    st.send_quality = send_quality;
    st.sensor_id = sensor;
    st.max_distance = 196;
    st.motion_rx = 0;
    can::Frame f;
    EXPECT_TRUE(protocol.encodeRadarState(sensor, st, f));
    return f;
  }

  static int64_t us(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

  void push(double t, const can::Frame& f, const std::string& iface = "can0") {
    can::Received r;
    r.stamp_us = us(t);
    r.iface = iface;
    r.frame = f;
    agg.push(r, out);
  }
  can::Frame status(int sensor, unsigned n, unsigned counter = 0) {
    can::Frame f;
    EXPECT_TRUE(protocol.encodeStatus(sensor, n, counter, f));
    return f;
  }
  can::Frame detection(int sensor, unsigned id, double x, double y, double rcs = 5.0, double vx = 0, double vy = 0) {
    can::DetectionFields d;
    d.id = id;
    d.x = x;
    d.y = y;
    d.vx = vx;
    d.vy = vy;
    d.rcs = rcs;
    can::Frame f;
    EXPECT_TRUE(protocol.encodeDetection(sensor, d, f));
    return f;
  }
  // One unit cycle: status at t, then n detections 0.5 ms apart.
  void cycle(int sensor, double t, unsigned n, double x = 5.0) {
    push(t, status(sensor, n));
    for (unsigned i = 0; i < n; ++i) push(t + 0.0005 * (i + 1), detection(sensor, i, x, 0.2 * i));
  }
  // What the protocol makes of a sensor position: DistLong/DistLat are 0.2 m
  // steps with offsets -500 / -102.3 m, so y = 0 is sent as +0.1 m.
  static double qx(double x) { return std::round((x + 500.0) / 0.2) * 0.2 - 500.0; }
  static double qy(double y) { return std::round((y + 102.3) / 0.2) * 0.2 - 102.3; }
  size_t count(Reject r) const { return agg.stats().rejected[static_cast<size_t>(r)]; }
};

}  // namespace

TEST_F(Fixture, CompleteCyclesOfAllUnitsMakeOneCloud) {
  const double t0 = 1000.0;
  cycle(0, t0, 3);
  cycle(1, t0 + 0.0125, 2);
  cycle(2, t0 + 0.025, 1);
  EXPECT_TRUE(out.clouds.empty());
  cycle(3, t0 + 0.0375, 4);
  ASSERT_EQ(out.clouds.size(), 1u);
  ASSERT_EQ(out.cycles.size(), 4u);
  for (const auto& c : out.cycles) EXPECT_FALSE(c.short_cycle);
  const Cloud& cl = out.clouds[0];
  EXPECT_EQ(cl.points.size(), 10u);
  EXPECT_EQ(cl.short_cycles, 0u);
  // Stamp = earliest unit measurement time (status time - 10 ms latency); t >= 0 per unit.
  EXPECT_NEAR(cl.stamp, t0 - 0.010, 1e-9);
  for (const auto& p : cl.points) {
    EXPECT_GE(p.t, 0.0f);
    const double expected_t = 0.0125 * p.unit;
    EXPECT_NEAR(p.t, expected_t, 1e-6) << int(p.unit);
  }
  EXPECT_TRUE(rejects.empty());
}

TEST_F(Fixture, PointsAreTransformedToBaseLink) {
  // A target 5 m along each boresight appears at mount + 5 (cos yaw, sin yaw).
  const double t0 = 50.0;
  for (int s = 0; s < 4; ++s) {
    push(t0 + 0.01 * s, status(s, 1));
    push(t0 + 0.01 * s + 0.001, detection(s, 0, 5.0, 0.0));
  }
  ASSERT_EQ(out.clouds.size(), 1u);
  for (const auto& p : out.clouds[0].points) {
    const UnitConfig& u = config.units[p.unit];
    const double sx = qx(5.0), sy = qy(0.0);
    EXPECT_NEAR(p.x, u.mount.x + sx * std::cos(u.mount.yaw) - sy * std::sin(u.mount.yaw), 1e-5) << u.name;
    EXPECT_NEAR(p.y, u.mount.y + sx * std::sin(u.mount.yaw) + sy * std::cos(u.mount.yaw), 1e-5) << u.name;
    EXPECT_NEAR(p.z, 0.64, 1e-6);
  }
  // A lateral offset: FL target at (5, +1) in the sensor frame lies left of the boresight.
  out.clear();
  push(t0 + 1.0, status(0, 1));
  push(t0 + 1.001, detection(0, 0, 5.0, 1.0));
  agg.finish(out);
  ASSERT_EQ(out.clouds.size(), 1u);
  const auto& p = out.clouds[0].points[0];
  const double yaw = config.units[0].mount.yaw;
  EXPECT_NEAR(qy(1.0), 1.1, 1e-9);
  EXPECT_NEAR(p.x, -0.24 + 5.0 * std::cos(yaw) - qy(1.0) * std::sin(yaw), 1e-5);
  EXPECT_NEAR(p.y, 0.45 + 5.0 * std::sin(yaw) + qy(1.0) * std::cos(yaw), 1e-5);
}

TEST_F(Fixture, RangeRateIsTheVelocityOnTheLineOfSight) {
  push(10.0, status(0, 1));
  push(10.001, detection(0, 0, 3.0, 4.0, 0.0, -2.0, -1.0));  // r = 5
  agg.finish(out);
  ASSERT_EQ(out.clouds.size(), 1u);
  const double y = qy(4.0);  // 4.1 m after quantisation; x = 3 and the velocities are exact
  EXPECT_NEAR(out.clouds[0].points[0].range_rate, (3.0 * -2.0 + y * -1.0) / std::hypot(3.0, y), 1e-5);
  EXPECT_NEAR(out.clouds[0].points[0].rcs, 0.0, 1e-6);
}

TEST_F(Fixture, MissingDetectionsCloseAShortCycleOnTimeout) {
  push(1.0, status(0, 3));
  push(1.001, detection(0, 0, 5, 0));
  push(1.002, detection(0, 1, 5, 0));
  EXPECT_TRUE(out.cycles.empty());
  push(1.070, status(1, 0));  // 70 ms later: past the 60 ms cycle timeout
  ASSERT_GE(out.cycles.size(), 1u);
  EXPECT_TRUE(out.cycles[0].short_cycle);
  EXPECT_EQ(out.cycles[0].detections.size(), 2u);
  EXPECT_EQ(out.cycles[0].announced, 3u);
  EXPECT_EQ(agg.stats().units[0].short_cycles, 1u);
  agg.finish(out);
  ASSERT_FALSE(out.clouds.empty());
  EXPECT_EQ(out.clouds[0].short_cycles, 1u);  // published, not dropped
}

TEST_F(Fixture, NextStatusBeforeCompletionClosesTheCycleShort) {
  push(1.0, status(0, 2));
  push(1.001, detection(0, 0, 5, 0));
  push(1.010, status(0, 1));
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_TRUE(out.cycles[0].short_cycle);
}

TEST_F(Fixture, DuplicateOutOfOrderAndLateDetectionsAreRejectedByName) {
  push(1.0, status(0, 3));
  push(1.001, detection(0, 0, 5, 0));
  push(1.002, detection(0, 0, 5, 0));  // duplicate
  push(1.003, detection(0, 2, 5, 0));
  push(1.004, detection(0, 1, 5, 0));  // out of order
  EXPECT_EQ(count(Reject::kDuplicateDetection), 1u);
  EXPECT_EQ(count(Reject::kOutOfOrderDetection), 1u);
  push(1.005, detection(0, 3, 5, 0));  // third accepted detection completes the cycle
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_FALSE(out.cycles[0].short_cycle);
  push(1.006, detection(0, 4, 5, 0));  // one more than announced
  EXPECT_EQ(count(Reject::kExtraDetection), 1u);
  push(2.0, detection(0, 0, 5, 0));  // long after: no cycle at all
  EXPECT_EQ(count(Reject::kNoCycle), 1u);
  EXPECT_EQ(agg.stats().units[0].rejected[static_cast<size_t>(Reject::kDuplicateDetection)], 1u);
  ASSERT_FALSE(rejects.empty());
  EXPECT_NE(rejects[0].second.find("FL detection id 0"), std::string::npos) << rejects[0].second;
}

TEST_F(Fixture, BadFramesAreCountedNeverFatal) {
  can::Frame f = status(0, 1);
  f.len = 3;  // wrong DLC
  push(1.0, f);
  EXPECT_EQ(count(Reject::kWrongDlc), 1u);
  EXPECT_NE(rejects.back().second.find("Cluster_0_Status DLC 3"), std::string::npos) << rejects.back().second;

  can::Frame u;
  u.id = 0x123;
  u.len = 2;
  push(1.0, u);
  EXPECT_EQ(count(Reject::kUnknownId), 1u);

  push(1.0, status(5, 1));  // sensor 5 is not configured
  EXPECT_EQ(count(Reject::kUnitNotConfigured), 1u);
  EXPECT_NE(rejects.back().second.find("0x650"), std::string::npos) << rejects.back().second;

  push(1.0, status(0, 1), "can7");  // FL lives on can0
  EXPECT_EQ(count(Reject::kWrongInterface), 1u);

  can::Frame sp;
  ASSERT_TRUE(protocol.encodeSpeed(1.0, sp));
  sp.data[0] |= 0xC0;  // SpeedDirection = 3, outside [0|2]
  push(1.0, sp);
  EXPECT_EQ(count(Reject::kOutOfRange), 1u);
  EXPECT_NE(rejects.back().second.find("RadarDevice_SpeedDirection"), std::string::npos) << rejects.back().second;

  can::Frame rtr = status(0, 1);
  rtr.rtr = true;
  push(1.0, rtr);
  EXPECT_EQ(count(Reject::kCanFrameType), 1u);
}

TEST_F(Fixture, TwistPairsYawRateWithARecentSpeed) {
  can::Frame yaw;
  ASSERT_TRUE(protocol.encodeYawRate(0.5, yaw));
  push(1.0, yaw);
  EXPECT_EQ(count(Reject::kYawWithoutSpeed), 1u);
  can::Frame sp;
  ASSERT_TRUE(protocol.encodeSpeed(-2.5, sp));  // reverse
  push(1.01, sp);
  push(1.02, yaw);
  ASSERT_EQ(out.twists.size(), 1u);
  EXPECT_NEAR(out.twists[0].speed, -2.5, 0.02);
  EXPECT_NEAR(out.twists[0].yaw_rate, 0.5, deg2rad(0.01));
  EXPECT_NEAR(out.twists[0].stamp, 1.02, 1e-9);
}

TEST_F(Fixture, ASilentUnitDoesNotHoldTheCloudBack) {
  // RR never reports: clouds still come, one per period.
  for (int k = 0; k < 5; ++k) {
    const double t = 100.0 + 0.05 * k;
    cycle(0, t, 1);
    cycle(1, t + 0.0125, 1);
    cycle(2, t + 0.025, 1);
  }
  agg.finish(out);
  ASSERT_EQ(out.clouds.size(), 5u);
  for (const auto& c : out.clouds) EXPECT_EQ(c.units.size(), 3u);
  EXPECT_EQ(agg.stats().units[3].missing_in_cloud, 5u);
}

TEST_F(Fixture, TimeJumpingBackwardsResetsAssembly) {
  push(100.0, status(0, 2));
  push(100.001, detection(0, 0, 5, 0));
  push(10.0, status(0, 1));  // a looping replay
  EXPECT_EQ(count(Reject::kTimeBackwards), 1u);
  EXPECT_EQ(agg.stats().resets, 1u);
  push(10.001, detection(0, 0, 5, 0));
  // The cycle open before the jump is published (short), then the new one.
  ASSERT_EQ(out.cycles.size(), 2u);
  EXPECT_NEAR(out.cycles[0].status_stamp, 100.0, 1e-9);
  EXPECT_TRUE(out.cycles[0].short_cycle);
  EXPECT_NEAR(out.cycles[1].status_stamp, 10.0, 1e-9);
  EXPECT_FALSE(out.cycles[1].short_cycle);
}

// No input crashes the aggregator: random frames on the mapped ids (random
// DLC, payload, interface, RTR/FD flags) and random time steps, including
// jumps backwards, interleaved with valid cycles. Every frame is either used
// or rejected with a counted reason.
TEST_F(Fixture, RandomFramesNeverCrashAndAreAllAccountedFor) {
  std::mt19937 rng(99);
  const uint32_t ids[] = {0x600, 0x610, 0x620, 0x630, 0x670, 0x701, 0x711, 0x721, 0x731, 0x702, 0x300, 0x301, 0x123};
  double t = 1000.0;
  uint64_t pushed = 0;
  for (int i = 0; i < 200000; ++i) {
    can::Frame f;
    f.id = ids[rng() % (sizeof(ids) / sizeof(ids[0]))];
    f.len = static_cast<uint8_t>(rng() % 9);
    for (int b = 0; b < 8; ++b) f.data[b] = static_cast<uint8_t>(rng());
    const unsigned kind = rng() % 50;
    if (kind == 0) f.rtr = true;
    if (kind == 1) {
      f.fd = true;
      f.len = 12;
    }
    if (kind == 2) t -= 5.0;  // time jumps back
    t += (rng() % 1000) * 1e-6;
    push(t, f, (rng() % 20) ? "can0" : "can3");
    ++pushed;
    if (i % 1000 == 0) cycle(static_cast<int>(rng() % 4), t + 0.001, 3);
  }
  agg.finish(out);
  EXPECT_EQ(agg.stats().frames, pushed + 200 * 4 + 4);  // + the four RadarState frames of SetUp
  uint64_t rejected = 0;
  for (auto n : agg.stats().rejected) rejected += n;
  EXPECT_GT(rejected, pushed / 2);
  EXPECT_GT(agg.stats().clouds, 0u);
  for (const auto& c : out.clouds)
    for (const auto& p : c.points) {
      EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && p.t >= 0.0f);
    }
}

// The books on random frames (as fuzz_aggregator checks them): after
// finish(), frames == used + the frames rejected by reason, with the reject
// hook set or not (without it the details are not built, the counts are the
// same), and the hook sees exactly the counted rejections.
TEST_F(Fixture, RandomFramesBalanceTheBooksWithAndWithoutAHook) {
  std::array<uint64_t, kRejectCount> hooked{};
  Aggregator listened(config, protocol, config.aggregation), silent(config, protocol, config.aggregation);
  listened.setRejectHook([&](Reject why, const can::Received&, const std::string& d) {
    ++hooked[static_cast<size_t>(why)];
    if (isError(why)) {
      EXPECT_FALSE(d.empty() || d.find('\n') != std::string::npos) << rejectName(why) << ": " << d;
    }
  });
  std::mt19937 rng(7);
  const uint32_t ids[] = {0x600, 0x610, 0x701, 0x711, 0x702, 0x712, 0x201, 0x300, 0x301, 0x311, 0x700, 0x123};
  int64_t t = 1000000000;
  Aggregator::Output o1, o2;
  for (int i = 0; i < 100000; ++i) {
    can::Received r;
    r.frame.id = ids[rng() % (sizeof(ids) / sizeof(ids[0]))];
    r.frame.len = static_cast<uint8_t>(rng() % 9);
    for (int b = 0; b < 8; ++b) r.frame.data[b] = static_cast<uint8_t>(rng() % 4 ? rng() % 8 : rng());
    t += static_cast<int64_t>(rng() % 3000) - (rng() % 200 == 0 ? 400000 : 0);
    r.stamp_us = t;
    r.iface = rng() % 30 ? "can0" : "can1";
    listened.push(r, o1);
    silent.push(r, o2);
    o1.clear();
    o2.clear();
  }
  listened.finish(o1);
  silent.finish(o2);
  for (const Aggregator* a : {&listened, &silent}) {
    const AggregatorStats& st = a->stats();
    uint64_t accounted = st.used;
    for (size_t k = 0; k < kRejectCount; ++k)
      if (isFrameReject(static_cast<Reject>(k))) accounted += st.rejected[k];
    EXPECT_EQ(st.frames, 100000u);
    EXPECT_EQ(accounted, st.frames);
    EXPECT_GT(st.resets, 0u);
    EXPECT_GT(st.rejected[static_cast<size_t>(Reject::kQualityWithoutDetection)], 0u);
  }
  EXPECT_EQ(listened.stats().rejected, silent.stats().rejected);
  EXPECT_EQ(listened.stats().used, silent.stats().used);
  EXPECT_EQ(listened.stats().clouds, silent.stats().clouds);
  EXPECT_EQ(hooked, listened.stats().rejected);
}

namespace {

// An aggregator that has not been told the units' state (no RadarState yet).
struct Bare : Fixture {
  void SetUp() override {
    agg.setRejectHook([this](Reject r, const can::Received&, const std::string& d) { rejects.push_back({r, d}); });
  }
  can::Frame quality(int sensor, unsigned id) {
    // Cluster_2_Quality by hand (the protocol has no quality encoder): id in byte 0.
    can::Frame f;
    f.id = protocol.radarId("quality", sensor);
    f.len = 5;
    f.data[0] = static_cast<uint8_t>(id);
    f.data[1] = 0x60;  // DistLong_rms 12
    return f;
  }
  size_t unitCount(int pos, Reject r) const { return agg.stats().units[pos].rejected[static_cast<size_t>(r)]; }
};

}  // namespace

TEST_F(Bare, QualityAfterAllGeneralFramesIsMatchedAndLearned) {
  // Documented order: status, N general, N quality. Nothing known about the unit.
  for (int k = 0; k < 3; ++k) {
    const double t = 1.0 + 0.072 * k;
    push(t, status(0, 2, k));
    push(t + 0.0003, detection(0, 0, 5, 0));
    push(t + 0.0006, detection(0, 1, 6, 0));
    EXPECT_EQ(out.cycles.size(), static_cast<size_t>(k)) << "waits for the quality frames";
    push(t + 0.0009, quality(0, 0));
    push(t + 0.0012, quality(0, 1));
    ASSERT_EQ(out.cycles.size(), static_cast<size_t>(k + 1));
    EXPECT_FALSE(out.cycles.back().short_cycle);
    ASSERT_EQ(out.cycles.back().detections.size(), 2u);
    for (const auto& d : out.cycles.back().detections) {
      EXPECT_TRUE(d.has_quality);
      EXPECT_EQ(d.quality.dist_long_rms, 12.0);
    }
  }
  EXPECT_EQ(agg.stats().units[0].sends_quality, 1);
  EXPECT_EQ(agg.stats().units[0].quality_frames, 6u);
  EXPECT_EQ(agg.stats().units[0].short_cycles, 0u);
  EXPECT_EQ(agg.stats().used, agg.stats().frames);
}

TEST_F(Bare, QualityBeforeItsDetectionIsHeldAndMatched) {
  push(1.0, status(0, 2));
  push(1.0003, quality(0, 0));
  push(1.0006, quality(0, 1));
  push(1.0009, detection(0, 0, 5, 0));
  EXPECT_TRUE(out.cycles.empty());
  push(1.0012, detection(0, 1, 6, 0));
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_TRUE(out.cycles[0].detections[0].has_quality && out.cycles[0].detections[1].has_quality);
  EXPECT_EQ(agg.stats().used, agg.stats().frames);
}

// Found by fuzz_aggregator once it checked the books: a quality frame held
// for its detection was dropped uncounted when time jumped back and the
// assembly was reset (frames = used + rejected fell one short).
TEST_F(Bare, AQualityFrameHeldAcrossAResetIsCounted) {
  push(1.0, status(0, 2));
  push(1.0003, quality(0, 1));  // before its detection: held
  push(0.2, status(1, 0));      // time jumps back 0.8 s: assembly reset
  agg.finish(out);
  const AggregatorStats& st = agg.stats();
  EXPECT_EQ(st.frames, 3u);
  EXPECT_EQ(st.resets, 1u);
  EXPECT_EQ(count(Reject::kQualityWithoutDetection), 1u);
  EXPECT_EQ(unitCount(0, Reject::kQualityWithoutDetection), 1u);
  EXPECT_EQ(st.used + count(Reject::kQualityWithoutDetection), st.frames);
  bool named = false;
  for (const auto& r : rejects)
    named = named || (r.first == Reject::kQualityWithoutDetection &&
                      r.second == "FL quality for detection id 1 (assembly reset)");
  EXPECT_TRUE(named);
}

// A jump back in time resets the assembly, but what was assembled before it
// is published (closed as short), not dropped with the old state.
TEST_F(Bare, ACycleOpenWhenTimeJumpsBackIsPublishedNotDropped) {
  push(1.0, status(0, 2));
  push(1.0003, detection(0, 0, 5, 0));  // one detection of two: the cycle is open
  push(1.0006, status(1, 1));
  push(1.0009, detection(1, 0, 7, 0));  // FR's cycle is whole but its cloud is pending
  ASSERT_TRUE(out.clouds.empty());
  push(0.2, status(2, 0));  // time jumps back 0.8 s
  EXPECT_EQ(agg.stats().resets, 1u);
  size_t before = 0;  // the cycles of before the jump (RL's empty one after it closes at once)
  bool fl_short = false;
  for (const auto& c : out.cycles) {
    before += c.status_stamp >= 1.0;
    fl_short = fl_short || (c.unit == 0 && c.short_cycle && c.detections.size() == 1u);
  }
  EXPECT_EQ(before, 2u);
  EXPECT_TRUE(fl_short);
  size_t points = 0;
  for (const auto& c : out.clouds) points += c.points.size();
  EXPECT_EQ(points, 2u) << "both detections reach a cloud";
  agg.finish(out);
  EXPECT_EQ(agg.stats().used, agg.stats().frames) << "time_backwards is an event, every frame is used";
}

TEST_F(Bare, AUnitWithoutQualityWaitsOnlyForItsFirstCycle) {
  push(1.0, status(0, 1, 0));
  push(1.0003, detection(0, 0, 5, 0));
  EXPECT_TRUE(out.cycles.empty()) << "not known yet whether quality follows";
  push(1.072, status(0, 1, 1));  // the next status closes it, whole
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_FALSE(out.cycles[0].short_cycle);
  EXPECT_EQ(agg.stats().units[0].sends_quality, 0);
  push(1.0723, detection(0, 0, 5, 0));
  ASSERT_EQ(out.cycles.size(), 2u) << "known now: closes at its last detection";
  EXPECT_EQ(agg.stats().units[0].short_cycles, 0u);
  EXPECT_EQ(agg.stats().units[0].cycles_missing_quality, 0u);
}

TEST_F(Bare, RadarStateSendQualityDecidesBeforeAnyCycle) {
  push(0.9, state(0, 0));
  push(1.0, status(0, 1));
  push(1.0003, detection(0, 0, 5, 0));
  EXPECT_EQ(out.cycles.size(), 1u);
  push(0.9, state(1, 1));
  push(1.01, status(1, 1));
  push(1.0103, detection(1, 0, 5, 0));
  EXPECT_EQ(out.cycles.size(), 1u) << "FR says SendQuality on: waits";
  push(1.0106, quality(1, 0));
  EXPECT_EQ(out.cycles.size(), 2u);
}

TEST_F(Bare, MissingQualityIsCountedNotShort) {
  push(0.9, state(0, 1));
  push(1.0, status(0, 2));
  push(1.0003, detection(0, 0, 5, 0));
  push(1.0006, detection(0, 1, 5, 0));
  push(1.0009, quality(0, 0));  // the second quality frame never comes
  push(1.072, status(0, 0));
  ASSERT_GE(out.cycles.size(), 1u);
  EXPECT_FALSE(out.cycles[0].short_cycle);
  EXPECT_EQ(agg.stats().units[0].cycles_missing_quality, 1u);
}

TEST_F(Bare, PaddedFramesAreDecodedAndCountedShortOnesNamed) {
  push(0.9, state(0, 0));
  can::Frame st = status(0, 1);
  st.len = 8;  // padded by a gateway
  push(1.0, st);
  can::Frame d = detection(0, 0, 5, 0);
  push(1.0003, d);
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_EQ(agg.stats().padded, 1u);
  EXPECT_EQ(agg.stats().units[0].padded_frames, 1u);
  can::Frame q = quality(1, 0);
  q.len = 4;  // too short for InvalidState (byte 4)
  push(1.1, q);
  EXPECT_EQ(count(Reject::kWrongDlc), 1u);
  EXPECT_NE(rejects.back().second.find("CAN id 0x712 Cluster_2_Quality DLC 4"), std::string::npos)
      << rejects.back().second;
}

TEST_F(Bare, ADuplicatedFrameIsCountedByName) {
  push(0.9, state(0, 0));
  push(1.0, status(0, 2));
  push(1.0003, detection(0, 0, 5, 0));
  push(1.0003, detection(0, 0, 5, 0));  // same id, payload and time: a logger or gateway duplicate
  EXPECT_EQ(count(Reject::kDuplicateFrame), 1u);
  EXPECT_EQ(count(Reject::kDuplicateDetection), 0u);
  push(1.0006, detection(0, 1, 5, 0));
  ASSERT_EQ(out.cycles.size(), 1u);
  EXPECT_FALSE(out.cycles[0].short_cycle);
  push(1.0006, detection(0, 1, 5, 0), "can1");  // another interface: not a duplicate
  EXPECT_EQ(count(Reject::kDuplicateFrame), 1u);
}

TEST_F(Bare, FourVehicleCopiesMakeOneTwistPerUpdate) {
  for (int k = 0; k < 10; ++k) {
    const double t = 1.0 + 0.02 * k;
    for (int s = 0; s < 4; ++s) {
      can::Frame sp, yaw;
      ASSERT_TRUE(protocol.encodeSpeed(2.0 + s, sp, s));  // copies differ: which one is read shows
      ASSERT_TRUE(protocol.encodeYawRate(0.1, yaw, s));
      EXPECT_EQ(sp.id, 0x300u + 0x10u * s);
      push(t + 0.0005 * s, sp);
      push(t + 0.0005 * s + 0.00025, yaw);
    }
  }
  ASSERT_EQ(out.twists.size(), 10u);
  for (const auto& tw : out.twists) EXPECT_NEAR(tw.speed, 2.0, 0.02);  // the first copy seen: sensor 0
  EXPECT_EQ(count(Reject::kVehicleCopyIgnored), 60u);
  EXPECT_FALSE(isError(Reject::kVehicleCopyIgnored));
}

TEST_F(Fixture, TheConfiguredVehicleCopyIsTheOneRead) {
  AggregatorOptions o = config.aggregation;
  o.vehicle_sensor_id = 2;
  Aggregator a2(config, protocol, o);
  Aggregator::Output o2;
  for (int s = 0; s < 4; ++s) {
    can::Frame sp, yaw;
    ASSERT_TRUE(protocol.encodeSpeed(2.0 + s, sp, s));
    ASSERT_TRUE(protocol.encodeYawRate(0.1, yaw, s));
    can::Received r;
    r.iface = "can0";
    r.stamp_us = us(1.0 + 0.001 * s);
    r.frame = sp;
    a2.push(r, o2);
    r.stamp_us += 250;
    r.frame = yaw;
    a2.push(r, o2);
  }
  ASSERT_EQ(o2.twists.size(), 1u);
  EXPECT_NEAR(o2.twists[0].speed, 4.0, 0.02);
}

TEST_F(Bare, AUnitInObjectModeIsNamed) {
  push(0.9, state(2, 0, 1));
  EXPECT_EQ(agg.stats().units[2].state.output_type, 1);
  can::Frame obj;
  obj.id = 0x62A;  // Obj_0_Status of sensor 2
  obj.len = 4;
  push(1.0, obj);
  EXPECT_EQ(count(Reject::kObjectList), 1u);
  EXPECT_EQ(unitCount(2, Reject::kObjectList), 1u);
  EXPECT_NE(rejects.back().second.find("RL sends its object list"), std::string::npos) << rejects.back().second;
}

TEST_F(Bare, RadarStateAndVersionAreDecodedPerUnit) {
  can::RadarStateFields st;
  st.output_type = 2;
  st.send_quality = 1;
  st.sensor_id = 1;
  st.max_distance = 250;
  st.motion_rx = 3;
  st.persistent_error = 1;
  st.voltage_error = 0;
  can::Frame f;
  ASSERT_TRUE(protocol.encodeRadarState(1, st, f));
  EXPECT_EQ(f.id, 0x211u);
  push(1.0, f);
  can::VersionFields v;
  v.major = 3;
  v.minor = 1;
  v.patch = 7;
  ASSERT_TRUE(protocol.encodeVersion(1, v, f));
  EXPECT_EQ(f.id, 0x710u);
  push(1.0001, f);
  const UnitStats& u = agg.stats().units[1];
  EXPECT_EQ(u.state_frames, 1u);
  EXPECT_EQ(u.state.max_distance, 250.0);
  EXPECT_EQ(u.state.motion_rx, 3);
  EXPECT_EQ(u.state.persistent_error, 1);
  EXPECT_EQ(u.state.voltage_error, 0);
  EXPECT_EQ(u.state.send_quality, 1);
  EXPECT_EQ(u.version.major, 3);
  EXPECT_EQ(u.version.patch, 7);
  EXPECT_EQ(agg.stats().used, 2u);
}

TEST_F(Bare, RadarStateSaysQualityButNoneComes) {
  push(0.9, state(0, 1));
  for (int k = 0; k < 3; ++k) {
    const double t = 1.0 + 0.072 * k;
    push(t, status(0, 1, k));
    push(t + 0.0003, detection(0, 0, 5, 0));
  }
  push(1.3, status(0, 0, 3));
  ASSERT_EQ(out.cycles.size(), 4u);
  for (const auto& c : out.cycles) EXPECT_FALSE(c.short_cycle);
  EXPECT_EQ(agg.stats().units[0].cycles_missing_quality, 3u);  // each waited for quality that never came
  EXPECT_EQ(agg.stats().units[0].sends_quality, 0);
}

TEST(ProtocolMapping, QualityExpectAndStateFieldsAreChecked) {
  const can::Database db = can::loadDbc(std::string(CONFIG_DIR) + "/ars408.dbc");
  std::ifstream f(std::string(CONFIG_DIR) + "/ars408_mapping.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string good = ss.str();
  EXPECT_NO_THROW(can::RadarProtocol(db, good, "m.yaml"));
  auto fails = [&](const std::string& from, const std::string& to, const std::string& what) {
    std::string bad = good;
    const auto p = bad.find(from);
    ASSERT_NE(p, std::string::npos) << from;
    bad.replace(p, from.size(), to);
    try {
      can::RadarProtocol(db, bad, "m.yaml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("  expect: auto", "  per_cycle: true", "m.yaml: quality.per_cycle: replaced by quality.expect");
  fails("  expect: auto", "  expect: sometimes", "quality.expect: must be auto, always or never");
  fails("    output_type: RadarState_OutputTypeCfg", "    output_kind: RadarState_OutputTypeCfg",
        "radar_state.signals.output_kind: unknown field");
  fails("    major: Version_MajorRelease", "    major: Version_Major", "signal 'Version_Major' is not in message");
}

// A protocol copied or moved out of load() (the nodes' make_unique<RadarProtocol>(
// RadarProtocol::load(...))) kept a table of addresses into the object it came
// from: once that was gone, dbcLength() read freed memory (UBSan in the node:
// "load of value 200, which is not a valid value for type 'bool'"). The source is
// destroyed and its bytes overwritten here, so the old table reads garbage.
TEST(ProtocolMapping, ACopiedOrMovedProtocolReadsItsOwnMessages) {
  const VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  const can::RadarProtocol fresh = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  const can::FrameKind kinds[] = {can::FrameKind::kCycleStart, can::FrameKind::kDetection, can::FrameKind::kQuality,
                                  can::FrameKind::kSpeed,      can::FrameKind::kYawRate,   can::FrameKind::kRadarState,
                                  can::FrameKind::kVersion};
  for (bool move : {false, true}) {
    SCOPED_TRACE(move ? "moved" : "copied");
    void* raw = ::operator new(sizeof(can::RadarProtocol));
    auto* src = new (raw) can::RadarProtocol(can::RadarProtocol::load(config.dbc_file, config.mapping_file));
    std::unique_ptr<can::RadarProtocol> p(move ? new can::RadarProtocol(std::move(*src)) : new can::RadarProtocol(*src));
    src->~RadarProtocol();
    std::memset(raw, 0xC8, sizeof(can::RadarProtocol));
    for (const auto k : kinds) {
      EXPECT_EQ(p->dbcLength(k), fresh.dbcLength(k)) << int(k);
      EXPECT_EQ(p->neededLength(k), fresh.neededLength(k)) << int(k);
    }
    EXPECT_GT(p->dbcLength(can::FrameKind::kDetection), 0u);
    ::operator delete(raw);
  }
}

// A scale of the mapping that is NaN, Inf or 0 would turn every decoded speed
// or yaw rate into NaN, Inf or 0: refused in one line naming the file, the
// line and the key.
TEST(ProtocolMapping, ScalesMustBeFiniteAndNonzero) {
  const can::Database db = can::loadDbc(std::string(CONFIG_DIR) + "/ars408.dbc");
  std::ifstream f(std::string(CONFIG_DIR) + "/ars408_mapping.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string good = ss.str();
  auto lineOf = [](const std::string& text, size_t pos) {
    return std::to_string(1 + std::count(text.begin(), text.begin() + long(pos), '\n'));
  };
  auto fails = [&](const std::string& from, const std::string& to, const std::string& key, const std::string& got) {
    std::string bad = good;
    const auto p = bad.find(from);
    ASSERT_NE(p, std::string::npos) << from;
    bad.replace(p, from.size(), to);
    const std::string want = "m.yaml: line " + lineOf(bad, p + to.rfind("scale:")) + ": " + key +
                             ": must be a finite, nonzero number (got " + got + ")";
    try {
      can::RadarProtocol(db, bad, "m.yaml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), want);
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  const std::string yaw = "    scale: 0.017453292519943295";
  fails(yaw, "    scale: .nan", "vehicle.yaw_rate.scale", "nan");
  fails(yaw, "    scale: .inf", "vehicle.yaw_rate.scale", "inf");
  fails(yaw, "    scale: -.inf", "vehicle.yaw_rate.scale", "-inf");
  fails(yaw, "    scale: 0", "vehicle.yaw_rate.scale", "0");
  const std::string speed = "    backward_value: 2";
  fails(speed, speed + "\n    scale: .NaN", "vehicle.speed.scale", "nan");
  fails("  position: cartesian", "  position: polar\n  range: Cluster_DistLong\n  azimuth: Cluster_DistLat\n  azimuth_scale: .inf",
        "detection.azimuth_scale", "inf");
  // A negative scale (a sign convention) and the shipped ones are taken.
  std::string neg = good;
  neg.replace(neg.find(yaw), yaw.size(), "    scale: -0.017453292519943295");
  EXPECT_NO_THROW(can::RadarProtocol(db, neg, "m.yaml"));
  // Not a number at all: the wrong type, named.
  std::string text = good;
  text.replace(text.find(yaw), yaw.size(), "    scale: nan");
  EXPECT_THROW(can::RadarProtocol(db, text, "m.yaml"), ConfigError);
}
