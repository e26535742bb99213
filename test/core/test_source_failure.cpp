// The live CAN source failing and recovering, ROS-free: the SocketCAN source
// over socketpairs carrying struct can_frame (this kernel has no AF_CAN),
// read by the can_aggregator node's loop (AggregatorRunner) into the
// Aggregator. The bus carries whole cycles of the four units (RadarState
// first, so a cycle closes at its last detection); mid-run, with a cycle half
// sent, the source fails (the writer goes away: end of stream; or the
// descriptor is closed under the source), reopening fails twice, then the
// interface is back. Each test asserts no crash, the node's diagnostics level
// and message naming the interface while it is down and after, the reopen on
// the back-off, cycles and clouds resuming, and the books: every frame sent
// is counted and used, nothing else.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "radar_slam/aggregator/runner.h"
#include "radar_slam/can/socketcan_source.h"

using namespace radar_slam;
using can::Frame;
using Step = AggregatorRunner::Step;

namespace {

struct Pair {
  int reader = -1, writer = -1;
  Pair() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    reader = sv[0];
    writer = sv[1];
  }
  ~Pair() {
    if (writer >= 0) ::close(writer);  // the reader is the source's to close
  }
};

class SourceFailure : public ::testing::Test {
 protected:
  VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  Aggregator agg{config, protocol, config.aggregation};
  double now = 100.0;          // the source's clock (s), for the back-off
  double wall = 1700000000.0;  // the node's wall clock (s), for closing cycles on a quiet bus
  // The frames' stamps: no kernel timestamp on a socketpair, so the source
  // stamps each frame with this clock: 0.3 ms on from the last (a full bus),
  // never before the node's wall time (so a quiet spell shows as a gap).
  // Nothing here depends on how fast the test runs.
  int64_t stamp_us = 1700000000000000;
  bool available = true;
  int opens = 0;
  std::vector<std::unique_ptr<Pair>> pairs;
  std::unique_ptr<can::SocketCanSource> src;
  std::unique_ptr<AggregatorRunner> runner;
  Aggregator::Output out;
  uint64_t sent = 0, cycles = 0, short_cycles = 0, clouds = 0;
  unsigned counter = 0;

  void SetUp() override {
    can::SocketCanOptions o;
    o.interfaces = {"can0"};
    o.reconnect_min_s = 0.1;
    o.reconnect_max_s = 0.4;
    src = std::make_unique<can::SocketCanSource>(
        o,
        [this](const std::string& iface, std::string& err) {
          ++opens;
          if (!available) {
            err = "no such device " + iface;
            return -1;
          }
          pairs.push_back(std::make_unique<Pair>());
          return pairs.back()->reader;
        },
        [this] { return now; },
        [this] {
          stamp_us = std::max(stamp_us + 300, static_cast<int64_t>(wall * 1e6));
          return stamp_us;
        });
    runner = std::make_unique<AggregatorRunner>(agg, *src, AggregatorRunnerOptions{false, false});
    for (int s = 0; s < 4; ++s) {
      can::RadarStateFields st;
      st.output_type = 2;  // clusters
      st.send_quality = 0;
      st.sensor_id = s;
      st.max_distance = 196;
      st.motion_rx = 0;
      Frame f;
      ASSERT_TRUE(protocol.encodeRadarState(s, st, f));
      write(f);
      EXPECT_EQ(step(), Step::kFrame);
    }
  }

  void write(const Frame& f) {
    unsigned char buf[sizeof(canfd_frame)];
    const size_t n = can::toKernel(f, buf, sizeof(buf));
    ASSERT_EQ(::send(pairs.back()->writer, buf, n, 0), static_cast<ssize_t>(n));
    ++sent;
  }
  Step step() {
    const auto r = runner->read(0.0);
    const Step s = runner->handle(r, wall, wall, out);
    for (const auto& c : out.cycles) short_cycles += c.short_cycle;
    cycles += out.cycles.size();
    clouds += out.clouds.size();
    out.clear();
    return s;
  }
  // Unit `s`'s status announcing 3 detections and the first `n` of them, each read at once.
  void unitCycle(int s, unsigned n = 3) {
    Frame f;
    ASSERT_TRUE(protocol.encodeStatus(s, 3, counter++ & 0xFFFF, f));
    write(f);
    EXPECT_EQ(step(), Step::kFrame);
    for (unsigned i = 0; i < n; ++i) {
      can::DetectionFields d;
      d.id = i;
      d.x = 4.0 + i;
      d.y = 0.2 * s;
      d.rcs = 5.0;
      ASSERT_TRUE(protocol.encodeDetection(s, d, f));
      write(f);
      EXPECT_EQ(step(), Step::kFrame);
    }
  }
  void sets(int n) {
    for (int k = 0; k < n; ++k)
      for (int s = 0; s < 4; ++s) unitCycle(s);
  }
  AggregatorHealth health(uint64_t window_source_errors) const {
    return aggregatorHealth(false, agg.stats().frames, 0, window_source_errors, 1.0, runner->sourceDown());
  }

