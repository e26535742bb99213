#include "radar_slam/aggregator/runner.h"

#include <cstdio>
#include <exception>

namespace radar_slam {

AggregatorRunner::AggregatorRunner(Aggregator& aggregator, can::FrameSource& source,
                                   const AggregatorRunnerOptions& o)
    : agg_(aggregator), source_(source), o_(o), clock_(o.restamp && !source.liveStamps()) {}

can::FrameSource::Result AggregatorRunner::read(double timeout_s) {
  try {
    return source_.read(frame_, timeout_s);
  } catch (const std::exception& e) {  // a truncated or corrupt .gz log: file, line and reason
    ++source_errors_;
    last_error_ = e.what();
    failed_ = true;
    return can::FrameSource::Result::kEnd;
  }
}

AggregatorRunner::Step AggregatorRunner::handle(can::FrameSource::Result r, double wall_now, double stamp_now,
                                                Aggregator::Output& out) {
  using R = can::FrameSource::Result;
  source_down_ = source_.down();
  first_of_pass_ = false;
  if (last_frame_wall_ < 0.0) last_frame_wall_ = wall_now;  // the quiet time counts from the start
  switch (r) {
    case R::kFrame:
      last_log_t_ = can::toSeconds(frame_.stamp_us);
      first_of_pass_ = clock_.awaitingFirstFrame();
      clock_.stamp(last_log_t_, stamp_now);
      agg_.push(frame_, out);
      last_frame_wall_ = wall_now;
      return Step::kFrame;
    case R::kBadInput:
      ++source_errors_;
      last_error_ = source_.lastError();
      return Step::kBadInput;
    case R::kEnd:
      agg_.finish(out);
      if (o_.loop && !failed_ && source_.rewind()) {
        agg_.restart();
        clock_.wrap();  // the next pass is stamped on from where this one ended
        return Step::kWrapped;
      }
      ended_ = true;
      return Step::kEnded;
    case R::kTimeout:
      // The bus is quiet: close what is due by the time that has passed.
      if (agg_.lastStamp() >= 0.0) agg_.flush(agg_.lastStamp() + (wall_now - last_frame_wall_), out);
      return Step::kQuiet;
  }
  return Step::kQuiet;
}

AggregatorHealth aggregatorHealth(bool ended, uint64_t frames, uint64_t window_rejected, uint64_t window_source_errors,
                                  double window_s, const std::string& source_down) {
  AggregatorHealth h;
  if (ended) {
    h.message = "replay finished";
  } else if (!source_down.empty()) {
    h.level = AggregatorHealth::kError;
    h.message = source_down;
  } else if (frames == 0) {
    h.level = AggregatorHealth::kWarn;
    h.message = "no CAN frames yet";
  } else if (window_rejected > 0 || window_source_errors > 0) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "%lu frames rejected, %lu source errors in the last %.1f s",
                  static_cast<unsigned long>(window_rejected), static_cast<unsigned long>(window_source_errors),
                  window_s);
    h.level = AggregatorHealth::kWarn;
    h.message = buf;
  } else {
    h.message = "ok";
  }
  return h;
}

}  // namespace radar_slam
