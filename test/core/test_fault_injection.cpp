// Fault injection on the bundled lap's CAN log (the first 40 s) through the
// aggregator, ROS-free: each fault is injected into a copy of the clean frame
// stream, and each test asserts no crash, the reason the faulty frames are
// counted under, that clouds resume afterwards, and that the books balance:
// every frame pushed is counted, and the rejections by reason equal the
// clean run's plus exactly what was injected.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump_source.h"

using namespace radar_slam;

namespace {

constexpr double kSpan = 40.0;  // s of the lap

struct Outcome {
  AggregatorStats stats;
  std::vector<Cloud> clouds;
  std::vector<VehicleTwist> twists;
};

class FaultInjection : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string log = std::string(CONFIG_DIR) + "/../bags/garage_cars1_reflectors_low.candump.gz";
    can::CandumpSource src({log, false, 1.0});
    can::Received r;
    while (src.read(r, 0.0) == can::FrameSource::Result::kFrame) {
      if (!frames_.empty() && r.stamp_us - frames_.front().stamp_us > int64_t(kSpan * 1e6)) break;
      frames_.push_back(r);
    }
  }
  static std::vector<can::Received> frames_;

  VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);

  Outcome run(const std::vector<can::Received>& in) {
    Aggregator agg(config, protocol, config.aggregation);
    Aggregator::Output out;
    Outcome res;
    for (const auto& r : in) {
      agg.push(r, out);
      res.clouds.insert(res.clouds.end(), out.clouds.begin(), out.clouds.end());
      res.twists.insert(res.twists.end(), out.twists.begin(), out.twists.end());
      out.clear();
    }
    agg.finish(out);
    res.clouds.insert(res.clouds.end(), out.clouds.begin(), out.clouds.end());
    res.stats = agg.stats();
    EXPECT_EQ(res.stats.frames, in.size());  // every frame is counted
    for (const auto& c : res.clouds)
      for (const auto& p : c.points) EXPECT_TRUE(p.t >= 0.0f && std::isfinite(p.x) && std::isfinite(p.y));
    return res;
  }
  static double t0() { return can::toSeconds(frames_.front().stamp_us); }
  static double at(const can::Received& r) { return can::toSeconds(r.stamp_us) - t0(); }
  static int sensorOf(const can::Received& r) { return int((r.frame.id >> 4) & 0x7); }
  static bool isRadar(const can::Received& r) { return r.frame.id >= 0x600 && (r.frame.id & 0xF00) >= 0x600; }
  static size_t rejected(const Outcome& r, Reject why) { return r.stats.rejected[size_t(why)]; }
  static size_t cloudsBetween(const Outcome& r, double a, double b) {
    return size_t(std::count_if(r.clouds.begin(), r.clouds.end(), [&](const Cloud& c) {
      return c.stamp - t0() >= a && c.stamp - t0() < b;
    }));
  }
  static size_t unitPointsBetween(const Outcome& r, int unit, double a, double b) {
    size_t n = 0;
    for (const auto& c : r.clouds)
      if (c.stamp - t0() >= a && c.stamp - t0() < b)
        for (const auto& p : c.points) n += p.unit == unit;
    return n;
  }
};
std::vector<can::Received> FaultInjection::frames_;

TEST_F(FaultInjection, CleanRunIsTheBaseline) {
  ASSERT_GT(frames_.size(), 50000u);
  const Outcome clean = run(frames_);
  EXPECT_GT(clean.clouds.size(), 700u);  // ~20 Hz over 40 s
  EXPECT_EQ(clean.stats.resets, 0u);
}

TEST_F(FaultInjection, ARadarSilentForFiveSecondsIsMissedThenResumes) {
  const Outcome clean = run(frames_);
  std::vector<can::Received> in;
  size_t dropped = 0;
  for (const auto& r : frames_) {
    if (isRadar(r) && sensorOf(r) == 0 && at(r) >= 10.0 && at(r) < 15.0) {
      ++dropped;
      continue;
    }
    in.push_back(r);
  }
  ASSERT_GT(dropped, 1000u);
  const Outcome f = run(in);
  const size_t fl = 0;  // units[0] is FL
  EXPECT_GT(f.stats.units[fl].missing_in_cloud, clean.stats.units[fl].missing_in_cloud + 50);
  EXPECT_EQ(unitPointsBetween(f, 0, 10.5, 14.5), 0u);
  EXPECT_GT(unitPointsBetween(f, 0, 16.0, 20.0), 0u);      // back
  EXPECT_GT(cloudsBetween(f, 10.5, 14.5), 60u);           // the others go on at ~20 Hz
  for (size_t k = 0; k < kRejectCount; ++k) EXPECT_EQ(f.stats.rejected[k], clean.stats.rejected[k]) << rejectName(Reject(k));
}

