#include "radar_slam/offline/queued_sink.h"

#include <stdexcept>

namespace radar_slam {

QueuedSink::QueuedSink(ScanSink* inner, size_t depth) : inner_(inner), depth_(depth) {
  if (!inner_) throw std::invalid_argument("QueuedSink: no inner sink");
  if (depth_ < 1) throw std::invalid_argument("QueuedSink: depth must be >= 1");
  thread_ = std::thread([this] { run(); });
}

QueuedSink::~QueuedSink() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void QueuedSink::run() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    if (!stop_ && waiting_.empty()) {
      consumer_waiting_ = true;
      changed_.wait(lock, [this] { return stop_ || !waiting_.empty(); });
      consumer_waiting_ = false;
    }
    if (stop_) return;
    Scan scan = std::move(waiting_.front());
    waiting_.pop_front();
    busy_ = true;
    const bool failed = bool(error_);
    // the converter stage waits for room until the queue is half empty
    const bool wake = producer_waiting_ && waiting_.size() <= depth_ / 2;
    lock.unlock();
    if (wake) changed_.notify_all();
    std::exception_ptr err;
    if (!failed) {  // after an error the rest are dropped: the error ends the run
      try {
        inner_->onScan(scan, *odom_);
      } catch (...) {
        err = std::current_exception();
      }
    }
    lock.lock();
    busy_ = false;
    if (err && !error_) error_ = err;
    if (waiting_.empty() || error_) changed_.notify_all();  // drain(), or a converter stage to stop
  }
}

void QueuedSink::drain() {
  std::unique_lock<std::mutex> lock(mu_);
  changed_.wait(lock, [this] { return waiting_.empty() && !busy_; });
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void QueuedSink::onScan(const Scan& scan, const PoseLookup& odom) {
  if (!odom_ && !direct_) {
    if (const auto* hist = dynamic_cast<const PoseHistory*>(&odom)) odom_ = std::make_unique<PoseHistory>(*hist);
    else direct_ = true;
  }
  if (direct_) {
    drain();
    inner_->onScan(scan, odom);
    return;
  }
  std::unique_lock<std::mutex> lock(mu_);
  if (waiting_.size() >= depth_ && !error_) {
    producer_waiting_ = true;
    changed_.wait(lock, [this] { return waiting_.size() <= depth_ / 2 || error_; });
    producer_waiting_ = false;
  }
  if (error_) {
    lock.unlock();
    drain();  // throws it
  }
  waiting_.push_back(scan);
  most_waiting_ = std::max(most_waiting_, waiting_.size());
  const bool wake = consumer_waiting_;
  lock.unlock();
  if (wake) changed_.notify_all();
}

void QueuedSink::setOdometryYawVariance(const std::vector<std::pair<Time, double>>& v) {
  drain();
  inner_->setOdometryYawVariance(v);
}

void QueuedSink::setScanInBase(const Pose2D& scan_in_base) {
  drain();
  inner_->setScanInBase(scan_in_base);
}

void QueuedSink::finish(const std::string& out_dir, std::map<std::string, std::string>& summary) {
  drain();
  inner_->finish(out_dir, summary);
}

}  // namespace radar_slam
