#include "radar_slam/can/socketcan_source.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace radar_slam {
namespace can {

namespace {
double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
int64_t wallNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

size_t toKernel(const Frame& f, void* buf, size_t buf_size) {
  canid_t id = f.extended || f.error ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) id |= CAN_RTR_FLAG;
  if (f.error) id = (f.id & CAN_ERR_MASK) | CAN_ERR_FLAG;
  if (f.fd) {
    if (buf_size < sizeof(canfd_frame)) return 0;
    canfd_frame k;
    std::memset(&k, 0, sizeof(k));
    k.can_id = id;
    k.len = f.len;
    k.flags = f.fd_flags;
    std::memcpy(k.data, f.data.data(), f.len);
    std::memcpy(buf, &k, sizeof(k));
    return sizeof(k);
  }
  if (buf_size < sizeof(can_frame)) return 0;
  can_frame k;
  std::memset(&k, 0, sizeof(k));
  k.can_id = id;
  k.len = f.len;
  k.len8_dlc = f.len8_dlc;
  std::memcpy(k.data, f.data.data(), std::min<size_t>(f.len, CAN_MAX_DLEN));
  std::memcpy(buf, &k, sizeof(k));
  return sizeof(k);
}

bool fromKernel(const void* buf, size_t n, Frame& out, std::string* error) {
  out = Frame();
  if (n == sizeof(can_frame)) {
    can_frame k;
    std::memcpy(&k, buf, sizeof(k));
    if (k.len > CAN_MAX_DLEN) {
      if (error) *error = "classic frame with length above 8";
      return false;
    }
    out.extended = (k.can_id & CAN_EFF_FLAG) != 0;
    out.rtr = (k.can_id & CAN_RTR_FLAG) != 0;
    out.error = (k.can_id & CAN_ERR_FLAG) != 0;
    out.id = out.error ? (k.can_id & CAN_ERR_MASK) : out.extended ? (k.can_id & CAN_EFF_MASK) : (k.can_id & CAN_SFF_MASK);
    if (out.error) out.extended = true;
    out.len = k.len;
    out.len8_dlc = (k.len == 8 && k.len8_dlc > 8 && k.len8_dlc <= 15) ? k.len8_dlc : 0;
    if (!out.rtr) std::memcpy(out.data.data(), k.data, k.len);
    return true;
  }
  if (n == sizeof(canfd_frame)) {
    canfd_frame k;
    std::memcpy(&k, buf, sizeof(k));
    if (k.len > CANFD_MAX_DLEN || !isValidFdLength(k.len)) {
      if (error) *error = "CAN FD frame with an invalid length";
      return false;
    }
    out.fd = true;
    out.extended = (k.can_id & CAN_EFF_FLAG) != 0;
    out.id = out.extended ? (k.can_id & CAN_EFF_MASK) : (k.can_id & CAN_SFF_MASK);
    out.fd_flags = k.flags & (CANFD_BRS | CANFD_ESI);
    out.len = k.len;
    std::memcpy(out.data.data(), k.data, k.len);
    return true;
  }
  if (error) *error = "read of " + std::to_string(n) + " bytes is neither can_frame (16) nor canfd_frame (72)";
  return false;
}

int SocketCanSource::openRawSocket(const std::string& iface, const SocketCanOptions& options, std::string& error) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT)
      error = "SocketCAN is not available: this kernel has no AF_CAN (" + std::string(std::strerror(errno)) +
              "); load the can and can_raw modules, or replay a candump file";
    else
      error = "cannot create a CAN_RAW socket: " + std::string(std::strerror(errno));
    return -1;
  }
  const unsigned idx = ::if_nametoindex(iface.c_str());
  if (idx == 0) {
    error = "CAN interface '" + iface + "' does not exist (ip link show " + iface + ")";
    ::close(fd);
    return -1;
  }
  if (options.fd_frames) {
    const int on = 1;
    ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on));  // classic-only drivers refuse: fine
  }
  if (!options.filters.empty()) {
    std::vector<can_filter> kf;
    for (const auto& f : options.filters) kf.push_back({f.id, f.mask});
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), static_cast<socklen_t>(kf.size() * sizeof(can_filter))) != 0) {
      error = "cannot set CAN id filters on '" + iface + "': " + std::strerror(errno);
      ::close(fd);
      return -1;
    }
  }
  const int ts = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &ts, sizeof(ts));
  sockaddr_can addr;
  std::memset(&addr, 0, sizeof(addr));
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    error = "cannot bind to CAN interface '" + iface + "': " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

