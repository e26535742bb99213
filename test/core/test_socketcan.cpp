// The SocketCAN read path over a socketpair carrying struct can_frame /
// canfd_frame (this kernel has no AF_CAN), and the clear error on a real open.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "radar_slam/can/candump.h"
#include "radar_slam/can/socketcan_source.h"

using namespace radar_slam::can;

namespace {

Frame frame(const std::string& text) {
  Frame f;
  std::string why;
  EXPECT_TRUE(parseFrame(text, f, &why)) << why;
  return f;
}

void send(int fd, const Frame& f) {
  unsigned char buf[sizeof(canfd_frame)];
  const size_t n = toKernel(f, buf, sizeof(buf));
  ASSERT_GT(n, 0u);
  ASSERT_EQ(::send(fd, buf, n, 0), static_cast<ssize_t>(n));
}

struct Pair {
  int reader = -1, writer = -1;
  Pair() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    reader = sv[0];
    writer = sv[1];
    const int on = 1;
    ::setsockopt(reader, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof(on));
  }
};

// A CAN interface that comes and goes: every successful open is a new
// socketpair (its writer is the bus), an open while !available fails with
// `why`; `now` is the source's clock.
struct FlakyInterface {
  double now = 0.0;
  std::vector<Pair> pairs;
  int opens = 0;
  bool available = true;
  std::string why = "is down";
  std::unique_ptr<SocketCanSource> open(const SocketCanOptions& o) {
    return std::make_unique<SocketCanSource>(
        o,
        [this](const std::string& iface, std::string& err) {
          ++opens;
          if (!available) {
            err = "CAN interface '" + iface + "' " + why;
            return -1;
          }
          pairs.emplace_back();
          return pairs.back().reader;
        },
        [this] { return now; });
  }
  int writer() const { return pairs.back().writer; }
};

int64_t nowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

TEST(SocketCan, KernelLayoutRoundTrip) {
  for (const char* t : {"711#054FB1F57EA02199", "12345678#DEADBEEF", "123#R5", "333##1112233445566778899AABBCC",
                        "1ABCDEF0##3" "00112233445566778899AABBCCDDEEFF", "7FF#", "711#0011223344556677_C"}) {
    const Frame f = frame(t);
    unsigned char buf[sizeof(canfd_frame)];
    const size_t n = toKernel(f, buf, sizeof(buf));
    EXPECT_EQ(n, f.fd ? sizeof(canfd_frame) : sizeof(can_frame)) << t;
    Frame back;
    std::string why;
    ASSERT_TRUE(fromKernel(buf, n, back, &why)) << why;
    EXPECT_TRUE(back == f) << t << " -> " << formatFrame(back);
  }
  Frame out;
  std::string why;
  unsigned char junk[20] = {0};
  EXPECT_FALSE(fromKernel(junk, sizeof(junk), out, &why));
  EXPECT_NE(why.find("20 bytes"), std::string::npos);
}

