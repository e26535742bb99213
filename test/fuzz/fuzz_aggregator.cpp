// libFuzzer target: frame decoding through cycle assembly. The input is a
// sequence of 12-byte records, each one frame: id selector, length/kind,
// time step (signed, so time may jump back), interface, 8 payload bytes.
// The shipped configuration and protocol decode them (loaded once, in
// LLVMFuzzerInitialize; each input gets a fresh Aggregator). Checked:
// - the books: after finish(), frames == used + the frames rejected by
//   reason, and every frame pushed is counted;
// - every cloud point finite with t >= 0 and a configured unit index;
// - with the reject hook on (inputs whose length leaves 6..11 bytes after the
//   last record; the hook's detail strings are built only then), the hook
//   sees exactly the counted rejections, and every error's detail is one
//   non-empty line.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/config.h"

#ifndef CONFIG_DIR
#define CONFIG_DIR "config"
#endif

namespace {
struct Setup {
  radar_slam::VehicleConfig config = radar_slam::loadVehicleConfig(CONFIG_DIR "/tuktuk.yaml");
  radar_slam::can::RadarProtocol protocol =
      radar_slam::can::RadarProtocol::load(config.dbc_file, config.mapping_file);
};
Setup* setup = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setup = new Setup();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radar_slam;
  const Setup& s = *setup;
  Aggregator agg(s.config, s.protocol, s.config.aggregation);
  std::array<uint64_t, kRejectCount> hooked{};
  if (size % 12 >= 6) {
    agg.setRejectHook([&hooked](Reject why, const can::Received&, const std::string& detail) {
      ++hooked[static_cast<size_t>(why)];
      if (isError(why) && (detail.empty() || detail.find('\n') != std::string::npos)) std::abort();
    });
  }
  Aggregator::Output out;
  can::Received r;
  int64_t t = 1700000000000000LL;
  size_t pushed = 0;
  auto check = [&]() {
    for (const auto& c : out.clouds)
      for (const auto& p : c.points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.t) || p.t < 0.0f) std::abort();
        if (!s.config.unitByIndex(p.unit)) std::abort();
      }
    out.clear();
  };
  for (size_t k = 0; k + 12 <= size; k += 12) {
    const uint8_t* q = data + k;
    static const uint32_t base[] = {0x600, 0x701, 0x702, 0x201, 0x300, 0x301, 0x700, 0x200};
    const uint32_t sensor = (q[0] >> 3) & 0x7;
    uint32_t id = base[q[0] & 0x7] + 0x10 * sensor;
    if ((q[0] & 0xC0) == 0xC0) id = (static_cast<uint32_t>(q[1]) << 3 | q[0]) & 0x7FF;  // any id now and then
    r.frame = can::Frame();
    r.frame.id = id;
    r.frame.len = q[1] & 0x0F;
    if (r.frame.len > 8) r.frame.len = 8;
    r.frame.rtr = (q[1] & 0x30) == 0x10;
    r.frame.fd = (q[1] & 0x30) == 0x20;
    r.frame.extended = (q[1] & 0xC0) == 0xC0;
    const int16_t dt = static_cast<int16_t>(q[2] | (q[3] << 8));
    t += static_cast<int64_t>(dt) * 20;  // up to +-0.65 s a step
    r.stamp_us = t;
    r.iface = (q[1] & 0x40) && !(q[1] & 0x80) ? "can1" : "can0";
    std::memcpy(r.frame.data.data(), q + 4, 8);
    agg.push(r, out);
    ++pushed;
    check();
    if ((q[0] & 0xF8) == 0xF8) {
      agg.flush(static_cast<double>(t) * 1e-6 + 0.1, out);
      check();
    }
  }
  agg.finish(out);
  check();
  const AggregatorStats& st = agg.stats();
  if (st.frames != pushed) std::abort();
  uint64_t accounted = st.used;
  for (size_t k = 0; k < kRejectCount; ++k)
    if (isFrameReject(static_cast<Reject>(k))) accounted += st.rejected[k];
  if (accounted != st.frames) std::abort();  // the books balance
  if (size % 12 >= 6 && hooked != st.rejected) std::abort();
  return 0;
}
