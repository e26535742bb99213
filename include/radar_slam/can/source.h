// Where CAN frames come from: a live SocketCAN socket or a candump log. Both
// implement FrameSource, so the aggregator runs the same code on the vehicle
// and on a recording (the velodyne InputSocket / InputPCAP pattern).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "radar_slam/can/frame.h"

namespace radar_slam {
namespace can {

class FrameSource {
 public:
  enum class Result { kFrame, kTimeout, kEnd, kBadInput };

  virtual ~FrameSource() = default;
  // Waits up to `timeout_s` for the next frame. kBadInput: a frame or line was
  // rejected; `lastError()` says why, and reading may go on.
  virtual Result read(Received& out, double timeout_s) = 0;
  virtual const std::string& lastError() const = 0;
  virtual std::string describe() const = 0;
  // Counters by name (rejected lines, reconnects, ...), for diagnostics.
  virtual std::map<std::string, uint64_t> counters() const = 0;
  // Where the frame just read came from, for messages: "FILE:LINE" of a log,
  // the interface of a live bus.
  virtual std::string where(const Received& r) const { return r.iface; }
  // Starts again from the first frame (a looping replay); false when the
  // source cannot (a live bus).
  virtual bool rewind() { return false; }
  // What of the source is down now, one line naming it (a live interface
  // waiting to be reopened); empty while everything is up.
  virtual std::string down() const { return std::string(); }
  // True when the frames' stamps are wall time already (kernel timestamps of
  // a live bus), so a replay clock must not shift them.
  virtual bool liveStamps() const { return false; }
};

}  // namespace can
}  // namespace radar_slam
