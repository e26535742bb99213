#include "radar_slam/ddaf/cloud_queue.h"

namespace radar_slam {

bool CloudQueue::push(Cloud c) {
  bool kept = true;
  if (last_stamp_ >= 0.0 && c.stamp < last_stamp_) {
    ++stats_.time_resets;
    pending_.clear();
    kept = false;
  }
  last_stamp_ = c.stamp;
  pending_.push_back(std::move(c));
  return kept;
}

void CloudQueue::process(ScanConverter& converter, const PoseLookup& odom, Time now, const Handler& on) {
  while (!pending_.empty()) {
    const Cloud& c = pending_.front();
    const auto st = converter.addCloud(c, odom, out_);
    if (st == ScanConverter::Status::kNeedOdometry) {
      if (now - c.stamp <= tolerance_) {
        ++stats_.waits;
        return;  // try again when odometry has moved on
      }
      ++stats_.dropped_waiting;
      pending_.pop_front();
      on(Event::kDroppedWaiting, out_);
      continue;
    }
    pending_.pop_front();
    if (st == ScanConverter::Status::kNoOdometry) {
      ++stats_.dropped_no_odometry;
      on(Event::kDroppedNoOdometry, out_);
    } else if (st == ScanConverter::Status::kScan) {
      ++stats_.scans;
      on(Event::kScan, out_);
    }
  }
}

}  // namespace radar_slam
