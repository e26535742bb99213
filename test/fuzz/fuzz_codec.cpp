// libFuzzer target: arbitrary payloads of any length for every message of the
// shipped ARS408 DBC; a decoded integer signal must encode back to the same
// raw bits.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"

#ifndef CONFIG_DIR
#define CONFIG_DIR "config"
#endif

namespace {
const radar_slam::can::Database& db() {
  static const radar_slam::can::Database d = radar_slam::can::loadDbc(CONFIG_DIR "/ars408.dbc");
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam::can;
  if (size < 2) return 0;
  const auto& d = db();
  const Message& m = d.messages[data[0] % d.messages.size()];
  Frame f;
  f.id = m.id;
  f.len = static_cast<uint8_t>(std::min<size_t>(data[1] % 65, 64));
  const size_t n = std::min<size_t>(size - 2, f.len);
  std::memcpy(f.data.data(), data + 2, n);
  for (const auto& s : m.signals) {
    SignalCodec c(s);
    const uint64_t raw = c.rawUnsigned(f.data.data(), f.len);
    if (s.is_float || f.len < m.length) continue;
    uint8_t buf[64] = {0};
    if (!c.encodeRaw(raw, buf, f.len)) std::abort();
    if (c.rawUnsigned(buf, f.len) != raw) std::abort();
  }
  (void)decodeMessage(m, f);
  return 0;
}