  // The fault has happened (the next read sees it): down, two failed
  // reopens, back, then 20 more sets of cycles.
  void failAndRecover(const std::string& reason) {
    const uint64_t clouds_before = clouds;
    EXPECT_EQ(step(), Step::kBadInput);
    EXPECT_EQ(runner->sourceErrors(), 1u);
    EXPECT_NE(runner->lastError().find("CAN interface 'can0' down (" + reason + ")"), std::string::npos)
        << runner->lastError();
    EXPECT_FALSE(src->isUp("can0"));
    AggregatorHealth h = health(1);
    EXPECT_EQ(h.level, AggregatorHealth::kError);
    EXPECT_NE(h.message.find("CAN interface 'can0' down"), std::string::npos) << h.message;
    EXPECT_NE(h.message.find(reason), std::string::npos) << h.message;

    available = false;
    // Quiet while down; the half-sent cycle closes short once its timeout has passed.
    now += 0.05, wall += 0.05;
    EXPECT_EQ(step(), Step::kQuiet);
    EXPECT_EQ(opens, 1) << "no retry before reconnect_min";
    now += 0.06, wall += 0.06;
    EXPECT_EQ(step(), Step::kQuiet);
    EXPECT_EQ(opens, 2);
    now += 0.21, wall += 0.21;
    EXPECT_EQ(step(), Step::kQuiet);
    EXPECT_EQ(opens, 3);
    h = health(0);
    EXPECT_EQ(h.level, AggregatorHealth::kError) << "still down, though no new source error";
    EXPECT_NE(h.message.find("no such device can0"), std::string::npos) << h.message;
    EXPECT_EQ(short_cycles, 1u);
    EXPECT_EQ(clouds, clouds_before + 1) << "FL's short cycle alone, once the cloud's time is up";

    available = true;
    now += 0.41, wall += 0.41;  // past the capped back-off (0.4 s)
    EXPECT_EQ(step(), Step::kQuiet);
    EXPECT_EQ(opens, 4);
    EXPECT_TRUE(src->isUp("can0"));
    EXPECT_EQ(runner->sourceDown(), "");
    h = health(0);
    EXPECT_EQ(h.level, AggregatorHealth::kOk) << h.message;

    sets(20);  // processing resumes
    EXPECT_EQ(clouds, clouds_before + 1 + 20);
    const AggregatorStats& st = agg.stats();
    EXPECT_EQ(src->counters().at("disconnects"), 1u);
    EXPECT_EQ(src->counters().at("reconnects"), 1u);
    EXPECT_EQ(src->counters().at("frames"), sent);
    EXPECT_EQ(src->counters().at("no_kernel_timestamp"), sent);  // every stamp from the test's clock
    // The books: every frame sent is counted and used; nothing is rejected.
    EXPECT_EQ(st.frames, sent);
    EXPECT_EQ(st.used, sent);
    for (size_t k = 0; k < kRejectCount; ++k) EXPECT_EQ(st.rejected[k], 0u) << rejectName(static_cast<Reject>(k));
    EXPECT_EQ(st.resets, 0u);
    EXPECT_EQ(cycles, 4u * 30 + 1);  // 10 sets, FL's short cycle, 20 sets
    EXPECT_EQ(st.units[0].short_cycles, 1u);
    for (int u = 1; u < 4; ++u) EXPECT_EQ(st.units[u].missing_in_cloud, 1u) << config.units[u].name;
    EXPECT_EQ(st.clouds, clouds);
  }
};

}  // namespace

TEST_F(SourceFailure, EndOfStreamMidCycleIsReportedReopenedAndTheBooksBalance) {
  sets(10);
  EXPECT_EQ(clouds, 10u);
  unitCycle(0, 1);  // FL: status and one of its three detections, then the interface goes away
  ::close(pairs.back()->writer);
  pairs.back()->writer = -1;
  failAndRecover("end of stream");
}

TEST_F(SourceFailure, ADescriptorClosedUnderTheSourceIsReportedReopenedAndTheBooksBalance) {
  sets(10);
  unitCycle(0, 1);
  ::close(pairs.back()->reader);  // closed under the source: poll reports it invalid
  failAndRecover("descriptor closed");
  // The new descriptor is the source's own and open (the old one was not closed twice).
  EXPECT_NE(::fcntl(pairs.back()->reader, F_GETFD), -1);
}
