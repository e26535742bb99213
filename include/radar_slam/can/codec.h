// Decoding and encoding of DBC signals. A SignalCodec is compiled once from a
// Signal (shift and mask precomputed for payloads of up to 8 bytes, a bit loop
// for longer CAN FD payloads) so the hot path is a load, a shift and a mask.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "radar_slam/can/dbc.h"
#include "radar_slam/can/frame.h"

namespace radar_slam {
namespace can {

class SignalCodec {
 public:
  SignalCodec() = default;
  explicit SignalCodec(const Signal& s);

  // Raw (unscaled) bits, sign-extended for signed signals.
  int64_t rawSigned(const uint8_t* data, unsigned len) const;
  uint64_t rawUnsigned(const uint8_t* data, unsigned len) const;
  // Physical value: raw * factor + offset (or the IEEE value for floats).
  double decode(const uint8_t* data, unsigned len) const;
  double decode(const Frame& f) const { return decode(f.data.data(), f.len); }

  // Writes `value` into `data` (other bits untouched). Returns false, leaving
  // data as it was, when the value does not fit the signal's raw range.
  bool encode(double value, uint8_t* data, unsigned len) const;
  bool encodeRaw(uint64_t raw, uint8_t* data, unsigned len) const;

  // Is a physical value inside the DBC [min|max] (when the DBC sets one)?
  bool inRange(double value) const;

  const std::string& name() const { return name_; }
  double factor() const { return factor_; }
  double offset() const { return offset_; }
  unsigned length() const { return length_; }
  // Payload bytes the signal reaches: a shorter frame cannot carry it.
  unsigned needBytes() const { return need_bytes_; }

 private:
  uint64_t extractBits(const uint8_t* data, unsigned len) const;
  double toPhysical(uint64_t raw) const;

  std::string name_;
  ByteOrder order_ = ByteOrder::kIntel;
  unsigned start_ = 0;
  unsigned length_ = 0;
  bool signed_ = false;
  bool float_ = false;
  double factor_ = 1.0;
  double offset_ = 0.0;
  double min_ = 0.0;
  double max_ = 0.0;
  bool has_range_ = false;
  uint64_t mask_ = 0;
  unsigned shift_ = 0;      // fast path: shift in the 64-bit word
  unsigned need_bytes_ = 0; // payload bytes the signal reaches
};

// Decodes every signal of one message into a vector, as cantools does.
struct DecodedSignal {
  std::string name;
  double value;
};
std::vector<DecodedSignal> decodeMessage(const Message& m, const Frame& f);

}  // namespace can
}  // namespace radar_slam
