// The can_aggregator node's read loop, free of ROS: frames from a FrameSource
// into the Aggregator, stamped by a ReplayClock (restamped to wall time on
// replay, never for a live bus whose kernel stamps are wall time already).
// When the bus is quiet, the cycles due by the wall time that has passed are
// closed; at the end of a log it starts again (`loop`: the source rewinds,
// assembly restarts, stamps keep increasing) or ends. A source that throws
// (a truncated .gz log) ends the run, counted. The node calls read() without
// its lock (a paced replay sleeps in it) and handle() with it, and publishes
// `out` with the stamps shifted by offset().
#pragma once

#include <cstdint>
#include <string>

#include "radar_slam/aggregator/aggregator.h"
#include "radar_slam/aggregator/replay_clock.h"
#include "radar_slam/can/source.h"

namespace radar_slam {

struct AggregatorRunnerOptions {
  bool restamp = true;  // replay: the first frame is stamped at the wall time it is read
  bool loop = false;    // replay: start again at the end
};

class AggregatorRunner {
 public:
  enum class Step {
    kFrame,     // a frame was pushed
    kBadInput,  // the source rejected a line or frame (counted; lastError())
    kQuiet,     // nothing read: what was due is closed
    kWrapped,   // end of the log: finished, and started again
    kEnded,     // end of the input (or the source failed: failed())
  };

  AggregatorRunner(Aggregator& aggregator, can::FrameSource& source, const AggregatorRunnerOptions& o);

  // Reads the next frame, waiting up to `timeout_s`. Touches no aggregator state.
  can::FrameSource::Result read(double timeout_s);
  // Acts on what read() returned at wall time `wall_now` (s; the quiet bus is
  // timed by it); a restamped first frame is stamped `stamp_now` (the node's
  // clock, ros::Time::now()). Closed cycles, clouds and twists go to `out`.
  Step handle(can::FrameSource::Result r, double wall_now, double stamp_now, Aggregator::Output& out);

  // Published stamp = core time + offset().
  double offset() const { return clock_.offset(); }
  // After kFrame: the frame was the first of a pass (the node stamps its static tf with it).
  bool firstOfPass() const { return first_of_pass_; }
  Time lastLogTime() const { return last_log_t_; }
  bool ended() const { return ended_; }
  bool failed() const { return failed_; }
  uint64_t sourceErrors() const { return source_errors_; }
  const std::string& lastError() const { return last_error_; }
  size_t passes() const { return clock_.wraps() + 1; }
  // What of the source is down (a live interface waiting to be reopened), as
  // of the last handle(); empty while all is up. Taken in handle() because the
  // source is only touched on the reading thread: the node's diagnostics read
  // this copy under its lock.
  const std::string& sourceDown() const { return source_down_; }

 private:
  Aggregator& agg_;
  can::FrameSource& source_;
  AggregatorRunnerOptions o_;
  ReplayClock clock_;
  can::Received frame_;
  double last_frame_wall_ = -1.0;
  Time last_log_t_ = 0.0;
  bool first_of_pass_ = false, ended_ = false, failed_ = false;
  uint64_t source_errors_ = 0;
  std::string last_error_;
  std::string source_down_;
};

// The can_aggregator node's /diagnostics summary, ROS-free so tests hold it:
// ERROR while the CAN source is down (naming the interface), WARN before the
// first frame and while frames were rejected or the source failed in the last
// window, else OK. The levels are diagnostic_msgs' OK, WARN, ERROR.
struct AggregatorHealth {
  enum Level : unsigned char { kOk = 0, kWarn = 1, kError = 2 };
  Level level = kOk;
  std::string message;
};
AggregatorHealth aggregatorHealth(bool ended, uint64_t frames, uint64_t window_rejected, uint64_t window_source_errors,
                                  double window_s, const std::string& source_down);

}  // namespace radar_slam
