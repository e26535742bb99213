// radar_slam_offline's two stages on two threads: a ScanSink that hands each
// scan to another sink (the SLAM stage) on a thread of its own, so that the
// converter stage (reading the bag, DDAF) works on the next clouds while the
// SLAM stage works on the scans before them. The inner sink gets the same
// calls with the same scans in the same order as without the queue, so its
// results are the same byte for byte; only the wall time changes.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "radar_slam/geometry.h"
#include "radar_slam/offline/run_offline.h"

namespace radar_slam {

class QueuedSink : public ScanSink {
 public:
  // At most `depth` (>= 1) scans wait for the inner sink; the converter stage
  // waits when the queue is full, so it never runs far ahead (and the
  // progress bar shows where the SLAM stage is, within `depth` scans).
  QueuedSink(ScanSink* inner, size_t depth);
  // Stops the thread: the scans still waiting are not given to the inner sink.
  ~QueuedSink() override;

  // Queued. The odometry (offline: a PoseHistory, complete before the first
  // scan) is copied once, at the first scan, for the thread; another kind of
  // PoseLookup is not copied, and its scans go to the inner sink on this thread.
  // An error the inner sink threw is thrown here, at the next call.
  void onScan(const Scan& scan, const PoseLookup& odom) override;
  void setOdometryYawVariance(const std::vector<std::pair<Time, double>>& v) override;
  void setScanInBase(const Pose2D& scan_in_base) override;
  // Waits until the inner sink has taken every scan, then its finish().
  void finish(const std::string& out_dir, std::map<std::string, std::string>& summary) override;

  // Waits until the inner sink has taken every queued scan; throws its error.
  void drain();
  size_t mostWaiting() const { return most_waiting_; }  // the longest the queue was

 private:
  void run();

  ScanSink* inner_;
  size_t depth_;
  std::unique_ptr<PoseHistory> odom_;  // the copy the thread reads
  bool direct_ = false;                // odometry not a PoseHistory: no thread use
  std::mutex mu_;
  std::condition_variable changed_;
  std::deque<Scan> waiting_;
  bool busy_ = false, stop_ = false;
  bool producer_waiting_ = false, consumer_waiting_ = false;  // notified only then
  std::exception_ptr error_;
  size_t most_waiting_ = 0;
  std::thread thread_;
};

}  // namespace radar_slam
