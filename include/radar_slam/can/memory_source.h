// A FrameSource over frames held in memory, for tests of what runs on a
// source (the aggregator node's loop): the frames in order, then the end of
// input, or, as a live bus that has gone quiet, timeouts. An entry may be a
// bad input (a rejected line, with its reason) instead of a frame. Rewinds.
#pragma once

#include <string>
#include <vector>

#include "radar_slam/can/source.h"

namespace radar_slam {
namespace can {

class MemorySource : public FrameSource {
 public:
  struct Entry {
    Received frame;
    std::string bad;  // not empty: a bad input with this reason instead of a frame
  };
  // `live`: after the last entry every read times out (a quiet bus), and the
  // stamps count as wall time; otherwise the end of input (a log).
  explicit MemorySource(std::vector<Entry> entries, bool live = false) : entries_(std::move(entries)), live_(live) {}

  Result read(Received& out, double) override {
    if (next_ >= entries_.size()) return live_ ? Result::kTimeout : Result::kEnd;
    const Entry& e = entries_[next_++];
    if (!e.bad.empty()) {
      error_ = where(e.frame) + ": " + e.bad;
      return Result::kBadInput;
    }
    out = e.frame;
    ++frames_;
    return Result::kFrame;
  }
  const std::string& lastError() const override { return error_; }
  std::string describe() const override { return "memory (" + std::to_string(entries_.size()) + " entries)"; }
  std::map<std::string, uint64_t> counters() const override { return {{"frames", frames_}, {"rewinds", rewinds_}}; }
  std::string where(const Received&) const override { return "memory:" + std::to_string(next_); }
  bool rewind() override {
    if (live_) return false;
    next_ = 0;
    ++rewinds_;
    return true;
  }
  bool liveStamps() const override { return live_; }

 private:
  std::vector<Entry> entries_;
  bool live_;
  size_t next_ = 0;
  uint64_t frames_ = 0, rewinds_ = 0;
  std::string error_;
};

}  // namespace can
}  // namespace radar_slam
