// The nodes' policies, moved out of the ROS wrappers and tested here without a
// master: DDAF's wait-for-tf and drop queue (CloudQueue), the SLAM node's
// scan-loss count (SequenceGap) and the CAN aggregator's read loop
// (AggregatorRunner: restamping, looping, quiet-bus closing) on an in-memory
// CAN source.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "radar_slam/aggregator/runner.h"
#include "radar_slam/can/memory_source.h"
#include "radar_slam/ddaf/cloud_queue.h"
#include "radar_slam/sequence_gap.h"

using namespace radar_slam;

namespace {

Cloud cloudAt(Time stamp, float t_max = 0.0f) {
  Cloud c;
  c.stamp = stamp;
  for (int i = 0; i < 20; ++i) {
    RadarPoint p;
    p.x = 3.0f + 0.1f * float(i);
    p.y = -1.0f + 0.1f * float(i);
    p.rcs = 5.0f;
    p.t = i % 2 ? t_max : 0.0f;
    c.points.push_back(p);
  }
  return c;
}

ConverterOptions closest() {
  ConverterOptions o;
  o.kind = ConverterKind::kClosest;
  o.lnib = 1;
  return o;
}

struct Events {
  std::vector<CloudQueue::Event> seen;
  std::vector<Time> scans;
  CloudQueue::Handler handler() {
    return [this](CloudQueue::Event e, const ScanOutput& out) {
      seen.push_back(e);
      if (e == CloudQueue::Event::kScan) scans.push_back(out.scan.stamp);
    };
  }
};

}  // namespace

TEST(CloudQueue, ACloudWaitsForOdometryWithinTheToleranceThenIsDropped) {
  ScanConverter conv(closest());
  PoseHistory odom(1e9);
  for (int i = 0; i <= 10; ++i) odom.add(0.1 * i, {0.1 * i, 0.0, 0.0});  // odometry up to t = 1.0
  CloudQueue q(0.3);
  Events ev;
  q.push(cloudAt(0.5));
  q.push(cloudAt(1.2));  // beyond the odometry
  q.push(cloudAt(1.25));
  q.process(conv, odom, 1.3, ev.handler());
  ASSERT_EQ(ev.seen.size(), 1u);
  EXPECT_EQ(ev.seen[0], CloudQueue::Event::kScan);
  EXPECT_EQ(q.size(), 2u);  // 1.2 waits (0.1 s old), 1.25 behind it
  EXPECT_EQ(q.stats().waits, 1u);
  // Still within the tolerance (0.25 s old at 1.45): waits again.
  q.process(conv, odom, 1.45, ev.handler());
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.stats().waits, 2u);
  // Odometry reaches 1.22: the first converts, the second still waits.
  odom.add(1.22, {1.22, 0.0, 0.0});
  q.process(conv, odom, 1.45, ev.handler());
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(ev.scans.size(), 2u);
  EXPECT_GT(ev.scans.back(), ev.scans.front());
  // 0.31 s old: past the tolerance, dropped and counted.
  q.process(conv, odom, 1.25 + 0.31, ev.handler());
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(ev.seen.back(), CloudQueue::Event::kDroppedWaiting);
  EXPECT_EQ(q.stats().dropped_waiting, 1u);
  EXPECT_EQ(q.stats().scans, 2u);
}

TEST(CloudQueue, ACloudBeforeTheOdometryIsDroppedAtOnce) {
  ScanConverter conv(closest());
  PoseHistory odom(1e9);
  odom.add(10.0, {0, 0, 0});
  odom.add(11.0, {1, 0, 0});
  CloudQueue q(100.0);  // however long it might wait
  Events ev;
  q.push(cloudAt(9.0));
  q.push(cloudAt(10.5));
  q.process(conv, odom, 10.5, ev.handler());
  ASSERT_EQ(ev.seen.size(), 2u);
  EXPECT_EQ(ev.seen[0], CloudQueue::Event::kDroppedNoOdometry);
  EXPECT_EQ(ev.seen[1], CloudQueue::Event::kScan);
  EXPECT_EQ(q.stats().dropped_no_odometry, 1u);
  EXPECT_EQ(q.stats().waits, 0u);
}

