// socketcan.cpp — the raw PF_CAN driver (see socketcan.hpp).
#include "slicegrasp/drivers/socketcan.hpp"

#include "slicegrasp/hal/clock.hpp"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstring>

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

namespace slicegrasp {
namespace drivers {
namespace {

int real_socket(int d, int t, int p) { return ::socket(d, t, p); }
int real_bind(int fd, const void* a, unsigned l) {
  return ::bind(fd, static_cast<const sockaddr*>(a), static_cast<socklen_t>(l));
}
int real_setsockopt(int fd, int lvl, int name, const void* v, unsigned l) {
  return ::setsockopt(fd, lvl, name, v, static_cast<socklen_t>(l));
}
int real_close(int fd) { return ::close(fd); }
int real_poll(pollfd* p, unsigned long n, int t) { return ::poll(p, static_cast<nfds_t>(n), t); }
long real_recvmsg(int fd, msghdr* m, int fl) { return ::recvmsg(fd, m, fl); }
long real_write(int fd, const void* b, unsigned long n) { return ::write(fd, b, n); }
int real_ifindex(const char* name, bool* up) {
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) return 0;
  ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  std::strncpy(ifr.ifr_name, name, IFNAMSIZ - 1);
  int index = 0;
  if (::ioctl(s, SIOCGIFINDEX, &ifr) == 0) index = ifr.ifr_ifindex;
  if (index > 0 && ::ioctl(s, SIOCGIFFLAGS, &ifr) == 0) *up = (ifr.ifr_flags & IFF_UP) != 0;
  ::close(s);
  return index;
}
std::int64_t real_monotonic_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
void real_sleep_ns(std::int64_t ns) {
  timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

const SysCalls kReal{real_socket, real_bind,  real_setsockopt, real_close,        real_poll,
                     real_recvmsg, real_write, real_ifindex,   real_monotonic_ns, real_sleep_ns};

int poll_ms(std::int64_t remaining_ns) {
  if (remaining_ns <= 0) return 0;
  const std::int64_t ms = (remaining_ns + 999999) / 1000000;
  return ms > 1000000 ? 1000000 : static_cast<int>(ms);
}

bool is_down_errno(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }

}  // namespace

const SysCalls& real_syscalls() noexcept { return kReal; }

SocketCan::~SocketCan() { close(); }

void SocketCan::close() noexcept {
  if (fd_ >= 0) sys_.close_fn(fd_);
  fd_ = -1;
}

hal::Status SocketCan::open(const SocketCanOptions& options) noexcept {
  if (options.interface == nullptr) return hal::Status::kInvalidArgument;
  const std::size_t n = std::strlen(options.interface);
  if (n == 0 || n >= sizeof ifname_) return hal::Status::kInvalidArgument;
  close();
  opt_ = options;
  std::memcpy(ifname_, options.interface, n + 1);
  opt_.interface = ifname_;
  filters_[0] = hal::CanFilter{};
  opened_once_ = true;
  return reopen();
}

hal::Status SocketCan::reopen() noexcept {
  close();
  bool up = false;
  const int index = sys_.ifindex_fn(ifname_, &up);
  if (index <= 0 || !up) {
    state_ = hal::BusState::kDown;
    next_reconnect_ns_ = sys_.monotonic_ns_fn() + opt_.reconnect_interval_ns;
    return hal::Status::kNetworkDown;
  }
  const int fd = sys_.socket_fn(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    ++c_.io_errors;
    return hal::Status::kIo;
  }
  const int zero = 0, one = 1;
  const int loop = opt_.loopback ? 1 : 0;
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  bool ok = sys_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &zero, sizeof zero) == 0 &&
            sys_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loop, sizeof loop) == 0 &&
            sys_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) == 0 &&
            sys_.setsockopt_fn(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) == 0 &&
            sys_.setsockopt_fn(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) == 0;
  // SO_RCVBUFFORCE (root) passes rmem_max; otherwise SO_RCVBUF is a request the
  // kernel caps at rmem_max, which is not an error.
  if (sys_.setsockopt_fn(fd, SOL_SOCKET, SO_RCVBUFFORCE, &opt_.receive_buffer_bytes,
                         sizeof opt_.receive_buffer_bytes) != 0)
    (void)sys_.setsockopt_fn(fd, SOL_SOCKET, SO_RCVBUF, &opt_.receive_buffer_bytes,
                             sizeof opt_.receive_buffer_bytes);
  sockaddr_can addr;
  std::memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (ok && sys_.bind_fn(fd, &addr, sizeof addr) != 0) {
    const int e = errno;
    sys_.close_fn(fd);
    if (is_down_errno(e)) {
      state_ = hal::BusState::kDown;
      next_reconnect_ns_ = sys_.monotonic_ns_fn() + opt_.reconnect_interval_ns;
      return hal::Status::kNetworkDown;
    }
    ++c_.io_errors;
    return hal::Status::kIo;
  }
  if (!ok) {
    sys_.close_fn(fd);
    ++c_.io_errors;
    return hal::Status::kIo;
  }
  fd_ = fd;
  have_ovfl_ = false;
  state_ = hal::BusState::kActive;
  return apply_filters();
}

