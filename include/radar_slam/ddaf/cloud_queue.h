// Clouds waiting for odometry before the converter: the ddaf node's
// wait-for-tf and drop policy, free of ROS. A cloud whose newest detection
// odometry does not reach yet waits, and is retried, until it is more than
// `tolerance` seconds old at `now`; then it is dropped and counted. A cloud
// odometry will never cover (older than its first pose) is dropped at once.
// A cloud older than the last one received (a looping replay) clears the
// queue and is counted once, on arrival, whether or not a cloud was waiting
// (the converter restarts its own buffer when it takes that cloud).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>

#include "radar_slam/ddaf/scan_converter.h"

namespace radar_slam {

struct CloudQueueStats {
  uint64_t waits = 0;                // a cloud left waiting for odometry (one per process() that stops at it)
  uint64_t dropped_waiting = 0;      // waited longer than the tolerance
  uint64_t dropped_no_odometry = 0;  // odometry will never cover it
  uint64_t time_resets = 0;          // time went backwards: one per jump back in the input
  uint64_t scans = 0;
};

class CloudQueue {
 public:
  enum class Event {
    kScan,               // `out` holds a new scan
    kDroppedWaiting,     // the front cloud waited longer than the tolerance
    kDroppedNoOdometry,  // odometry will never cover the front cloud
  };
  using Handler = std::function<void(Event, const ScanOutput& out)>;

  explicit CloudQueue(double tolerance) : tolerance_(tolerance) {}

  // Queues a cloud; one older than the last received clears the queue first
  // (counted). Returns false when it went back in time.
  bool push(Cloud c);
  // Feeds the queued clouds to `converter` in order while odometry allows,
  // calling `on` for each event; stops at a cloud that may still wait (its
  // age at `now` within the tolerance).
  void process(ScanConverter& converter, const PoseLookup& odom, Time now, const Handler& on);
  void clear() { pending_.clear(); }
  size_t size() const { return pending_.size(); }
  double tolerance() const { return tolerance_; }
  const CloudQueueStats& stats() const { return stats_; }

 private:
  double tolerance_;
  std::deque<Cloud> pending_;
  Time last_stamp_ = -1.0;  // the newest cloud received
  ScanOutput out_;
  CloudQueueStats stats_;
};

}  // namespace radar_slam