TEST(CloudQueue, TimeGoingBackwardsClearsTheQueueAndTheConverterAndIsCountedOncePerJump) {
  ScanConverter conv(closest());
  PoseHistory odom(1e9);
  for (int i = 0; i <= 30; ++i) odom.add(0.1 * i, {0.0, 0.0, 0.0});
  CloudQueue q(0.3);
  Events ev;
  EXPECT_TRUE(q.push(cloudAt(2.0)));
  q.process(conv, odom, 2.0, ev.handler());  // converted: the converter's last stamp is 2.0
  EXPECT_TRUE(q.push(cloudAt(5.0)));         // waits (no odometry yet)
  q.process(conv, odom, 5.0, ev.handler());
  EXPECT_EQ(q.size(), 1u);
  EXPECT_FALSE(q.push(cloudAt(1.0)));  // a looping replay: the waiting cloud goes
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.stats().time_resets, 1u);
  const uint64_t converter_resets = conv.stats().resets;
  q.process(conv, odom, 1.0, ev.handler());  // older than the converter's last: its buffer is cleared too
  EXPECT_EQ(conv.stats().resets, converter_resets + 1);
  EXPECT_EQ(q.stats().time_resets, 1u);  // one jump back in the input, counted once (on arrival)
  EXPECT_EQ(q.size(), 0u);
  EXPECT_FALSE(q.push(cloudAt(0.5)));    // a second jump back with nothing waiting: counted too
  EXPECT_EQ(q.stats().time_resets, 2u);
}

TEST(SequenceGap, CountsTheMissingNumbersNotRestartsOrTheFirst) {
  SequenceGap g;
  EXPECT_EQ(g.observe(100), 0u);  // the first one seen
  EXPECT_EQ(g.observe(101), 0u);
  EXPECT_EQ(g.observe(105), 3u);  // 102, 103, 104
  EXPECT_EQ(g.observe(105), 0u);  // a duplicate
  EXPECT_EQ(g.observe(3), 0u);    // the publisher restarted lower
  EXPECT_EQ(g.observe(5), 1u);
  EXPECT_EQ(g.total(), 4u);
  // The 32-bit numbers wrap: 0xffffffff -> 1 lost only 0.
  EXPECT_EQ(g.observe(0xfffffffeu), 0u);  // far ahead is taken as a restart, not 4 billion losses
  EXPECT_EQ(g.observe(0xffffffffu), 0u);
  EXPECT_EQ(g.observe(1u), 1u);
  EXPECT_EQ(g.total(), 5u);
}

namespace {

// A bus of four units, each with one complete cycle per period, then silence.
struct Bus {
  VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);

  can::MemorySource::Entry entry(double t, const can::Frame& f) {
    can::MemorySource::Entry e;
    e.frame.stamp_us = std::llround(t * 1e6);
    e.frame.iface = "can0";
    e.frame.frame = f;
    return e;
  }
  // `cycles` rounds of: every unit's state once, then status + 3 detections per unit.
  std::vector<can::MemorySource::Entry> frames(double t0, int cycles) {
    std::vector<can::MemorySource::Entry> out;
    for (int s = 0; s < 4; ++s) {
      can::RadarStateFields st;
      st.output_type = 2;
      st.send_quality = 0;
      st.sensor_id = s;
      st.max_distance = 196;
      st.motion_rx = 0;
      can::Frame f;
      EXPECT_TRUE(protocol.encodeRadarState(s, st, f));
      out.push_back(entry(t0, f));
    }
    for (int k = 0; k < cycles; ++k)
      for (int s = 0; s < 4; ++s) {
        const double t = t0 + 0.01 + 0.05 * k + 0.005 * s;
        can::Frame f;
        EXPECT_TRUE(protocol.encodeStatus(s, 3, unsigned(k), f));
        out.push_back(entry(t, f));
        for (unsigned i = 0; i < 3; ++i) {
          can::DetectionFields d;
          d.id = i;
          d.x = 5.0;
          d.y = 0.2 * i;
          d.rcs = 5.0;
          EXPECT_TRUE(protocol.encodeDetection(s, d, f));
          out.push_back(entry(t + 0.0005 * (i + 1), f));
        }
      }
    return out;
  }
};

}  // namespace

