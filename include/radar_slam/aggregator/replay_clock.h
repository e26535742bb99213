// The stamps a replayed candump log is published with (ROS-free: the
// can_aggregator node applies it, test/core/test_robustness.cpp tests it).
//
// A stamp is the log time plus an offset. With `restamp` the first frame is
// mapped to the wall time `now` it is read at; without, the offset starts at
// 0. When the log starts again (loop := true), the offset moves on so that
// the first frame of the new pass is stamped `wrap_gap` seconds after the
// newest stamp of the pass before: stamps keep increasing at every wrap,
// whatever the replay rate. (Re-basing on wall time at each wrap, as the
// node once did, sent stamps ~2.8 s back at every wrap with replay_rate 2,
// because log time runs faster than wall time: the EKF and DDAF reset.)
#pragma once

#include <cstddef>
#include <limits>

namespace radar_slam {

class ReplayClock {
 public:
  explicit ReplayClock(bool restamp, double wrap_gap = 0.1) : restamp_(restamp), gap_(wrap_gap) {}

  // The stamp of a frame read at log time `log_t` (s) and wall time `now`.
  double stamp(double log_t, double now) {
    if (!started_) {
      started_ = true;
      offset_ = restamp_ ? now - log_t : 0.0;
    } else if (wrapped_) {
      offset_ = newest_ + gap_ - log_t;
    }
    wrapped_ = false;
    const double s = log_t + offset_;
    if (s > newest_) newest_ = s;
    return s;
  }
  // The log starts again from its beginning.
  void wrap() {
    wrapped_ = started_;
    ++wraps_;
  }
  // True until the first frame (of the first pass, or after a wrap) is stamped.
  bool awaitingFirstFrame() const { return !started_ || wrapped_; }
  double offset() const { return offset_; }
  size_t wraps() const { return wraps_; }

 private:
  bool restamp_;
  double gap_;
  bool started_ = false, wrapped_ = false;
  double offset_ = 0.0;
  double newest_ = -std::numeric_limits<double>::infinity();
  size_t wraps_ = 0;
};

}  // namespace radar_slam
