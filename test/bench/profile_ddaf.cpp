// Instruction-count driver for the converters: fills the buffer, then makes
// `scans` scans in one function, so that callgrind counts exactly the
// per-scan work (addCloud: insert + makeScan):
//   valgrind --tool=callgrind --toggle-collect='*runScans*'
//            profile_ddaf [random|room] [ddaf|closest] [scans]
// Instructions per scan = the collected total / scans.
#include <cstdio>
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

int main(int argc, char** argv) {
  const std::string scene = argc > 1 ? argv[1] : "random";
  ConverterOptions o;
  o.converter = argc > 2 ? argv[2] : "ddaf";
  const size_t scans = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 200;
  const bench::Stream s(scene);
  if (scans + 20 > s.clouds.size()) return 2;
  ScanConverter conv(o);
  ScanOutput out;
  for (size_t k = 0; k < 20; ++k) conv.addCloud(s.clouds[k], s.odom, out);
  const size_t beams = runScans(conv, s, 20, scans, out);
  std::printf("%s %s: %zu scans, %.1f finite beams per scan, %zu clouds buffered\n", scene.c_str(),
              o.converter.c_str(), scans, static_cast<double>(beams) / scans, conv.bufferFill());
  return 0;
}