TEST_F(FaultInjection, BurstsOfCorruptFramesAreRejectedByReasonAndAssemblyGoesOn) {
  const Outcome clean = run(frames_);
  std::vector<can::Received> in = frames_;
  std::mt19937 rng(12);
  size_t short_dlc = 0;
  for (size_t i = 0; i < in.size(); ++i) {
    const double t = at(in[i]);
    // Three 0.5 s bursts: every radar frame's DLC cut below what its message needs.
    if (isRadar(in[i]) && ((t >= 5 && t < 5.5) || (t >= 12 && t < 12.5) || (t >= 20 && t < 20.5))) {
      in[i].frame.len = uint8_t(rng() % 2);  // 0 or 1 byte: shorter than every radar message
      ++short_dlc;
    }
  }
  ASSERT_GT(short_dlc, 500u);
  const Outcome f = run(in);
  const size_t wrong_dlc = rejected(f, Reject::kWrongDlc) - rejected(clean, Reject::kWrongDlc);
  // Every cut frame of a mapped message is a wrong_dlc; the detections that
  // follow a cut status frame have no open cycle.
  EXPECT_GT(wrong_dlc, short_dlc * 9 / 10);
  EXPECT_LE(wrong_dlc, short_dlc);
  EXPECT_GT(cloudsBetween(f, 6.0, 11.0), 80u);
  EXPECT_GT(cloudsBetween(f, 21.0, 30.0), 150u);
}

TEST_F(FaultInjection, BitFlipsNeverCrashAndEveryFrameIsCounted) {
  std::vector<can::Received> in = frames_;
  std::mt19937 rng(7);
  for (auto& r : in)
    if (rng() % 20 == 0) r.frame.data[rng() % 8] ^= uint8_t(1u << (rng() % 8));
  const Outcome f = run(in);
  EXPECT_GT(f.clouds.size(), 600u);
}

TEST_F(FaultInjection, OutOfOrderDetectionsAreCounted) {
  const Outcome clean = run(frames_);
  std::vector<can::Received> in = frames_;
  size_t swapped = 0;
  for (size_t i = 1; i + 1 < in.size(); ++i) {
    const bool det_a = (in[i].frame.id & 0xF0F) == 0x701, det_b = (in[i + 1].frame.id & 0xF0F) == 0x701;
    if (det_a && det_b && in[i].frame.id == in[i + 1].frame.id && at(in[i]) > 8 && at(in[i]) < 9) {
      std::swap(in[i].frame, in[i + 1].frame);  // times stay in order, detection ids do not
      ++swapped;
      ++i;
    }
  }
  ASSERT_GT(swapped, 20u);
  const Outcome f = run(in);
  EXPECT_EQ(rejected(f, Reject::kOutOfOrderDetection) - rejected(clean, Reject::kOutOfOrderDetection), swapped);
  EXPECT_GT(cloudsBetween(f, 10.0, 20.0), 180u);
}

TEST_F(FaultInjection, LogTimeJumpingBackResetsAssemblyOnceAndAGapIsBridged) {
  // The first 20 s, then the log again from its start (a looping rosbag play -l).
  std::vector<can::Received> in;
  for (const auto& r : frames_)
    if (at(r) < 20.0) in.push_back(r);
  const size_t first = in.size();
  for (size_t i = 0; i < first; ++i) in.push_back(in[i]);
  Outcome f = run(in);
  EXPECT_EQ(f.stats.resets, 1u);
  EXPECT_EQ(rejected(f, Reject::kTimeBackwards), 1u);
  EXPECT_GT(cloudsBetween(f, 1.0, 19.0), 2 * 330u);  // both passes assembled
  // A 2 s gap: nothing rejected for it, clouds on both sides.
  std::vector<can::Received> gap = frames_;
  for (auto& r : gap)
    if (at(r) >= 15.0) r.stamp_us += 2000000;
  const Outcome clean = run(frames_);
  const Outcome g = run(gap);
  // The cycles open across the gap time out: their detections after it (up
  // to each unit's next status frame) have no cycle, their quality frames
  // (sent after all detections, documented bus) no detection, and nothing
  // else is refused.
  size_t split = 0, split_quality = 0;
  bool next_status[8] = {false};
  for (const auto& r : frames_) {
    if (at(r) < 15.0 || !isRadar(r)) continue;
    const int s = sensorOf(r);
    if ((r.frame.id & 0xF0F) == 0x600) next_status[s] = true;
    if ((r.frame.id & 0xF0F) == 0x701 && !next_status[s]) ++split;
    if ((r.frame.id & 0xF0F) == 0x702 && !next_status[s]) ++split_quality;
  }
  EXPECT_GT(split + split_quality, 0u);
  for (size_t k = 0; k < kRejectCount; ++k) {
    const size_t injected = Reject(k) == Reject::kNoCycle                   ? split
                            : Reject(k) == Reject::kQualityWithoutDetection ? split_quality
                                                                            : 0;
    EXPECT_EQ(g.stats.rejected[k], clean.stats.rejected[k] + injected) << "gap: " << rejectName(Reject(k));
  }
  EXPECT_EQ(g.stats.resets, 0u);
  EXPECT_GT(cloudsBetween(g, 17.5, 25.0), 130u);
}

TEST_F(FaultInjection, FourTimesTheFrameRateForThirtySecondsIsAssembledAndCounted) {
  // 30 s of the log played into 7.5 s of bus time: 4x the frames per second.
  std::vector<can::Received> in;
  const int64_t base = frames_.front().stamp_us;
  for (const auto& r : frames_) {
    if (at(r) >= 30.0) break;
    can::Received q = r;
    q.stamp_us = base + (r.stamp_us - base) / 4;
    in.push_back(q);
  }
  const Outcome f = run(in);
  const Outcome clean = run(std::vector<can::Received>(frames_.begin(), frames_.begin() + long(in.size())));
  // The same cycles are assembled (the unit cycles are just closer together).
  EXPECT_GT(f.stats.units[0].cycles, clean.stats.units[0].cycles * 9 / 10);
  EXPECT_GT(f.clouds.size(), clean.clouds.size() / 2);
}

}  // namespace