SocketCanSource::SocketCanSource(const SocketCanOptions& options)
    : options_(options), clock_(steadyNow), stamp_(wallNowUs) {
  opener_ = [this](const std::string& iface, std::string& error) { return openRawSocket(iface, options_, error); };
  start();
}

SocketCanSource::SocketCanSource(const SocketCanOptions& options, Opener opener, Clock clock, StampClock stamp)
    : options_(options),
      opener_(std::move(opener)),
      clock_(clock ? std::move(clock) : Clock(steadyNow)),
      stamp_(stamp ? std::move(stamp) : StampClock(wallNowUs)) {
  start();
}

void SocketCanSource::start() {
  if (options_.interfaces.empty()) throw std::runtime_error("no CAN interface configured");
  if (options_.reconnect_min_s <= 0.0 || options_.reconnect_max_s < options_.reconnect_min_s)
    throw std::runtime_error("reconnect back-off must satisfy 0 < reconnect_min_s <= reconnect_max_s");
  for (const auto& iface : options_.interfaces) {
    Channel c;
    c.iface = iface;
    std::string err;
    c.fd = opener_(iface, err);
    if (c.fd < 0 && options_.retry_at_start) {
      channels_.push_back(c);
      markDown(channels_.back(), err, false);
      --disconnects_;  // never connected: not a disconnect
      continue;
    }
    if (c.fd < 0) {
      for (auto& o : channels_)
        if (o.fd >= 0) ::close(o.fd);
      throw std::runtime_error(err);
    }
    channels_.push_back(c);
  }
}

SocketCanSource::~SocketCanSource() {
  for (auto& c : channels_)
    if (c.fd >= 0) ::close(c.fd);
}

void SocketCanSource::markDown(Channel& c, const std::string& why, bool close_fd) {
  if (c.fd >= 0 && close_fd) ::close(c.fd);
  c.fd = -1;
  ++disconnects_;
  c.backoff_s = c.backoff_s <= 0.0 ? options_.reconnect_min_s : std::min(c.backoff_s * 2.0, options_.reconnect_max_s);
  c.down_since = clock_();
  c.retry_at = c.down_since + c.backoff_s;
  c.why = why;
  error_ = "CAN interface '" + c.iface + "' down (" + why + "); retrying in " + std::to_string(c.backoff_s) + " s";
}

std::string SocketCanSource::down() const {
  std::string s;
  const double now = clock_();
  char buf[96];
  for (const auto& c : channels_) {
    if (c.fd >= 0) continue;
    std::snprintf(buf, sizeof(buf), " for %.1f s (", now - c.down_since);
    std::string one = "CAN interface '" + c.iface + "' down" + buf + c.why + ")";
    std::snprintf(buf, sizeof(buf), "; next retry in %.1f s", std::max(0.0, c.retry_at - now));
    s += (s.empty() ? "" : "; ") + one + buf;
  }
  return s;
}

void SocketCanSource::retryDown() {
  const double now = clock_();
  for (auto& c : channels_) {
    if (c.fd >= 0 || now < c.retry_at) continue;
    std::string err;
    c.fd = opener_(c.iface, err);
    if (c.fd >= 0) {
      ++reconnects_;
      c.backoff_s = 0.0;
    } else {
      c.backoff_s = std::min(c.backoff_s * 2.0, options_.reconnect_max_s);
      c.retry_at = now + c.backoff_s;
      c.why = err;
      error_ = "CAN interface '" + c.iface + "' still down (" + err + ")";
    }
  }
}

bool SocketCanSource::isUp(const std::string& iface) const {
  for (const auto& c : channels_)
    if (c.iface == iface) return c.fd >= 0;
  return false;
}

