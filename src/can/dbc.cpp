#include "radar_slam/can/dbc.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace radar_slam {
namespace can {

DbcError::DbcError(const std::string& file, size_t line, const std::string& what)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}

const Signal* Message::signal(const std::string& n) const {
  for (const auto& s : signals)
    if (s.name == n) return &s;
  return nullptr;
}

int Message::signalIndex(const std::string& n) const {
  for (size_t i = 0; i < signals.size(); ++i)
    if (signals[i].name == n) return static_cast<int>(i);
  return -1;
}

const Signal* Message::multiplexor() const {
  for (const auto& s : signals)
    if (s.is_multiplexor) return &s;
  return nullptr;
}

const Message* Database::message(const std::string& n) const {
  for (const auto& m : messages)
    if (m.name == n) return &m;
  return nullptr;
}

const Message* Database::messageById(uint32_t id, bool extended) const {
  for (const auto& m : messages)
    if (m.id == id && m.extended == extended) return &m;
  return nullptr;
}

namespace {

constexpr uint32_t kDbcExtendedFlag = 0x80000000u;

// A minimal scanner over one logical statement (which may span lines when a
// quoted string contains newlines).
class Scanner {
 public:
  Scanner(const std::string& text, const std::string& file, size_t line)
      : s_(text), file_(file), line_(line) {}

  void skipSpace() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
  }
  bool atEnd() {
    skipSpace();
    return p_ >= s_.size();
  }
  bool peek(char c) {
    skipSpace();
    return p_ < s_.size() && s_[p_] == c;
  }
  void expect(char c, const char* what) {
    skipSpace();
    if (p_ >= s_.size() || s_[p_] != c) fail(std::string("expected '") + c + "' " + what);
    ++p_;
  }
  std::string word(const char* what) {
    skipSpace();
    const size_t b = p_;
    while (p_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p_])) || s_[p_] == '_')) ++p_;
    if (b == p_) fail(std::string("expected ") + what);
    return s_.substr(b, p_ - b);
  }
  double number(const char* what) {
    skipSpace();
    const char* b = s_.c_str() + p_;
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b) fail(std::string("expected a number for ") + what);
    p_ += static_cast<size_t>(e - b);
    return v;
  }
  uint64_t unsignedNumber(const char* what) {
    skipSpace();
    const char* b = s_.c_str() + p_;
    char* e = nullptr;
    if (*b == '-' || *b == '+') fail(std::string("expected an unsigned integer for ") + what);
    const unsigned long long v = std::strtoull(b, &e, 10);
    if (e == b) fail(std::string("expected an unsigned integer for ") + what);
    p_ += static_cast<size_t>(e - b);
    return v;
  }
  int64_t integer(const char* what) {
    skipSpace();
    const char* b = s_.c_str() + p_;
    char* e = nullptr;
    const long long v = std::strtoll(b, &e, 10);
    if (e == b) fail(std::string("expected an integer for ") + what);
    p_ += static_cast<size_t>(e - b);
    return v;
  }
  std::string quoted(const char* what) {
    skipSpace();
    if (p_ >= s_.size() || s_[p_] != '"') fail(std::string("expected a quoted string for ") + what);
    ++p_;
    std::string out;
    while (p_ < s_.size() && s_[p_] != '"') {
      if (s_[p_] == '\\' && p_ + 1 < s_.size()) ++p_;
      out += s_[p_++];
    }
    if (p_ >= s_.size()) fail(std::string("unterminated string for ") + what);
    ++p_;
    return out;
  }
  char nextChar() {
    skipSpace();
    return p_ < s_.size() ? s_[p_++] : '\0';
  }
  [[noreturn]] void fail(const std::string& what) const { throw DbcError(file_, line_, what); }

 private:
  const std::string& s_;
  const std::string& file_;
  size_t line_;
  size_t p_ = 0;
};

bool startsWithKeyword(const std::string& line, const char* kw) {
  size_t i = 0;
  while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
  const size_t n = std::char_traits<char>::length(kw);
  if (line.compare(i, n, kw) != 0) return false;
  const size_t e = i + n;
  return e >= line.size() || std::isspace(static_cast<unsigned char>(line[e])) || line[e] == ':';
}

// The bit positions a signal occupies, in DBC numbering; false if outside the payload.
bool signalFits(const Signal& s, unsigned payload_bits) {
  if (s.start_bit >= payload_bits || s.length > payload_bits) return false;
  if (s.order == ByteOrder::kIntel) return s.length <= payload_bits - s.start_bit;
  unsigned pos = s.start_bit;
  for (unsigned i = 0; i + 1 < s.length; ++i) {
    if (pos % 8 == 0) {
      pos += 15;
    } else {
      --pos;
    }
  }
  return s.start_bit < payload_bits && pos < payload_bits;
}