hal::Status SocketCan::ensure_open() noexcept {
  if (fd_ >= 0) return hal::Status::kOk;
  if (!opened_once_) return hal::Status::kNotReady;
  const std::int64_t now = sys_.monotonic_ns_fn();
  if (now < next_reconnect_ns_) return hal::Status::kNetworkDown;
  const hal::Status s = reopen();
  if (s == hal::Status::kOk) ++c_.reconnects;
  else next_reconnect_ns_ = now + opt_.reconnect_interval_ns;
  return s;
}

hal::Status SocketCan::fail(int err) noexcept {
  if (is_down_errno(err)) {
    ++c_.network_down;
    close();
    state_ = hal::BusState::kDown;
    next_reconnect_ns_ = sys_.monotonic_ns_fn() + opt_.reconnect_interval_ns;
    return hal::Status::kNetworkDown;
  }
  ++c_.io_errors;
  return hal::Status::kIo;
}

hal::Status SocketCan::apply_filters() noexcept {
  if (fd_ < 0) return hal::Status::kOk;  // applied at the next (re)open
  can_filter f[kMaxFilters];
  for (std::size_t i = 0; i < filter_count_; ++i) {
    f[i].can_id = filters_[i].id | (filters_[i].extended ? CAN_EFF_FLAG : 0u);
    // match the frame format too, so an 11-bit filter never passes a 29-bit frame
    f[i].can_mask = filters_[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  const unsigned bytes = static_cast<unsigned>(filter_count_ * sizeof(can_filter));
  if (sys_.setsockopt_fn(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filter_count_ ? f : nullptr, bytes) != 0)
    return fail(errno);
  return hal::Status::kOk;
}

hal::Status SocketCan::driver_set_filters(const hal::CanFilter* filters, std::size_t count) noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t lim = filters[i].extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    if (filters[i].id > lim || filters[i].mask > lim) return hal::Status::kInvalidArgument;
  }
  for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return apply_filters();
}

void SocketCan::on_error_frame(std::uint32_t id, const std::uint8_t* d) noexcept {
  ++c_.rx_error_frames;
  if (id & CAN_ERR_TX_TIMEOUT) ++c_.tx_timeouts;
  if (id & CAN_ERR_LOSTARB) ++c_.lost_arbitration;
  if (id & CAN_ERR_PROT) ++c_.protocol_errors;
  if (id & CAN_ERR_TRX) ++c_.transceiver_errors;
  if (id & CAN_ERR_ACK) ++c_.ack_errors;
  if (id & CAN_ERR_BUSERROR) ++c_.bus_errors;
  if (id & CAN_ERR_CRTL) {
    const std::uint8_t k = d[1];
    if (k & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) ++c_.controller_overflow;
    if (k & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      ++c_.error_warning;
      if (state_ < hal::BusState::kWarning) state_ = hal::BusState::kWarning;
    }
    if (k & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      ++c_.error_passive;
      if (state_ < hal::BusState::kPassive) state_ = hal::BusState::kPassive;
    }
    if (k & CAN_ERR_CRTL_ACTIVE) {
      ++c_.back_to_active;
      state_ = hal::BusState::kActive;
    }
  }
  if (id & CAN_ERR_BUSOFF) {
    ++c_.bus_off;
    state_ = hal::BusState::kBusOff;
  }
  if (id & CAN_ERR_RESTARTED) {
    ++c_.restarted;
    state_ = hal::BusState::kActive;
  }
  tec_ = d[6];
  rec_ = d[7];
}

