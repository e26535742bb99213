#include "radar_slam/can/codec.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace radar_slam {
namespace can {

namespace {

inline uint64_t loadLe(const uint8_t* d) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | d[i];
  return v;
}

inline uint64_t loadBe(const uint8_t* d) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[i];
  return v;
}

inline bool bitAt(const uint8_t* d, unsigned pos) { return (d[pos / 8] >> (pos % 8)) & 1u; }

inline void setBit(uint8_t* d, unsigned pos, bool v) {
  const uint8_t m = static_cast<uint8_t>(1u << (pos % 8));
  if (v) {
    d[pos / 8] |= m;
  } else {
    d[pos / 8] &= static_cast<uint8_t>(~m);
  }
}

// Motorola numbering: from the MSB at `pos`, the next bit is pos-1 within the
// byte, or bit 7 of the next byte after bit 0.
inline unsigned nextMotorola(unsigned pos) { return (pos % 8 == 0) ? pos + 15 : pos - 1; }

}  // namespace

SignalCodec::SignalCodec(const Signal& s)
    : name_(s.name),
      order_(s.order),
      start_(s.start_bit),
      length_(s.length),
      signed_(s.is_signed),
      float_(s.is_float),
      factor_(s.factor),
      offset_(s.offset),
      min_(s.minimum),
      max_(s.maximum),
      has_range_(s.hasRange()) {
  // parseDbc() refuses these; a Signal built by hand must not reach the bit
  // loops with them either (they index up to start + length bits).
  if (length_ == 0 || length_ > 64 || start_ >= 64 * 8)
    throw std::invalid_argument("signal '" + s.name + "': start bit " + std::to_string(start_) + ", length " +
                                std::to_string(length_) + " outside a 64-byte payload");
  if (float_ && length_ != 32 && length_ != 64)
    throw std::invalid_argument("signal '" + s.name + "': a float signal must be 32 or 64 bits long");
  mask_ = length_ >= 64 ? ~0ull : ((1ull << length_) - 1ull);
  if (order_ == ByteOrder::kIntel) {
    shift_ = start_;
    need_bytes_ = (start_ + length_ + 7) / 8;
  } else {
    // Position of the MSB counted from the LSB of the big-endian 64-bit word.
    const int msb = static_cast<int>((7 - start_ / 8) * 8 + start_ % 8);
    const int lsb = msb - static_cast<int>(length_) + 1;
    shift_ = lsb >= 0 ? static_cast<unsigned>(lsb) : 0u;
    unsigned pos = start_;
    for (unsigned i = 0; i + 1 < length_; ++i) pos = nextMotorola(pos);
    need_bytes_ = pos / 8 + 1;
    if (start_ / 8 + 1 > need_bytes_) need_bytes_ = start_ / 8 + 1;
  }
}