TEST(AggregatorRunner, ALogIsRestampedAndEndsWithItsLastCycleClosed) {
  Bus bus;
  Aggregator agg(bus.config, bus.protocol);
  can::MemorySource src(bus.frames(1000.0, 3));
  AggregatorRunner run(agg, src, {});
  Aggregator::Output out;
  size_t clouds = 0, frames = 0;
  AggregatorRunner::Step s;
  double first_stamp = -1;
  do {
    s = run.handle(run.read(0.05), 5.0, 7.0, out);
    if (s == AggregatorRunner::Step::kFrame && ++frames == 1) {
      EXPECT_TRUE(run.firstOfPass());
      first_stamp = run.lastLogTime() + run.offset();
    }
    clouds += out.clouds.size();
    out.clear();
  } while (s != AggregatorRunner::Step::kEnded);
  EXPECT_EQ(frames, 4u + 3 * 4 * 4);
  EXPECT_EQ(clouds, 3u);
  EXPECT_DOUBLE_EQ(first_stamp, 7.0);  // the first frame at the node clock's now
  EXPECT_TRUE(run.ended());
  EXPECT_FALSE(run.failed());
  EXPECT_EQ(run.passes(), 1u);
}

TEST(AggregatorRunner, ALoopingLogStartsAgainWithStampsStillIncreasing) {
  Bus bus;
  Aggregator agg(bus.config, bus.protocol);
  can::MemorySource src(bus.frames(1000.0, 2));
  AggregatorRunnerOptions o;
  o.loop = true;
  AggregatorRunner run(agg, src, o);
  Aggregator::Output out;
  std::vector<double> stamps;
  size_t wraps = 0;
  while (wraps < 3) {
    const auto s = run.handle(run.read(0.05), 0.0, 50.0, out);
    if (s == AggregatorRunner::Step::kWrapped) ++wraps;
    for (const auto& c : out.clouds) stamps.push_back(c.stamp + run.offset());
    out.clear();
    ASSERT_NE(s, AggregatorRunner::Step::kEnded);
  }
  EXPECT_EQ(run.passes(), 4u);
  ASSERT_EQ(stamps.size(), 6u);  // two clouds per pass, three passes
  for (size_t i = 1; i < stamps.size(); ++i) EXPECT_GT(stamps[i], stamps[i - 1]) << i;
  EXPECT_EQ(agg.stats().resets, 0u);  // a deliberate restart, not a jump back in time
}

TEST(AggregatorRunner, AQuietLiveBusClosesTheOpenCycleByWallTime) {
  Bus bus;
  auto frames = bus.frames(1000.0, 1);
  frames.pop_back();  // the last unit's cycle misses a detection: it stays open
  Aggregator agg(bus.config, bus.protocol);
  can::MemorySource src(frames, /*live=*/true);
  AggregatorRunner run(agg, src, {});
  Aggregator::Output out;
  double wall = 100.0;
  for (size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(run.handle(run.read(0.05), wall, wall, out), AggregatorRunner::Step::kFrame);
  EXPECT_DOUBLE_EQ(run.offset(), 0.0);  // live stamps are wall time: never shifted
  EXPECT_TRUE(out.clouds.empty());
  out.clear();
  // Quiet for less than the cycle timeout: nothing closes.
  EXPECT_EQ(run.handle(run.read(0.05), wall + 0.5 * bus.config.aggregation.cycle_timeout, wall, out),
            AggregatorRunner::Step::kQuiet);
  EXPECT_TRUE(out.clouds.empty());
  // Quiet for longer: the short cycle closes and the cloud of all four units goes out.
  EXPECT_EQ(run.handle(run.read(0.05), wall + 2.0 * bus.config.aggregation.cycle_timeout, wall, out),
            AggregatorRunner::Step::kQuiet);
  ASSERT_EQ(out.clouds.size(), 1u);
  EXPECT_EQ(out.clouds[0].short_cycles, 1u);
  EXPECT_FALSE(run.ended());
}

TEST(AggregatorRunner, BadInputIsCountedAndTheLoopGoesOn) {
  Bus bus;
  auto frames = bus.frames(1000.0, 1);
  can::MemorySource::Entry bad;
  bad.bad = "not a candump line";
  frames.insert(frames.begin() + 2, bad);
  Aggregator agg(bus.config, bus.protocol);
  can::MemorySource src(frames);
  AggregatorRunner run(agg, src, {});
  Aggregator::Output out;
  size_t bad_steps = 0;
  AggregatorRunner::Step s;
  do {
    s = run.handle(run.read(0.05), 0.0, 0.0, out);
    bad_steps += s == AggregatorRunner::Step::kBadInput;
  } while (s != AggregatorRunner::Step::kEnded);
  EXPECT_EQ(bad_steps, 1u);
  EXPECT_EQ(run.sourceErrors(), 1u);
  EXPECT_EQ(run.lastError(), "memory:3: not a candump line");
  EXPECT_EQ(agg.stats().frames, frames.size() - 1);
}
