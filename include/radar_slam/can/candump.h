// can-utils' `candump -l` log format: one frame a line,
//   (1700000000.000120) can0 711#054FB1F57EA02199
// with `##F` for CAN FD (F = flags nibble), `R` for RTR and 8-digit ids for
// extended frames. Reading and writing round-trip byte-exactly.
#pragma once

#include <istream>
#include <ostream>
#include <string>

#include "radar_slam/can/frame.h"

namespace radar_slam {
namespace can {

// Parses the frame part (`123#DEADBEEF`, `12345678##1AA`, `123#R`). Returns
// false and sets `error` (a short reason) when the text is not a frame.
bool parseFrame(const std::string& text, Frame& out, std::string* error = nullptr);

// Formats the frame part exactly as candump -l does.
std::string formatFrame(const Frame& f);

// Parses one whole log line. Returns false with a reason on failure.
bool parseLogLine(const std::string& line, Received& out, std::string* error = nullptr);

// Formats one whole log line without the newline.
std::string formatLogLine(const Received& r);

// Reads a log stream line by line. Blank lines are skipped; a line that does
// not parse is reported through `error`/`line_number` and reading goes on.
class CandumpReader {
 public:
  explicit CandumpReader(std::istream& in) : in_(in) {}

  enum class Status { kFrame, kBadLine, kEnd };
  // kFrame: `out` holds the next frame. kBadLine: `error()` says why.
  Status next(Received& out);

  size_t lineNumber() const { return line_number_; }
  const std::string& error() const { return error_; }
  const std::string& lastLine() const { return line_; }

 private:
  std::istream& in_;
  std::string line_;
  std::string error_;
  size_t line_number_ = 0;
};

class CandumpWriter {
 public:
  explicit CandumpWriter(std::ostream& out) : out_(out) {}
  void write(const Received& r);

 private:
  std::ostream& out_;
};

}  // namespace can
}  // namespace radar_slam
