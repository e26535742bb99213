// A CAN 2.0 or CAN FD frame as a plain value type, independent of the kernel
// headers, plus the receive record a source hands on (time and interface).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace radar_slam {
namespace can {

constexpr uint32_t kSffMask = 0x7FFu;       // 11-bit identifier
constexpr uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier
constexpr uint8_t kClassicMaxLen = 8;
constexpr uint8_t kFdMaxLen = 64;
constexpr uint8_t kFdFlagBrs = 0x01;  // bit rate switch
constexpr uint8_t kFdFlagEsi = 0x02;  // error state indicator

struct Frame {
  uint32_t id = 0;         // identifier without flag bits
  bool extended = false;   // 29-bit identifier
  bool rtr = false;        // remote transmission request (classic only)
  bool error = false;      // error frame (id holds the error class bits)
  bool fd = false;         // CAN FD frame
  uint8_t fd_flags = 0;    // kFdFlagBrs | kFdFlagEsi
  uint8_t len = 0;         // payload bytes (for RTR: the requested length)
  uint8_t len8_dlc = 0;    // classic DLC 9..15 when len == 8, else 0
  std::array<uint8_t, kFdMaxLen> data{};

  bool operator==(const Frame& o) const;
  bool operator!=(const Frame& o) const { return !(*this == o); }
};

// Valid CAN FD payload lengths are 0..8, 12, 16, 20, 24, 32, 48, 64.
bool isValidFdLength(unsigned len);

// A frame as received: time in microseconds since the epoch and interface.
struct Received {
  int64_t stamp_us = 0;
  std::string iface;
  Frame frame;
};

inline double toSeconds(int64_t stamp_us) { return static_cast<double>(stamp_us) * 1e-6; }

}  // namespace can
}  // namespace radar_slam
