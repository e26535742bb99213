// libFuzzer target: a whole log through CandumpReader (blank lines, bad
// lines, CR/LF, no final newline); every line is a frame or a counted bad line.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "radar_slam/can/candump.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam::can;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  CandumpReader reader(in);
  Received r;
  size_t frames = 0, bad = 0;
  for (;;) {
    const auto st = reader.next(r);
    if (st == CandumpReader::Status::kEnd) break;
    if (st == CandumpReader::Status::kFrame) ++frames;
    if (st == CandumpReader::Status::kBadLine) {
      ++bad;
      if (reader.error().empty()) std::abort();
    }
  }
  if (frames + bad > reader.lineNumber()) std::abort();
  return 0;
}