void parseSignal(Scanner& sc, Message& msg) {
  Signal sig;
  sig.name = sc.word("signal name");
  if (!sc.peek(':')) {
    const std::string mux = sc.word("multiplexer indicator");
    if (mux == "M") {
      sig.is_multiplexor = true;
    } else if (mux.size() > 1 && mux[0] == 'm') {
      std::string digits = mux.substr(1);
      if (!digits.empty() && digits.back() == 'M') sc.fail("extended multiplexing (mNM) is not supported");
      for (char c : digits)
        if (!std::isdigit(static_cast<unsigned char>(c))) sc.fail("bad multiplexer indicator '" + mux + "'");
      if (digits.size() > 9) sc.fail("multiplexer value in '" + mux + "' is too large");
      sig.multiplexed_by = std::atoi(digits.c_str());
    } else {
      sc.fail("bad multiplexer indicator '" + mux + "'");
    }
  }
  sc.expect(':', "after the signal name");
  // Bounded before the narrowing casts: a start bit of 4294967295 once
  // wrapped `start_bit + length` in signalFits() and reached the codec.
  const uint64_t start_bit = sc.unsignedNumber("start bit");
  if (start_bit >= 64 * 8) sc.fail("signal '" + sig.name + "' start bit " + std::to_string(start_bit) + " is beyond 64 bytes");
  sig.start_bit = static_cast<unsigned>(start_bit);
  sc.expect('|', "between start bit and length");
  const uint64_t length = sc.unsignedNumber("length");
  if (length == 0 || length > 64) sc.fail("signal '" + sig.name + "' length must be 1..64");
  sig.length = static_cast<unsigned>(length);
  sc.expect('@', "before the byte order");
  const char order = sc.nextChar();
  if (order == '0') {
    sig.order = ByteOrder::kMotorola;
  } else if (order == '1') {
    sig.order = ByteOrder::kIntel;
  } else {
    sc.fail("byte order must be 0 (Motorola) or 1 (Intel)");
  }
  const char sign = sc.nextChar();
  if (sign == '+') {
    sig.is_signed = false;
  } else if (sign == '-') {
    sig.is_signed = true;
  } else {
    sc.fail("value type must be + or -");
  }
  sc.expect('(', "before factor,offset");
  sig.factor = sc.number("factor");
  sc.expect(',', "between factor and offset");
  sig.offset = sc.number("offset");
  sc.expect(')', "after factor,offset");
  sc.expect('[', "before min|max");
  sig.minimum = sc.number("minimum");
  sc.expect('|', "between minimum and maximum");
  sig.maximum = sc.number("maximum");
  sc.expect(']', "after min|max");
  sig.unit = sc.quoted("unit");
  if (sig.length == 0 || sig.length > 64) sc.fail("signal '" + sig.name + "' length must be 1..64");
  if (!std::isfinite(sig.factor)) sc.fail("signal '" + sig.name + "' has a factor that is not finite");
  if (!std::isfinite(sig.offset)) sc.fail("signal '" + sig.name + "' has an offset that is not finite");
  if (!std::isfinite(sig.minimum) || !std::isfinite(sig.maximum))
    sc.fail("signal '" + sig.name + "' has a minimum or maximum that is not finite");
  if (sig.factor == 0.0) sc.fail("signal '" + sig.name + "' has factor 0");
  if (sig.minimum > sig.maximum) sc.fail("signal '" + sig.name + "' has minimum above maximum");
  if (!signalFits(sig, msg.length * 8))
    sc.fail("signal '" + sig.name + "' does not fit in the " + std::to_string(msg.length) + "-byte message '" +
            msg.name + "'");
  if (msg.signal(sig.name)) sc.fail("duplicate signal '" + sig.name + "' in message '" + msg.name + "'");
  if (sig.is_multiplexor && msg.multiplexor()) sc.fail("second multiplexor in message '" + msg.name + "'");
  msg.signals.push_back(std::move(sig));
}

}  // namespace

