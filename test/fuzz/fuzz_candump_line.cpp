// libFuzzer target: one candump -l line through parseLogLine; what parses
// must format back to a line that parses to the same frame.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "radar_slam/can/candump.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam::can;
  const std::string line(reinterpret_cast<const char*>(data), size);
  Received r;
  std::string err;
  if (!parseLogLine(line, r, &err)) {
    if (err.empty()) std::abort();  // a refusal always says why
    return 0;
  }
  if (r.stamp_us < 0) std::abort();
  Received back;
  const std::string again = formatLogLine(r);
  if (!parseLogLine(again, back, &err)) std::abort();
  if (back.frame != r.frame || back.stamp_us != r.stamp_us || back.iface != r.iface) std::abort();
  // The frame part on its own as well.
  Frame f;
  parseFrame(line, f, &err);
  return 0;
}
