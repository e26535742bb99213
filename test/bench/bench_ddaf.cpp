// DDAF per scan with a full 1 s buffer (20 clouds, ~1,900 detections), the
// standard closest converter on the same stream, and, for scale, a naive
// closest-per-sector loop with hypot and atan2 over the same 1,900 points.
// The stream is uniformly random (the worst case for caches and branches);
// the *Room cases run the same converters on detections of a room's walls
// plus clutter (ddaf_streams.h).
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <random>

#include "radar_slam/ddaf/scan_converter.h"
#include "ddaf_streams.h"

using namespace radar_slam;

namespace {

using bench::Stream;

Stream& stream(const std::string& scene = "random") {
  static Stream random("random"), room("room");
  return scene == "room" ? room : random;
}

void runConverter(benchmark::State& state, const char* which, const char* scene = "random") {
  auto& s = stream(scene);
  ConverterOptions o;
  ConverterOptions::table().set(o, "converter", which);
  ScanConverter conv(o);
  ScanOutput out;
  size_t k = 0;
  for (; k < 20; ++k) conv.addCloud(s.clouds[k], s.odom, out);  // fill the buffer
  size_t buffered = 0;
  for (auto _ : state) {
    if (k == s.clouds.size()) {
      state.PauseTiming();
      conv.clear();
      for (k = 0; k < 20; ++k) conv.addCloud(s.clouds[k], s.odom, out);
      state.ResumeTiming();
    }
    const auto st = conv.addCloud(s.clouds[k++], s.odom, out);
    if (st != ScanConverter::Status::kScan) state.SkipWithError("no scan");
    benchmark::DoNotOptimize(out.scan.ranges.data());
  }
  for (size_t i = 0; i < 20; ++i) buffered += s.clouds[i].points.size();
  state.counters["buffered_detections"] = static_cast<double>(o.ddaf() ? buffered : s.clouds[0].points.size());
}

void BM_DdafScanFullBuffer(benchmark::State& state) { runConverter(state, "ddaf"); }
BENCHMARK(BM_DdafScanFullBuffer)->Unit(benchmark::kMicrosecond)->ComputeStatistics("median", [](const std::vector<double>& v) {
  std::vector<double> c = v;
  std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
  return c[c.size() / 2];
})->Repetitions(9)->ReportAggregatesOnly(true);

void BM_ClosestScanLatestCloud(benchmark::State& state) { runConverter(state, "closest"); }
BENCHMARK(BM_ClosestScanLatestCloud)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_DdafScanFullBufferRoom(benchmark::State& state) { runConverter(state, "ddaf", "room"); }
BENCHMARK(BM_DdafScanFullBufferRoom)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_ClosestScanLatestCloudRoom(benchmark::State& state) { runConverter(state, "closest", "room"); }
BENCHMARK(BM_ClosestScanLatestCloudRoom)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

// The reference: closest per sector with hypot and atan2 over the same ~1,900 points, no timing stage.
void BM_NaiveClosestAtan2_1900(benchmark::State& state) {
  auto& s = stream();
  std::vector<float> xs, ys;
  for (size_t i = 0; i < 20; ++i)
    for (const auto& p : s.clouds[i].points) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
  std::vector<float> ranges(180);
  for (auto _ : state) {
    std::fill(ranges.begin(), ranges.end(), std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < xs.size(); ++i) {
      const double r = std::hypot(xs[i], ys[i]);
      const double a = std::atan2(ys[i], xs[i]);
      const int sec = std::min(179, static_cast<int>((a + kPi) / deg2rad(2.0)));
      if (r < 12.0 && r < ranges[static_cast<size_t>(sec)]) ranges[static_cast<size_t>(sec)] = static_cast<float>(r);
    }
    benchmark::DoNotOptimize(ranges.data());
  }
  state.counters["points"] = static_cast<double>(xs.size());
}
BENCHMARK(BM_NaiveClosestAtan2_1900)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
