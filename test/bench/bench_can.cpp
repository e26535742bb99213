// Benchmarks of the CAN path (Google Benchmark; figures, not pass/fail):
//  * decode of one Cluster_1_General frame (7 signals) -> items_per_second = frames/s
//  * the whole aggregator per frame: parse a candump line, classify, decode,
//    assemble the cycle, transform to base_link, publish the cloud
//  * the latency from a cycle's last frame to its published cloud
#include <benchmark/benchmark.h>

#include <sstream>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/can/candump.h"

using namespace radar_slam;

namespace {

struct Setup {
  VehicleConfig config = loadVehicleConfig(std::string(CONFIG_DIR) + "/tuktuk.yaml");
  can::RadarProtocol protocol = can::RadarProtocol::load(config.dbc_file, config.mapping_file);
  std::vector<std::string> lines;  // a realistic log: 4 units x 40 detections at 20 Hz + 2 x 50 Hz motion

  Setup() {
    int64_t t0 = 1700000000000000LL;
    uint32_t seed = 1;
    auto rnd = [&]() { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    for (int k = 0; k < 400; ++k) {  // 20 s
      for (int s = 0; s < 4; ++s) {
        can::Received r;
        r.iface = "can0";
        r.stamp_us = t0 + k * 50000 + s * 12500;
        protocol.encodeStatus(s, 40, k, r.frame);
        lines.push_back(can::formatLogLine(r));
        for (int i = 0; i < 40; ++i) {
          can::DetectionFields d;
          d.id = i;
          d.x = 1.0 + (rnd() % 500) * 0.02;
          d.y = -5.0 + (rnd() % 500) * 0.02;
          d.vx = -2.0;
          d.rcs = -10.0 + (rnd() % 40);
          r.stamp_us += 60;
          protocol.encodeDetection(s, d, r.frame);
          lines.push_back(can::formatLogLine(r));
        }
      }
      for (int j = 0; j < 2; ++j) {  // 2.5 x (speed, yaw) per 50 ms, rounded to 2
        can::Received r;
        r.iface = "can0";
        r.stamp_us = t0 + k * 50000 + j * 25000 + 100;
        protocol.encodeSpeed(2.5, r.frame);
        lines.push_back(can::formatLogLine(r));
        r.stamp_us += 10;
        protocol.encodeYawRate(0.1, r.frame);
        lines.push_back(can::formatLogLine(r));
      }
    }
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

void BM_DecodeDetectionFrame(benchmark::State& state) {
  auto& s = setup();
  can::Frame f;
  can::DetectionFields d;
  d.id = 7;
  d.x = 12.4;
  d.y = -3.2;
  d.vx = -2.25;
  d.vy = 0.5;
  d.rcs = 4.5;
  s.protocol.encodeDetection(2, d, f);
  can::DetectionFields out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.protocol.classify(f));
    benchmark::DoNotOptimize(s.protocol.decodeDetection(f, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frames/s: classify + 7 signals + range check");
}
BENCHMARK(BM_DecodeDetectionFrame);

void BM_AggregatorPerFrame(benchmark::State& state) {
  auto& s = setup();
  Aggregator::Output out;
  can::Received r;
  size_t frames = 0;
  for (auto _ : state) {
    Aggregator agg(s.config, s.protocol, s.config.aggregation);
    for (const auto& l : s.lines) {
      can::parseLogLine(l, r);
      agg.push(r, out);
      out.clear();
    }
    frames += s.lines.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.SetLabel("frames/s: parse line, decode, assemble, transform");
}
BENCHMARK(BM_AggregatorPerFrame)->Unit(benchmark::kMillisecond);

// Latency: everything up to the last frame of the last unit's cycle is pushed
// outside the timed region; the timed push closes the cycle and emits the cloud.
void BM_LastFrameToCloud(benchmark::State& state) {
  auto& s = setup();
  std::vector<can::Received> frames;
  for (size_t i = 0; i < 1 + 4 * 41; ++i) {
    can::Received r;
    can::parseLogLine(s.lines[i], r);
    frames.push_back(r);
  }
  Aggregator::Output out;
  for (auto _ : state) {
    state.PauseTiming();
    Aggregator agg(s.config, s.protocol, s.config.aggregation);
    for (size_t i = 0; i + 1 < 4 * 41; ++i) agg.push(frames[i], out);
    out.clear();
    state.ResumeTiming();
    agg.push(frames[4 * 41 - 1], out);
    benchmark::DoNotOptimize(out.clouds.size());
    state.PauseTiming();
    if (out.clouds.size() != 1) state.SkipWithError("the last frame did not publish a cloud");
    out.clear();
    state.ResumeTiming();
  }
  state.SetLabel("push of the cycle's last frame -> cloud of 160 points");
}
BENCHMARK(BM_LastFrameToCloud)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
