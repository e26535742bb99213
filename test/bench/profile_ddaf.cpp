// Instruction-count driver for the converters: fills the buffer, then makes
// `scans` scans in one function, so that callgrind counts exactly the
// per-scan work (addCloud: insert + makeScan):
//   valgrind --tool=callgrind --toggle-collect='*runScans*'
//            profile_ddaf [random|room] [ddaf|closest] [scans]
// Instructions per scan = the collected total / scans. Converter `naive`
// runs instead, for scale, the benchmark's closest-per-sector loop with hypot
// and atan2 over the same ~1,900 buffered points, `scans` times.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>
#include <cstdlib>
#include <string>

#include "ddaf_streams.h"
#include "radar_slam/ddaf/scan_converter.h"

using namespace radar_slam;

__attribute__((noinline)) size_t runScans(ScanConverter& conv, const bench::Stream& s, size_t first, size_t scans,
                                          ScanOutput& out) {
  size_t beams = 0;
  for (size_t k = first; k < first + scans; ++k) {
    if (conv.addCloud(s.clouds[k], s.odom, out) != ScanConverter::Status::kScan) std::abort();
    beams += out.points.size();
  }
  return beams;
}

// The reference loop of bench_ddaf (BM_NaiveClosestAtan2_1900).
__attribute__((noinline)) float runNaive(const std::vector<float>& xs, const std::vector<float>& ys, size_t times) {
  std::vector<float> ranges(180);
  float acc = 0.0f;
  for (size_t k = 0; k < times; ++k) {
    std::fill(ranges.begin(), ranges.end(), std::numeric_limits<float>::infinity());
    for (size_t i = 0; i < xs.size(); ++i) {
      const double r = std::hypot(xs[i], ys[i]);
      const double a = std::atan2(ys[i], xs[i]);
      const int sec = std::min(179, static_cast<int>((a + kPi) / deg2rad(2.0)));
      if (r < 12.0 && r < ranges[static_cast<size_t>(sec)]) ranges[static_cast<size_t>(sec)] = static_cast<float>(r);
    }
    acc += ranges[k % 180];
  }
  return acc;
}

int main(int argc, char** argv) {
  const std::string scene = argc > 1 ? argv[1] : "random";
  ConverterOptions o;
  const std::string which = argc > 2 ? argv[2] : "ddaf";  // ddaf, closest or naive (this tool's reference loop)
  const size_t scans = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 200;
  const bench::Stream s(scene);
  if (scans + 20 > s.clouds.size()) return 2;
  if (which == "naive") {
    std::vector<float> xs, ys;
    for (size_t i = 0; i < 20; ++i)
      for (const auto& p : s.clouds[i].points) {
        xs.push_back(p.x);
        ys.push_back(p.y);
      }
    const float acc = runNaive(xs, ys, scans);
    std::printf("naive: %zu times over %zu points (%g)\n", scans, xs.size(), static_cast<double>(acc));
    return 0;
  }
  ConverterOptions::table().set(o, "converter", which);
  ScanConverter conv(o);
  ScanOutput out;
  for (size_t k = 0; k < 20; ++k) conv.addCloud(s.clouds[k], s.odom, out);
  const size_t beams = runScans(conv, s, 20, scans, out);
  std::printf("%s %s: %zu scans, %.1f finite beams per scan, %zu clouds buffered\n", scene.c_str(),
              o.converterName().c_str(), scans, static_cast<double>(beams) / scans, conv.bufferFill());
  return 0;
}