TEST(SocketCan, ReadsClassicAndFdFramesWithTimestampsOverADescriptor) {
  Pair p;
  SocketCanOptions o;
  o.interfaces = {"can0"};
  SocketCanSource src(o, [&](const std::string&, std::string&) { return p.reader; }, nullptr);
  const int64_t before = nowUs();
  send(p.writer, frame("701#054FB1F57EA02199"));
  send(p.writer, frame("18FF0102##1" "00112233445566778899AABB"));
  Received r;
  ASSERT_EQ(src.read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_EQ(r.frame.id, 0x701u);
  EXPECT_EQ(r.iface, "can0");
  EXPECT_GE(r.stamp_us, before - 1000);
  EXPECT_LE(r.stamp_us, nowUs() + 1000);
  ASSERT_EQ(src.read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_TRUE(r.frame.fd);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.len, 12);
  EXPECT_EQ(src.read(r, 0.01), FrameSource::Result::kTimeout);
  EXPECT_EQ(src.counters().at("frames"), 2u);
}

TEST(SocketCan, BadlySizedReadsAreRejectedAndCounted) {
  Pair p;
  SocketCanSource src({}, [&](const std::string&, std::string&) { return p.reader; }, nullptr);
  const char junk[7] = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_EQ(::send(p.writer, junk, sizeof(junk), 0), 7);
  send(p.writer, frame("123#01"));
  Received r;
  EXPECT_EQ(src.read(r, 1.0), FrameSource::Result::kBadInput);
  EXPECT_NE(src.lastError().find("7 bytes"), std::string::npos) << src.lastError();
  EXPECT_EQ(src.read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_EQ(src.counters().at("bad_frames"), 1u);
}

TEST(SocketCan, IdFiltersDropOtherFrames) {
  Pair p;
  SocketCanOptions o;
  o.filters = {{0x700, 0x700}};
  SocketCanSource src(o, [&](const std::string&, std::string&) { return p.reader; }, nullptr);
  send(p.writer, frame("123#01"));
  send(p.writer, frame("711#02"));
  Received r;
  EXPECT_EQ(src.read(r, 1.0), FrameSource::Result::kTimeout);  // 0x123 is read and filtered
  ASSERT_EQ(src.read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_EQ(r.frame.id, 0x711u);
  EXPECT_EQ(src.counters().at("filtered"), 1u);
}

TEST(SocketCan, RecoversWithBackoffWhenTheInterfaceGoesDown) {
  FlakyInterface bus;
  SocketCanOptions o;
  o.reconnect_min_s = 0.1;
  o.reconnect_max_s = 0.4;
  auto src = bus.open(o);
  Received r;
  send(bus.writer(), frame("123#01"));
  ASSERT_EQ(src->read(r, 1.0), FrameSource::Result::kFrame);

  ::close(bus.writer());  // the interface goes away
  bus.available = false;
  EXPECT_EQ(src->read(r, 1.0), FrameSource::Result::kBadInput);
  EXPECT_FALSE(src->isUp("can0"));
  EXPECT_NE(src->lastError().find("down"), std::string::npos);
  // Retries happen at 0.1 s, then 0.2 s later, then capped at 0.4 s.
  for (const auto& step : std::vector<std::pair<double, int>>{{0.05, 1}, {0.11, 2}, {0.25, 2}, {0.32, 3}}) {
    bus.now = step.first;
    src->read(r, 0.0);
    EXPECT_EQ(bus.opens, step.second) << "at " << step.first << " s";
  }
  bus.available = true;
  bus.now = 0.70;
  src->read(r, 0.0);
  EXPECT_EQ(bus.opens, 3);  // next retry at 0.72
  bus.now = 0.73;
  src->read(r, 0.0);
  EXPECT_EQ(bus.opens, 4);
  EXPECT_TRUE(src->isUp("can0"));
  send(bus.writer(), frame("125#03"));
  ASSERT_EQ(src->read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_EQ(r.frame.id, 0x125u);
  EXPECT_EQ(src->counters().at("reconnects"), 1u);
  EXPECT_EQ(src->counters().at("disconnects"), 1u);
}

TEST(SocketCan, OpeningAMissingInterfaceIsAClearError) {
  SocketCanOptions o;
  o.interfaces = {"rslam_missing0"};
  try {
    SocketCanSource src(o);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    // Without AF_CAN (as here) the message says so; with it, it names the interface.
    const bool no_af_can = what.find("no AF_CAN") != std::string::npos;
    const bool no_iface = what.find("'rslam_missing0' does not exist") != std::string::npos;
    EXPECT_TRUE(no_af_can || no_iface) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

// The live node's choice (retry_at_start): an interface that is not there at
// start is down, named with the reason and retried, and read once it appears.
TEST(SocketCan, AnInterfaceMissingAtStartIsRetriedWhenAsked) {
  FlakyInterface bus;
  bus.available = false;
  bus.why = "does not exist";
  SocketCanOptions o;
  o.reconnect_min_s = 0.1;
  o.reconnect_max_s = 0.4;
  o.retry_at_start = true;
  auto src = bus.open(o);
  EXPECT_EQ(bus.opens, 1);
  EXPECT_FALSE(src->isUp("can0"));
  const std::string d = src->down();
  EXPECT_NE(d.find("CAN interface 'can0' down for 0.0 s (CAN interface 'can0' does not exist); next retry in 0.1 s"),
            std::string::npos)
      << d;
  EXPECT_EQ(d.find('\n'), std::string::npos);
  Received r;
  EXPECT_EQ(src->read(r, 0.0), FrameSource::Result::kTimeout);
  bus.now = 0.11;
  src->read(r, 0.0);
  EXPECT_EQ(bus.opens, 2);  // still missing: the back-off doubles
  bus.available = true;
  bus.now = 0.25;
  src->read(r, 0.0);
  EXPECT_EQ(bus.opens, 2);
  bus.now = 0.32;
  src->read(r, 0.0);
  EXPECT_EQ(bus.opens, 3);
  EXPECT_TRUE(src->down().empty());
  send(bus.writer(), frame("123#01"));
  ASSERT_EQ(src->read(r, 1.0), FrameSource::Result::kFrame);
  EXPECT_EQ(src->counters().at("disconnects"), 0u) << "never connected: not a disconnect";
  EXPECT_EQ(src->counters().at("reconnects"), 1u);
}
