// Live CAN through Linux SocketCAN raw sockets: kernel receive timestamps
// (SO_TIMESTAMP), CAN FD frames on, id filters, several interfaces at once,
// and recovery with exponential back-off when an interface goes down.
//
// The read path works on any file descriptor carrying `struct can_frame` /
// `struct canfd_frame`, so it is tested over a socketpair on kernels without
// AF_CAN; opening a real socket there fails with a clear message.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "radar_slam/can/source.h"

namespace radar_slam {
namespace can {

struct IdFilter {
  uint32_t id = 0;
  uint32_t mask = 0;  // a frame passes when (frame_id & mask) == (id & mask)
  bool passes(uint32_t frame_id) const { return (frame_id & mask) == (id & mask); }
};

struct SocketCanOptions {
  std::vector<std::string> interfaces{"can0"};
  bool fd_frames = true;
  std::vector<IdFilter> filters;     // empty: every frame
  double reconnect_min_s = 0.1;      // first retry after an interface went down
  double reconnect_max_s = 5.0;      // back-off ceiling
  // An interface that cannot be opened at start: an error (false: a tool that
  // sends or listens once) or down and retried like one that went away (true:
  // the live node, whose interfaces or CAN modules may come up after it).
  bool retry_at_start = false;
};

// Kernel frame layout <-> Frame. Returns the number of bytes (16 or 72).
size_t toKernel(const Frame& f, void* buf, size_t buf_size);
// Returns false and a reason if `n` bytes are not a valid kernel frame.
bool fromKernel(const void* buf, size_t n, Frame& out, std::string* error);

class SocketCanSource : public FrameSource {
 public:
  // Opens a descriptor for an interface; returns -1 and sets `error` on failure.
  using Opener = std::function<int(const std::string& iface, std::string& error)>;
  using Clock = std::function<double()>;
  // Stamps (us since the epoch) a frame that came without a kernel timestamp.
  using StampClock = std::function<int64_t()>;

  // Opens every interface now. Throws std::runtime_error with one clear line
  // when SocketCAN is unavailable or an interface does not exist.
  explicit SocketCanSource(const SocketCanOptions& options);
  // For tests and adapters: the descriptors come from `opener`, the back-off
  // is timed by `clock` (default: steady time) and a frame without a kernel
  // timestamp is stamped by `stamp` (default: wall time).
  SocketCanSource(const SocketCanOptions& options, Opener opener, Clock clock, StampClock stamp = nullptr);
  ~SocketCanSource() override;

  Result read(Received& out, double timeout_s) override;
  const std::string& lastError() const override { return error_; }
  std::string describe() const override;
  std::map<std::string, uint64_t> counters() const override;
  bool liveStamps() const override { return true; }  // kernel timestamps
  // "CAN interface 'can0' down for 1.2 s (end of stream); next retry in 0.4 s", one per interface down.
  std::string down() const override;

  // Is the interface's descriptor open (false while waiting to reconnect)?
  bool isUp(const std::string& iface) const;

  // The real opener: socket(PF_CAN, SOCK_RAW, CAN_RAW), FD frames, filters,
  // SO_TIMESTAMP, bind to the interface.
  static int openRawSocket(const std::string& iface, const SocketCanOptions& options, std::string& error);

 private:
  struct Channel {
    std::string iface;
    int fd = -1;
    double backoff_s = 0.0;
    double retry_at = 0.0;
    double down_since = 0.0;
    std::string why;  // why it went down, or why the last reopen failed
  };
  void start();
  // `close_fd` false when the descriptor is not ours to close any more
  // (closed under us: its number may already belong to another file).
  void markDown(Channel& c, const std::string& why, bool close_fd = true);
  void retryDown();

  SocketCanOptions options_;
  Opener opener_;
  Clock clock_;
  StampClock stamp_;
  std::vector<Channel> channels_;
  size_t next_channel_ = 0;
  std::string error_;
  uint64_t frames_ = 0, bad_frames_ = 0, filtered_ = 0, disconnects_ = 0, reconnects_ = 0,
           no_timestamp_ = 0;
};

}  // namespace can
}  // namespace radar_slam