hal::Status SocketCan::driver_receive(hal::CanFrame* out, std::int64_t timeout_ns) noexcept {
  // the clock is read only once the call has to wait (a queued frame costs one recvmsg)
  std::int64_t deadline = -1;
  for (;;) {
    hal::Status s = ensure_open();
    if (s == hal::Status::kNetworkDown) {
      // wait out the caller's timeout (rechecking the interface) instead of spinning
      if (timeout_ns == 0) return s;
      const std::int64_t now = sys_.monotonic_ns_fn();
      if (deadline < 0) deadline = hal::deadline_after(now, timeout_ns);
      const std::int64_t remaining = deadline - now;
      if (remaining <= 0) return s;
      sys_.sleep_ns_fn(remaining < 10000000 ? remaining : 10000000);
      continue;
    }
    if (s != hal::Status::kOk) return s;
    can_frame fr;
    iovec iov{&fr, sizeof fr};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg;
    std::memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const long n = sys_.recvmsg_fn(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) {
        ++c_.interrupted;
        continue;
      }
      if (e != EAGAIN && e != EWOULDBLOCK) return fail(e);
      if (timeout_ns == 0) return hal::Status::kTimeout;
      const std::int64_t now = sys_.monotonic_ns_fn();
      if (deadline < 0) deadline = hal::deadline_after(now, timeout_ns);
      const std::int64_t remaining = deadline - now;
      if (remaining <= 0) return hal::Status::kTimeout;
      pollfd p{fd_, POLLIN, 0};
      const int r = sys_.poll_fn(&p, 1, poll_ms(remaining));
      if (r < 0 && errno == EINTR) {
        ++c_.interrupted;
        continue;
      }
      if (r < 0) return fail(errno);
      // POLLERR / POLLHUP: the next recvmsg reports the socket error (e.g. ENETDOWN)
      if (r == 0 && sys_.monotonic_ns_fn() >= deadline) return hal::Status::kTimeout;
      continue;
    }
    if (n != static_cast<long>(sizeof(can_frame))) {
      if (n == static_cast<long>(CANFD_MTU)) ++c_.rx_fd_frames;
      else ++c_.short_frames;
      continue;
    }
    std::int64_t stamp = 0;
    for (cmsghdr* cm = CMSG_FIRSTHDR(&msg); cm != nullptr; cm = CMSG_NXTHDR(&msg, cm)) {
      if (cm->cmsg_level != SOL_SOCKET) continue;
      if (cm->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(cm), sizeof ts);
        stamp = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      } else if (cm->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops;
        std::memcpy(&drops, CMSG_DATA(cm), sizeof drops);
        if (have_ovfl_) c_.rx_kernel_drops += static_cast<std::uint32_t>(drops - last_ovfl_);
        else c_.rx_kernel_drops += drops;
        last_ovfl_ = drops;
        have_ovfl_ = true;
      }
    }
    if (fr.can_id & CAN_ERR_FLAG) {
      on_error_frame(fr.can_id & CAN_ERR_MASK, fr.data);
      continue;
    }
    if (fr.can_id & CAN_RTR_FLAG) {
      ++c_.rx_rtr_frames;
      continue;
    }
    if (fr.can_dlc > 8) {
      ++c_.short_frames;
      continue;
    }
    if (state_ == hal::BusState::kBusOff) {
      // a controller that receives again is back on the bus (interfaces that send no RESTARTED)
      state_ = hal::BusState::kActive;
    }
    out->extended = (fr.can_id & CAN_EFF_FLAG) != 0;
    out->id = fr.can_id & (out->extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out->len = fr.can_dlc;
    std::memcpy(out->data, fr.data, 8);
    out->timestamp_ns = stamp;
    ++c_.rx_frames;
    return hal::Status::kOk;
  }
}

hal::Status SocketCan::driver_send(const hal::CanFrame& f, std::int64_t timeout_ns) noexcept {
  hal::Status s = ensure_open();
  if (s != hal::Status::kOk) return s;
  if (state_ == hal::BusState::kBusOff) {
    ++c_.tx_rejected_bus_off;
    return hal::Status::kBusOff;
  }
  can_frame fr;
  std::memset(&fr, 0, sizeof fr);
  fr.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
  fr.can_dlc = f.len;
  std::memcpy(fr.data, f.data, 8);
  return write_frame(&fr, timeout_ns);
}

hal::Status SocketCan::send_error_frame(std::uint32_t error_class, const std::uint8_t data[8]) noexcept {
  if (data == nullptr || (error_class & ~CAN_ERR_MASK) != 0) return hal::Status::kInvalidArgument;
  hal::Status s = ensure_open();
  if (s != hal::Status::kOk) return s;
  can_frame fr;
  std::memset(&fr, 0, sizeof fr);
  fr.can_id = CAN_ERR_FLAG | error_class;
  fr.can_dlc = CAN_ERR_DLC;
  std::memcpy(fr.data, data, 8);
  return write_frame(&fr, 0);
}

hal::Status SocketCan::write_frame(const void* frame, std::int64_t timeout_ns) noexcept {
  const can_frame& fr = *static_cast<const can_frame*>(frame);
  std::int64_t deadline = -1;  // read the clock only once the queue is full
  for (;;) {
    const long n = sys_.write_fn(fd_, &fr, sizeof fr);
    if (n == static_cast<long>(sizeof fr)) {
      ++c_.tx_frames;
      return hal::Status::kOk;
    }
    const int e = n < 0 ? errno : EIO;
    if (e == EINTR) {
      ++c_.interrupted;
      continue;
    }
    if (e != ENOBUFS && e != EAGAIN && e != EWOULDBLOCK) return fail(e);
    ++c_.tx_queue_full;
    const std::int64_t now = sys_.monotonic_ns_fn();
    if (deadline < 0) deadline = hal::deadline_after(now, timeout_ns);
    const std::int64_t remaining = deadline - now;
    if (remaining <= 0) {
      ++c_.tx_dropped;
      return hal::Status::kTxQueueFull;
    }
    sys_.sleep_ns_fn(remaining < opt_.retry_sleep_ns ? remaining : opt_.retry_sleep_ns);
  }
}

}  // namespace drivers
}  // namespace slicegrasp
