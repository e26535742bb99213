// A parser for the subset of the DBC format that radar DBCs use: BO_, SG_
// (Intel and Motorola, signed and unsigned, factor/offset, min/max, unit,
// multiplexor M / mN), VAL_ and SIG_VALTYPE_ (IEEE float signals). Other
// sections (NS_, BS_, BU_, CM_, BA_DEF_, BA_, VAL_TABLE_ ...) are skipped.
// Errors carry the file name and the line number.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace radar_slam {
namespace can {

enum class ByteOrder { kIntel, kMotorola };  // DBC @1 and @0

struct Signal {
  std::string name;
  unsigned start_bit = 0;  // DBC numbering (Motorola: the MSB's position)
  unsigned length = 0;     // bits, 1..64
  ByteOrder order = ByteOrder::kIntel;
  bool is_signed = false;
  bool is_float = false;   // SIG_VALTYPE_ 1 (32 bit) or 2 (64 bit)
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  bool is_multiplexor = false;  // "M"
  int multiplexed_by = -1;      // "mN": only present when the multiplexor equals N
  std::map<int64_t, std::string> values;  // VAL_ descriptions of raw values

  // A DBC with min == max == 0 declares no range.
  bool hasRange() const { return !(minimum == 0.0 && maximum == 0.0); }
};

struct Message {
  uint32_t id = 0;  // without the extended flag
  bool extended = false;
  std::string name;
  unsigned length = 0;  // DLC in bytes
  std::string sender;
  std::vector<Signal> signals;

  const Signal* signal(const std::string& name) const;
  int signalIndex(const std::string& name) const;
  const Signal* multiplexor() const;
};

struct Database {
  std::string source;  // file name, for messages
  std::vector<Message> messages;

  const Message* message(const std::string& name) const;
  const Message* messageById(uint32_t id, bool extended) const;
};

class DbcError : public std::runtime_error {
 public:
  DbcError(const std::string& file, size_t line, const std::string& what);
  const std::string& file() const { return file_; }
  size_t line() const { return line_; }

 private:
  std::string file_;
  size_t line_;
};

// Throws DbcError naming `source_name` and the line.
Database parseDbc(const std::string& text, const std::string& source_name = "<dbc>");
Database loadDbc(const std::string& path);

}  // namespace can
}  // namespace radar_slam
