// QueuedSink (include/radar_slam/offline/queued_sink.h): the inner sink gets
// every scan in order on one thread of its own, with the odometry as it was;
// the converter stage never runs more than `depth` scans ahead; an error of
// the inner sink reaches the caller and stops the rest; a PoseLookup that is
// not a PoseHistory is used on the caller's thread; bad depths are refused.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "radar_slam/offline/queued_sink.h"

using namespace radar_slam;

namespace {

struct Recorder : ScanSink {
  std::vector<Time> stamps;
  std::vector<size_t> odom_sizes;
  std::vector<std::thread::id> threads;
  Pose2D in_base;
  std::vector<std::pair<Time, double>> yaw_var;
  int throw_at = -1;                 // throw on this scan
  std::atomic<int> slow_ms{0};       // per scan
  std::atomic<size_t> finished{0};
  void onScan(const Scan& s, const PoseLookup& odom) override {
    if (slow_ms) std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
    if (int(stamps.size()) == throw_at) throw std::runtime_error("inner sink failed at scan " + std::to_string(throw_at));
    stamps.push_back(s.stamp);
    const auto* h = dynamic_cast<const PoseHistory*>(&odom);
    odom_sizes.push_back(h ? h->size() : 0);
    threads.push_back(std::this_thread::get_id());
  }
  void setScanInBase(const Pose2D& p) override { in_base = p; }
  void setOdometryYawVariance(const std::vector<std::pair<Time, double>>& v) override { yaw_var = v; }
  void finish(const std::string&, std::map<std::string, std::string>& summary) override {
    finished = stamps.size();
    summary["scans"] = std::to_string(stamps.size());
  }
};

struct FixedLookup : PoseLookup {  // not a PoseHistory
  bool at(Time, Pose2D& out) const override { out = Pose2D{}; return true; }
  bool atTimes(Time, double, size_t n, Pose2D* out) const override {
    for (size_t i = 0; i < n; ++i) out[i] = Pose2D{};
    return true;
  }
  bool empty() const override { return false; }
  Time earliest() const override { return 0; }
  Time latest() const override { return 1e9; }
};

// Odometry of one pose at t = 0 (these tests look only at the scans).
PoseHistory standing() {
  PoseHistory odom(1e9);
  odom.add(0.0, Pose2D{});
  return odom;
}

Scan scanAt(Time t) {
  Scan s;
  s.stamp = t;
  s.ranges = {1.f, 2.f, 3.f};
  return s;
}

}  // namespace

TEST(QueuedSink, EveryScanInOrderOnOneOtherThreadWithTheOdometry) {
  PoseHistory odom(1e9);
  for (int i = 0; i < 100; ++i) odom.add(0.1 * i, Pose2D{0.1 * i, 0, 0});
  Recorder inner;
  inner.slow_ms = 1;
  std::map<std::string, std::string> summary;
  {
    QueuedSink q(&inner, 8);
    q.setScanInBase(Pose2D{0.5, 0, 0});
    q.setOdometryYawVariance({{0.0, 1e-4}});
    for (int i = 0; i < 200; ++i) q.onScan(scanAt(1.0 + i), odom);
    odom.clear();  // the queue reads its own copy
    q.finish("/tmp", summary);
    EXPECT_LE(q.mostWaiting(), 8u);
    EXPECT_GE(q.mostWaiting(), 2u);  // the inner sink is slower than the caller: the queue filled
  }
  ASSERT_EQ(inner.stamps.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(inner.stamps[size_t(i)], 1.0 + i);
  EXPECT_EQ(inner.finished, 200u);
  EXPECT_EQ(summary["scans"], "200");
  EXPECT_EQ(inner.in_base.x, 0.5);
  ASSERT_EQ(inner.yaw_var.size(), 1u);
  for (size_t n : inner.odom_sizes) EXPECT_EQ(n, 100u);
  for (const auto& id : inner.threads) {
    EXPECT_EQ(id, inner.threads.front());
    EXPECT_NE(id, std::this_thread::get_id());
  }
}

TEST(QueuedSink, AnErrorOfTheInnerSinkReachesTheCallerAndStopsTheRest) {
  const PoseHistory odom = standing();
  Recorder inner;
  inner.throw_at = 5;
  QueuedSink q(&inner, 4);
  bool thrown = false;
  try {
    for (int i = 0; i < 1000; ++i) q.onScan(scanAt(i), odom);
    q.drain();
  } catch (const std::runtime_error& e) {
    thrown = true;
    EXPECT_NE(std::string(e.what()).find("inner sink failed at scan 5"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(thrown);
  EXPECT_EQ(inner.stamps.size(), 5u);  // none after the failing one
}

TEST(QueuedSink, StoppedWithScansWaitingWithoutHandingThemOn) {
  const PoseHistory odom = standing();
  Recorder inner;
  inner.slow_ms = 20;
  {
    QueuedSink q(&inner, 50);
    for (int i = 0; i < 50; ++i) q.onScan(scanAt(i), odom);
  }  // destroyed at once, as when the converter stage throws
  EXPECT_LT(inner.stamps.size(), 50u);
  EXPECT_EQ(inner.finished, 0u);
}

TEST(QueuedSink, AnotherKindOfOdometryIsUsedOnTheCallersThread) {
  FixedLookup odom;
  Recorder inner;
  QueuedSink q(&inner, 4);
  for (int i = 0; i < 10; ++i) q.onScan(scanAt(i), odom);
  ASSERT_EQ(inner.stamps.size(), 10u);  // already, without a drain
  for (const auto& id : inner.threads) EXPECT_EQ(id, std::this_thread::get_id());
}

TEST(QueuedSink, RefusesNoInnerSinkAndADepthOfZero) {
  Recorder inner;
  EXPECT_THROW(QueuedSink(nullptr, 4), std::invalid_argument);
  EXPECT_THROW(QueuedSink(&inner, 0), std::invalid_argument);
}