Database parseDbc(const std::string& text, const std::string& source_name) {
  Database db;
  db.source = source_name;
  std::istringstream in(text);
  std::string line;
  size_t line_no = 0;
  Message* current = nullptr;
  bool in_ns = false;
  std::vector<size_t> bo_lines;

  while (std::getline(in, line)) {
    ++line_no;
    const size_t first_line = line_no;
    // Join continuation lines while a quoted string is open.
    auto quotes = [](const std::string& s) {
      size_t q = 0;
      for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '\\') {
          ++i;
          continue;
        }
        if (s[i] == '"') ++q;
      }
      return q;
    };
    while (quotes(line) % 2 == 1) {
      std::string more;
      if (!std::getline(in, more)) throw DbcError(source_name, first_line, "unterminated string");
      ++line_no;
      line += '\n';
      line += more;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    bool blank = true;
    for (char c : line)
      if (!std::isspace(static_cast<unsigned char>(c))) blank = false;
    if (blank) {
      in_ns = false;
      continue;
    }
    const bool indented = std::isspace(static_cast<unsigned char>(line[0]));
    if (in_ns && indented) continue;  // NS_ lists keyword names, one per indented line
    in_ns = false;

    Scanner sc(line, source_name, first_line);
    if (startsWithKeyword(line, "NS_")) {
      in_ns = true;
      continue;
    }
    if (startsWithKeyword(line, "BO_")) {
      sc.word("BO_");
      Message m;
      const uint64_t raw_id = sc.unsignedNumber("message id");
      if (raw_id > 0xFFFFFFFFull) sc.fail("message id out of range");
      m.extended = (raw_id & kDbcExtendedFlag) != 0;
      m.id = static_cast<uint32_t>(raw_id) & ~kDbcExtendedFlag;
      if (!m.extended && m.id > 0x7FF) sc.fail("standard message id above 0x7FF (set bit 31 for extended ids)");
      if (m.extended && m.id > 0x1FFFFFFF) sc.fail("extended message id above 0x1FFFFFFF");
      m.name = sc.word("message name");
      sc.expect(':', "after the message name");
      const uint64_t length = sc.unsignedNumber("message length");
      if (length > 64) sc.fail("message length above 64 bytes");
      m.length = static_cast<unsigned>(length);
      if (!sc.atEnd()) m.sender = sc.word("sender");
      if (db.message(m.name)) sc.fail("duplicate message name '" + m.name + "'");
      if (db.messageById(m.id, m.extended)) sc.fail("duplicate message id " + std::to_string(m.id));
      db.messages.push_back(std::move(m));
      bo_lines.push_back(first_line);
      current = &db.messages.back();
      continue;
    }
    if (startsWithKeyword(line, "SG_")) {
      if (!current) sc.fail("SG_ outside a BO_ message");
      sc.word("SG_");
      parseSignal(sc, *current);
      continue;
    }
    current = nullptr;
    if (startsWithKeyword(line, "VAL_")) {
      sc.word("VAL_");
      const uint64_t raw_id = sc.unsignedNumber("message id");
      const uint32_t id = static_cast<uint32_t>(raw_id) & ~kDbcExtendedFlag;
      const bool ext = (raw_id & kDbcExtendedFlag) != 0;
      const std::string sig_name = sc.word("signal name");
      Message* m = nullptr;
      for (auto& mm : db.messages)
        if (mm.id == id && mm.extended == ext) m = &mm;
      if (!m) sc.fail("VAL_ for unknown message id " + std::to_string(raw_id));
      int si = m->signalIndex(sig_name);
      if (si < 0) sc.fail("VAL_ for unknown signal '" + sig_name + "' in message '" + m->name + "'");
      while (!sc.peek(';')) {
        if (sc.atEnd()) sc.fail("VAL_ not terminated by ';'");
        const int64_t v = sc.integer("value");
        m->signals[static_cast<size_t>(si)].values[v] = sc.quoted("value description");
      }
      continue;
    }
    if (startsWithKeyword(line, "SIG_VALTYPE_")) {
      sc.word("SIG_VALTYPE_");
      const uint64_t raw_id = sc.unsignedNumber("message id");
      const uint32_t id = static_cast<uint32_t>(raw_id) & ~kDbcExtendedFlag;
      const bool ext = (raw_id & kDbcExtendedFlag) != 0;
      const std::string sig_name = sc.word("signal name");
      sc.expect(':', "after the signal name");
      const uint64_t t = sc.unsignedNumber("value type");
      Message* m = nullptr;
      for (auto& mm : db.messages)
        if (mm.id == id && mm.extended == ext) m = &mm;
      if (!m) sc.fail("SIG_VALTYPE_ for unknown message id");
      const int si = m->signalIndex(sig_name);
      if (si < 0) sc.fail("SIG_VALTYPE_ for unknown signal '" + sig_name + "'");
      Signal& s = m->signals[static_cast<size_t>(si)];
      if ((t == 1 && s.length != 32) || (t == 2 && s.length != 64) || t > 2)
        sc.fail("SIG_VALTYPE_ does not match the length of '" + sig_name + "'");
      s.is_float = t != 0;
      continue;
    }
    // Everything else (VERSION, BS_, BU_, CM_, BA_DEF_, BA_, VAL_TABLE_, ...) is skipped.
  }

  for (size_t i = 0; i < db.messages.size(); ++i) {
    const Message& m = db.messages[i];
    for (const auto& s : m.signals) {
      if (s.multiplexed_by >= 0 && !m.multiplexor())
        throw DbcError(source_name, bo_lines[i],
                       "signal '" + s.name + "' is multiplexed but message '" + m.name + "' has no multiplexor");
    }
  }
  return db;
}

Database loadDbc(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw DbcError(path, 0, "cannot open DBC file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parseDbc(ss.str(), path);
}

}  // namespace can
}  // namespace radar_slam