uint64_t SignalCodec::extractBits(const uint8_t* data, unsigned len) const {
  if (len <= 8 && need_bytes_ <= 8) {
    uint8_t buf[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::memcpy(buf, data, len);
    if (order_ == ByteOrder::kIntel) return (loadLe(buf) >> shift_) & mask_;
    return (loadBe(buf) >> shift_) & mask_;
  }
  uint64_t raw = 0;
  if (order_ == ByteOrder::kIntel) {
    for (unsigned i = 0; i < length_; ++i) {
      const unsigned pos = start_ + i;
      if (pos / 8 < len && bitAt(data, pos)) raw |= 1ull << i;
    }
  } else {
    unsigned pos = start_;
    for (unsigned i = 0; i < length_; ++i) {
      raw = (raw << 1) | ((pos / 8 < len && bitAt(data, pos)) ? 1u : 0u);
      pos = nextMotorola(pos);
    }
  }
  return raw;
}

uint64_t SignalCodec::rawUnsigned(const uint8_t* data, unsigned len) const { return extractBits(data, len); }

int64_t SignalCodec::rawSigned(const uint8_t* data, unsigned len) const {
  uint64_t raw = extractBits(data, len);
  if (signed_ && length_ < 64 && (raw >> (length_ - 1)) & 1u) raw |= ~mask_;
  return static_cast<int64_t>(raw);
}

double SignalCodec::toPhysical(uint64_t raw) const {
  if (float_) {
    if (length_ == 32) {
      const uint32_t r32 = static_cast<uint32_t>(raw);
      float f;
      std::memcpy(&f, &r32, sizeof(f));
      return static_cast<double>(f) * factor_ + offset_;
    }
    double d;
    std::memcpy(&d, &raw, sizeof(d));
    return d * factor_ + offset_;
  }
  if (signed_) {
    if (length_ < 64 && (raw >> (length_ - 1)) & 1u) raw |= ~mask_;
    return static_cast<double>(static_cast<int64_t>(raw)) * factor_ + offset_;
  }
  return static_cast<double>(raw) * factor_ + offset_;
}

double SignalCodec::decode(const uint8_t* data, unsigned len) const {
  return toPhysical(extractBits(data, len));
}

bool SignalCodec::inRange(double value) const {
  if (!has_range_) return true;
  const double tol = 1e-9 * std::max(1.0, std::max(std::fabs(min_), std::fabs(max_))) + std::fabs(factor_) * 1e-6;
  return value >= min_ - tol && value <= max_ + tol;
}

bool SignalCodec::encodeRaw(uint64_t raw, uint8_t* data, unsigned len) const {
  if (need_bytes_ > len) return false;
  raw &= mask_;
  if (order_ == ByteOrder::kIntel) {
    for (unsigned i = 0; i < length_; ++i) setBit(data, start_ + i, (raw >> i) & 1u);
  } else {
    unsigned pos = start_;
    for (unsigned i = 0; i < length_; ++i) {
      setBit(data, pos, (raw >> (length_ - 1 - i)) & 1u);
      pos = nextMotorola(pos);
    }
  }
  return true;
}

bool SignalCodec::encode(double value, uint8_t* data, unsigned len) const {
  if (!std::isfinite(value)) return false;
  uint64_t raw = 0;
  if (float_) {
    const double scaled = (value - offset_) / factor_;
    if (length_ == 32) {
      const float f = static_cast<float>(scaled);
      uint32_t r32;
      std::memcpy(&r32, &f, sizeof(f));
      raw = r32;
    } else {
      std::memcpy(&raw, &scaled, sizeof(raw));
    }
    return encodeRaw(raw, data, len);
  }
  const double scaled = std::round((value - offset_) / factor_);
  if (signed_) {
    const double lo = length_ >= 64 ? -9.2e18 : -std::ldexp(1.0, static_cast<int>(length_) - 1);
    const double hi = length_ >= 64 ? 9.2e18 : std::ldexp(1.0, static_cast<int>(length_) - 1) - 1.0;
    if (scaled < lo || scaled > hi) return false;
    raw = static_cast<uint64_t>(static_cast<int64_t>(scaled));
  } else {
    const double hi = length_ >= 64 ? 1.8e19 : std::ldexp(1.0, static_cast<int>(length_)) - 1.0;
    if (scaled < 0.0 || scaled > hi) return false;
    raw = static_cast<uint64_t>(scaled);
  }
  return encodeRaw(raw, data, len);
}

std::vector<DecodedSignal> decodeMessage(const Message& m, const Frame& f) {
  std::vector<DecodedSignal> out;
  const Signal* mux = m.multiplexor();
  int64_t mux_value = -1;
  if (mux) mux_value = SignalCodec(*mux).rawSigned(f.data.data(), f.len);
  for (const auto& s : m.signals) {
    if (s.multiplexed_by >= 0 && s.multiplexed_by != mux_value) continue;
    out.push_back({s.name, SignalCodec(s).decode(f)});
  }
  return out;
}

}  // namespace can
}  // namespace radar_slam
