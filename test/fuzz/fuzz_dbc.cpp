// libFuzzer target: DBC text through parseDbc; every signal of what parses
// is compiled to a codec and decodes and encodes a payload of the message's
// length (the start bit 4294967295 that once wrapped the fit check).
#include <cstdint>
#include <cstring>
#include <string>

#include "radar_slam/can/codec.h"
#include "radar_slam/can/dbc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam::can;
  Database db;
  try {
    db = parseDbc(std::string(reinterpret_cast<const char*>(data), size), "fuzz.dbc");
  } catch (const DbcError&) {
    return 0;
  }
  for (const auto& m : db.messages) {
    Frame f;
    f.id = m.id;
    f.extended = m.extended;
    f.len = static_cast<uint8_t>(m.length);
    for (unsigned i = 0; i < m.length && i < size; ++i) f.data[i] = data[i];
    for (const auto& s : m.signals) {
      SignalCodec c(s);  // parseDbc only lets through what the codec accepts
      const double v = c.decode(f);
      (void)c.inRange(v);
      uint8_t buf[64] = {0};
      c.encode(v, buf, m.length);
      c.encodeRaw(c.rawUnsigned(f.data.data(), f.len), buf, m.length);
    }
    (void)decodeMessage(m, f);
  }
  return 0;
}
