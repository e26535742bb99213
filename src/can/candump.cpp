#include "radar_slam/can/candump.h"

#include <cstdio>
#include <cstring>

namespace radar_slam {
namespace can {

bool Frame::operator==(const Frame& o) const {
  if (id != o.id || extended != o.extended || rtr != o.rtr || error != o.error || fd != o.fd ||
      fd_flags != o.fd_flags || len != o.len || len8_dlc != o.len8_dlc) {
    return false;
  }
  if (rtr) return true;
  return std::memcmp(data.data(), o.data.data(), len) == 0;
}

bool isValidFdLength(unsigned len) {
  if (len <= 8) return true;
  switch (len) {
    case 12: case 16: case 20: case 24: case 32: case 48: case 64: return true;
    default: return false;
  }
}

namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG as it appears in the log id

inline int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

inline bool fail(std::string* error, const char* why) {
  if (error) *error = why;
  return false;
}

}  // namespace

bool parseFrame(const std::string& text, Frame& out, std::string* error) {
  out = Frame();
  const char* s = text.c_str();
  const size_t n = text.size();
  size_t hash = 0;
  while (hash < n && s[hash] != '#') ++hash;
  if (hash == n) return fail(error, "no '#' between id and data");
  if (hash != 3 && hash != 8) return fail(error, "id must have 3 (standard) or 8 (extended) hex digits");
  uint32_t id = 0;
  for (size_t i = 0; i < hash; ++i) {
    const int v = hexValue(s[i]);
    if (v < 0) return fail(error, "non-hex character in id");
    id = (id << 4) | static_cast<uint32_t>(v);
  }
  if (hash == 3) {
    if (id > kSffMask) return fail(error, "standard id above 0x7FF");
    out.id = id;
  } else if (id & kErrFlag) {
    out.error = true;
    out.extended = true;
    out.id = id & ~kErrFlag & kEffMask;
  } else {
    if (id > kEffMask) return fail(error, "extended id above 0x1FFFFFFF");
    out.extended = true;
    out.id = id;
  }
  size_t p = hash + 1;
  size_t max_len = kClassicMaxLen;
  if (p < n && s[p] == '#') {  // CAN FD: '##' then one flags nibble
    if (p + 1 >= n) return fail(error, "CAN FD frame without flags nibble");
    const int flags = hexValue(s[p + 1]);
    if (flags < 0) return fail(error, "non-hex CAN FD flags");
    out.fd = true;
    out.fd_flags = static_cast<uint8_t>(flags);
    max_len = kFdMaxLen;
    p += 2;
  } else if (p < n && (s[p] == 'R' || s[p] == 'r')) {
    out.rtr = true;
    ++p;
    if (p < n) {
      const int dlc = hexValue(s[p]);
      if (dlc < 0 || dlc > 8 || p + 1 != n) return fail(error, "bad RTR length");
      out.len = static_cast<uint8_t>(dlc);
    }
    return true;
  }
  unsigned len = 0;
  while (p < n) {
    if (s[p] == '.') {  // optional byte separator
      ++p;
      continue;
    }
    if (s[p] == '_') break;  // classic len8_dlc suffix
    if (p + 1 >= n) return fail(error, "odd number of data hex digits");
    const int hi = hexValue(s[p]);
    const int lo = hexValue(s[p + 1]);
    if (hi < 0 || lo < 0) return fail(error, "non-hex character in data");
    if (len >= max_len) return fail(error, out.fd ? "more than 64 data bytes" : "more than 8 data bytes");
    out.data[len++] = static_cast<uint8_t>((hi << 4) | lo);
    p += 2;
  }
  if (p < n && s[p] == '_') {
    if (out.fd || len != 8 || p + 2 != n) return fail(error, "bad len8_dlc suffix");
    const int dlc = hexValue(s[p + 1]);
    if (dlc < 9 || dlc > 15) return fail(error, "len8_dlc must be 9..F");
    out.len8_dlc = static_cast<uint8_t>(dlc);
  }
  if (out.fd && !isValidFdLength(len)) return fail(error, "CAN FD length is not a valid FD length");
  out.len = static_cast<uint8_t>(len);
  return true;
}

std::string formatFrame(const Frame& f) {
  char buf[3 + 8 + 2 + 2 * kFdMaxLen + 4];
  size_t o = 0;
  if (f.extended || f.error) {
    const uint32_t id = (f.id & kEffMask) | (f.error ? kErrFlag : 0u);
    for (int sh = 28; sh >= 0; sh -= 4) buf[o++] = kHex[(id >> sh) & 0xF];
  } else {
    const uint32_t id = f.id & kSffMask;
    for (int sh = 8; sh >= 0; sh -= 4) buf[o++] = kHex[(id >> sh) & 0xF];
  }
  buf[o++] = '#';
  if (f.rtr && !f.fd) {
    buf[o++] = 'R';
    if (f.len > 0 && f.len <= 8) buf[o++] = kHex[f.len];
    return std::string(buf, o);
  }
  if (f.fd) {
    buf[o++] = '#';
    buf[o++] = kHex[f.fd_flags & 0xF];
  }
  for (unsigned i = 0; i < f.len; ++i) {
    buf[o++] = kHex[f.data[i] >> 4];
    buf[o++] = kHex[f.data[i] & 0xF];
  }
  if (!f.fd && f.len == 8 && f.len8_dlc > 8) {
    buf[o++] = '_';
    buf[o++] = kHex[f.len8_dlc & 0xF];
  }
  return std::string(buf, o);
}

bool parseLogLine(const std::string& line, Received& out, std::string* error) {
  const char* s = line.c_str();
  size_t n = line.size();
  while (n > 0 && (s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t')) --n;
  if (n == 0 || s[0] != '(') return fail(error, "line does not start with '(timestamp)'");
  size_t p = 1;
  int64_t sec = 0;
  size_t digits = 0;
  while (p < n && s[p] >= '0' && s[p] <= '9') {
    sec = sec * 10 + (s[p] - '0');
    ++p;
    if (++digits > 12) return fail(error, "timestamp seconds too long");
  }
  if (digits == 0 || p >= n || s[p] != '.') return fail(error, "timestamp is not seconds.microseconds");
  ++p;
  int64_t usec = 0;
  digits = 0;
  while (p < n && s[p] >= '0' && s[p] <= '9') {
    // Only six digits are ever accumulated (more is an error below): no overflow.
    if (digits < 6) usec = usec * 10 + (s[p] - '0');
    ++p;
    ++digits;
  }
  if (digits != 6) return fail(error, "timestamp must have 6 fractional digits");
  if (p >= n || s[p] != ')') return fail(error, "timestamp not closed by ')'");
  ++p;
  if (p >= n || s[p] != ' ') return fail(error, "no space after timestamp");
  ++p;
  const size_t if_start = p;
  while (p < n && s[p] != ' ') ++p;
  if (p == if_start || p >= n) return fail(error, "missing interface or frame");
  out.iface.assign(s + if_start, p - if_start);
  ++p;
  size_t frame_end = p;
  while (frame_end < n && s[frame_end] != ' ') ++frame_end;
  // Anything after the frame must be a can-utils direction flag (T/R).
  if (frame_end < n) {
    const std::string rest(s + frame_end + 1, n - frame_end - 1);
    if (rest != "T" && rest != "R") return fail(error, "unexpected text after the frame");
  }
  if (!parseFrame(std::string(s + p, frame_end - p), out.frame, error)) return false;
  out.stamp_us = sec * 1000000 + usec;
  return true;
}

std::string formatLogLine(const Received& r) {
  char ts[40];
  const int64_t sec = r.stamp_us / 1000000;
  const int64_t usec = r.stamp_us % 1000000;
  const int len = std::snprintf(ts, sizeof(ts), "(%010lld.%06lld) ", static_cast<long long>(sec),
                                static_cast<long long>(usec));
  std::string out(ts, static_cast<size_t>(len));
  out += r.iface;
  out += ' ';
  out += formatFrame(r.frame);
  return out;
}

CandumpReader::Status CandumpReader::next(Received& out) {
  while (std::getline(in_, line_)) {
    ++line_number_;
    bool blank = true;
    for (char c : line_) {
      if (c != ' ' && c != '\t' && c != '\r') {
        blank = false;
        break;
      }
    }
    if (blank) continue;
    if (parseLogLine(line_, out, &error_)) return Status::kFrame;
    return Status::kBadLine;
  }
  return Status::kEnd;
}

void CandumpWriter::write(const Received& r) {
  out_ << formatLogLine(r) << '\n';
}

}  // namespace can
}  // namespace radar_slam
