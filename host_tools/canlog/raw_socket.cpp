// canlog/raw_socket.cpp — PF_CAN raw socket with kernel timestamps and the drop counter.
#include "raw_socket.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace slicegrasp {
namespace canlog {

RawCanSocket::~RawCanSocket() { close(); }

void RawCanSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool RawCanSocket::open(const std::string& iface, int rcvbuf) {
  close();
  if (iface.empty() || iface.size() > kMaxIfaceLen) {
    error_ = "interface name '" + iface + "' must have 1..15 characters";
    return false;
  }
  const unsigned idx = if_nametoindex(iface.c_str());
  if (idx == 0) {
    errno_ = errno;
    error_ = "no such CAN interface '" + iface + "'";
    return false;
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    errno_ = errno;
    error_ = std::string("socket(PF_CAN): ") + std::strerror(errno);
    return false;
  }
  const int on = 1;
  const can_err_mask_t all = CAN_ERR_MASK;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0 ||
      setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all, sizeof all) != 0 ||
      setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0 ||
      setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
    errno_ = errno;
    error_ = std::string("setsockopt: ") + std::strerror(errno);
    close();
    return false;
  }
  if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0)
    (void)setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // not root: the kernel caps it
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    errno_ = errno;
    error_ = "bind to " + iface + ": " + std::strerror(errno);
    close();
    return false;
  }
  iface_ = iface;
  return true;
}

bool RawCanSocket::wait_readable(int timeout_ms) noexcept {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

RawCanSocket::Result RawCanSocket::receive(LogFrame* out) noexcept {
  canfd_frame fr{};
  iovec iov{&fr, sizeof fr};
  alignas(cmsghdr) char ctrl[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = ctrl;
  msg.msg_controllen = sizeof ctrl;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    errno_ = errno;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return Result::kAgain;
    if (errno == EINTR) return Result::kInterrupted;
    if (errno == ENETDOWN) return Result::kNetworkDown;
    if (errno == ENODEV || errno == ENXIO) return Result::kGone;
    error_ = std::string("recvmsg: ") + std::strerror(errno);
    return Result::kError;
  }
  if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) {
    error_ = "recvmsg: short frame of " + std::to_string(n) + " bytes";
    return Result::kInvalid;
  }
  timespec ts{};
  bool have_ts = false;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      have_ts = true;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&drops_, CMSG_DATA(c), sizeof drops_);
    }
  }
  if (!have_ts) clock_gettime(CLOCK_REALTIME, &ts);  // not expected: SO_TIMESTAMPNS is set
  out->sec = ts.tv_sec;
  out->usec = static_cast<std::int32_t>(ts.tv_nsec / 1000);
  out->iface = iface_;
  out->can_id = fr.can_id;
  out->fd = n == static_cast<ssize_t>(CANFD_MTU);
  out->fd_flags = out->fd ? static_cast<std::uint8_t>(fr.flags & 0xF) : 0;
  const std::size_t cap = out->fd ? 64u : 8u;
  out->len = static_cast<std::uint8_t>(fr.len > cap ? cap : fr.len);
  std::memcpy(out->data, fr.data, out->len);
  if (out->len < 64) std::memset(out->data + out->len, 0, 64 - out->len);
  out->len8_dlc = 0;
  if (!out->fd) {  // a classic frame read into a canfd_frame: its len8_dlc is the same byte as __res1
    can_frame cc{};
    std::memcpy(&cc, &fr, sizeof cc);
    out->len8_dlc = cc.len8_dlc;
    if (!has_raw_dlc(*out)) out->len8_dlc = 0;
  }
  return Result::kOk;
}

RawCanSocket::Result RawCanSocket::send(const LogFrame& f) noexcept {
  if (f.is_error()) return Result::kInvalid;
  canfd_frame fr{};
  fr.can_id = f.can_id;
  fr.len = f.len;
  std::size_t mtu = CAN_MTU;
  if (f.fd) {
    if (!valid_fd_length(f.len)) return Result::kInvalid;
    fr.flags = f.fd_flags;
    mtu = CANFD_MTU;
  } else if (f.len > 8) {
    return Result::kInvalid;
  }
  if (!f.is_rtr()) std::memcpy(fr.data, f.data, f.len);
  if (has_raw_dlc(f)) {  // struct can_frame's len8_dlc: the byte canfd_frame calls __res1
    can_frame cc{};
    std::memcpy(&cc, &fr, sizeof cc);
    cc.len8_dlc = f.len8_dlc;
    std::memcpy(&fr, &cc, sizeof cc);
  }
  const ssize_t n = ::write(fd_, &fr, mtu);
  if (n == static_cast<ssize_t>(mtu)) return Result::kOk;
  errno_ = n < 0 ? errno : EIO;
  if (errno_ == ENOBUFS || errno_ == EAGAIN) return Result::kTxFull;
  if (errno_ == EINTR) return Result::kInterrupted;
  if (errno_ == ENETDOWN) return Result::kNetworkDown;
  if (errno_ == EINVAL && f.fd) {
    error_ = "write: the interface does not take CAN FD frames";
    return Result::kInvalid;
  }
  error_ = std::string("write: ") + std::strerror(errno_);
  return Result::kError;
}

}  // namespace canlog
}  // namespace slicegrasp