FrameSource::Result SocketCanSource::read(Received& out, double timeout_s) {
  retryDown();
  std::vector<pollfd> pfds;
  std::vector<size_t> which;
  for (size_t k = 0; k < channels_.size(); ++k) {
    const size_t i = (next_channel_ + k) % channels_.size();  // round robin: no interface starves
    if (channels_[i].fd < 0) continue;
    pfds.push_back({channels_[i].fd, POLLIN, 0});
    which.push_back(i);
  }
  if (pfds.empty()) {
    // Everything is down: wait for the earliest retry, at most the timeout.
    double wait = timeout_s;
    for (const auto& c : channels_) wait = std::min(wait, std::max(0.0, c.retry_at - clock_()));
    if (wait > 0.0) ::usleep(static_cast<useconds_t>(wait * 1e6));
    return Result::kTimeout;
  }
  const int ms = timeout_s <= 0.0 ? 0 : static_cast<int>(timeout_s * 1000.0 + 0.5);
  const int r = ::poll(pfds.data(), pfds.size(), ms);
  if (r < 0) {
    if (errno == EINTR) return Result::kTimeout;
    error_ = std::string("poll failed: ") + std::strerror(errno);
    return Result::kTimeout;
  }
  if (r == 0) return Result::kTimeout;
  for (size_t k = 0; k < pfds.size(); ++k) {
    if (pfds[k].revents == 0) continue;
    Channel& c = channels_[which[k]];
    next_channel_ = (which[k] + 1) % channels_.size();
    if (pfds[k].revents & POLLNVAL) {  // closed under us: not ours to close again
      markDown(c, "descriptor closed", false);
      return Result::kBadInput;
    }
    if (pfds[k].revents & (POLLERR | POLLHUP) && !(pfds[k].revents & POLLIN)) {
      markDown(c, "poll reported an error");
      return Result::kBadInput;
    }
    alignas(8) unsigned char buf[sizeof(canfd_frame)];
    alignas(8) unsigned char ctrl[CMSG_SPACE(sizeof(timeval)) + 64];
    iovec iov{buf, sizeof(buf)};
    msghdr msg;
    std::memset(&msg, 0, sizeof(msg));
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof(ctrl);
    const ssize_t n = ::recvmsg(c.fd, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Result::kTimeout;
      markDown(c, std::strerror(errno));
      return Result::kBadInput;
    }
    if (n == 0) {
      markDown(c, "end of stream");
      return Result::kBadInput;
    }
    if (!fromKernel(buf, static_cast<size_t>(n), out.frame, &error_)) {
      ++bad_frames_;
      error_ = c.iface + ": " + error_;
      return Result::kBadInput;
    }
    bool stamped = false;
    for (cmsghdr* cm = CMSG_FIRSTHDR(&msg); cm; cm = CMSG_NXTHDR(&msg, cm)) {
      if (cm->cmsg_level == SOL_SOCKET && cm->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(cm), sizeof(tv));
        out.stamp_us = static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
        stamped = true;
      }
    }
    if (!stamped) {
      ++no_timestamp_;
      out.stamp_us = stamp_();
    }
    if (!options_.filters.empty()) {
      bool pass = false;
      for (const auto& f : options_.filters) pass = pass || f.passes(out.frame.id);
      if (!pass) {
        ++filtered_;
        return Result::kTimeout;
      }
    }
    out.iface = c.iface;
    ++frames_;
    return Result::kFrame;
  }
  return Result::kTimeout;
}

std::string SocketCanSource::describe() const {
  std::string s = "SocketCAN";
  for (const auto& c : channels_) s += " " + c.iface + (c.fd >= 0 ? "" : "(down)");
  return s;
}

std::map<std::string, uint64_t> SocketCanSource::counters() const {
  return {{"frames", frames_},         {"bad_frames", bad_frames_}, {"filtered", filtered_},
          {"disconnects", disconnects_}, {"reconnects", reconnects_}, {"no_kernel_timestamp", no_timestamp_}};
}

}  // namespace can
}  // namespace radar_slam
