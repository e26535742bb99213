// A FrameSource over a candump -l log: as fast as possible, or paced in real
// time (scaled by `rate`) from the log's own timestamps. A gzip-compressed log
// (.candump.gz, as the bundled recordings are) is read transparently.
#pragma once

#include <functional>
#include <istream>
#include <memory>

#include "radar_slam/can/candump.h"
#include "radar_slam/can/source.h"
#include "radar_slam/text_input.h"

namespace radar_slam {
namespace can {

struct CandumpSourceOptions {
  std::string path;
  bool realtime = false;  // pace by the log timestamps
  double rate = 1.0;      // replay speed factor when realtime
};

class CandumpSource : public FrameSource {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened.
  explicit CandumpSource(const CandumpSourceOptions& options);

  // Throws std::runtime_error naming the file and the line reached when a
  // gzip-compressed log turns out truncated or corrupt.
  Result read(Received& out, double timeout_s) override;
  const std::string& lastError() const override { return error_; }
  std::string describe() const override { return "candump file " + options_.path; }
  std::map<std::string, uint64_t> counters() const override;
  std::string where(const Received&) const override { return options_.path + ":" + std::to_string(lineNumber()); }
  // Reopens the log at its first line (pacing starts over; counters go on).
  bool rewind() override;

  size_t lineNumber() const { return reader_->lineNumber(); }
  // Fraction of the file read so far (0..1), for progress output.
  double fractionRead() const;
  // For tests: replace the sleep used for pacing.
  void setSleep(std::function<void(double)> sleep) { sleep_ = std::move(sleep); }
  void setClock(std::function<double()> clock) { clock_ = std::move(clock); }

 private:
  CandumpSourceOptions options_;
  std::unique_ptr<TextInput> input_;  // plain or gzip
  std::unique_ptr<CandumpReader> reader_;
  std::string error_;
  uint64_t frames_ = 0;
  uint64_t bad_lines_ = 0;
  bool started_ = false;
  int64_t log_t0_us_ = 0;
  double wall_t0_ = 0.0;
  std::function<void(double)> sleep_;
  std::function<double()> clock_;
};

}  // namespace can
}  // namespace radar_slam
