// slicegrasp/drivers/socketcan.hpp — a raw PF_CAN socket as a hal::CanTransceiver.
//
// Why it exists: on Linux (the robot's computer, a CI machine's vcan, the mock
// gripper) every frame goes through this one driver, which turns the kernel's
// many failure modes into counters and hal::Status values.
//
// What it does:
//  * open(): socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW), bind to the
//    interface, own messages off, loopback on (other sockets on this host see
//    our frames, as a second node on the bus would), all error classes
//    subscribed (CAN_RAW_ERR_FILTER = CAN_ERR_MASK), SO_TIMESTAMPNS (kernel
//    receive stamps through recvmsg), SO_RXQ_OVFL (the socket's drop counter),
//    SO_RCVBUFFORCE (root) or SO_RCVBUF enlarged for bursts; the filters last set
//    are applied again.
//  * receive(): poll() for POLLIN up to the timeout (EINTR retried against the
//    same deadline), recvmsg(); error frames update the bus state and counters
//    and are not returned; data frames come back with the kernel's stamp.
//  * send(): write(); EAGAIN / ENOBUFS (a full transmit queue: poll may say
//    writable anyway) are retried, sleeping 100 us between tries, until the
//    caller's deadline, then the frame is dropped, counted, kTxQueueFull.
//  * ENETDOWN / ENODEV / ENXIO (interface down or gone): the socket is closed,
//    the state becomes BusState::kDown and every call returns kNetworkDown; each
//    later call (at most every reconnect_interval) checks whether the interface
//    is up again and reopens the socket (counted as a reconnect).
// Bus-off recovery is the kernel's (ip link set canX type can restart-ms 100):
// the driver reports kBusOff from a CAN_ERR_BUSOFF frame until a
// CAN_ERR_RESTARTED or CAN_ERR_CRTL_ACTIVE frame (or, on interfaces that send
// no such frame, the next received data frame) shows it is back.
//
// Not thread-safe: one thread per SocketCan object (open two for two threads).
// System calls go through SysCalls so tests can inject faults without a kernel.
#pragma once
#include <cstddef>
#include <cstdint>

#include "slicegrasp/hal/can.hpp"

struct msghdr;
struct pollfd;

namespace slicegrasp {
namespace drivers {

/// The system calls the driver uses (defaults: the real ones).
struct SysCalls {
  int (*socket_fn)(int, int, int);
  int (*bind_fn)(int, const void* addr, unsigned len);
  int (*setsockopt_fn)(int, int, int, const void*, unsigned);
  int (*close_fn)(int);
  int (*poll_fn)(pollfd*, unsigned long, int);
  long (*recvmsg_fn)(int, msghdr*, int);
  long (*write_fn)(int, const void*, unsigned long);
  /// interface index of a name (0 when unknown) and whether it is up (IFF_UP)
  int (*ifindex_fn)(const char* name, bool* up);
  std::int64_t (*monotonic_ns_fn)();
  void (*sleep_ns_fn)(std::int64_t);
};
const SysCalls& real_syscalls() noexcept;

struct SocketCanOptions {
  const char* interface = "vcan0";              ///< copied at open(); < 16 characters
  int receive_buffer_bytes = 1 << 20;           ///< SO_RCVBUF request (the kernel may cap it)
  bool loopback = true;                         ///< CAN_RAW_LOOPBACK
  std::int64_t reconnect_interval_ns = 100000000;  ///< how often a down interface is rechecked
  std::int64_t retry_sleep_ns = 100000;         ///< pause between ENOBUFS retries
};

/// Every fault kind the driver sees, counted since open (monotonic).
struct SocketCanCounters {
  std::uint64_t rx_frames = 0;          ///< data frames returned by receive()
  std::uint64_t tx_frames = 0;          ///< frames the kernel accepted
  std::uint64_t rx_error_frames = 0;    ///< error frames of any class
  std::uint64_t bus_off = 0;            ///< CAN_ERR_BUSOFF
  std::uint64_t error_passive = 0;      ///< CAN_ERR_CRTL_RX/TX_PASSIVE
  std::uint64_t error_warning = 0;      ///< CAN_ERR_CRTL_RX/TX_WARNING
  std::uint64_t back_to_active = 0;     ///< CAN_ERR_CRTL_ACTIVE
  std::uint64_t controller_overflow = 0;///< CAN_ERR_CRTL_RX/TX_OVERFLOW
  std::uint64_t restarted = 0;          ///< CAN_ERR_RESTARTED
  std::uint64_t protocol_errors = 0;    ///< CAN_ERR_PROT
  std::uint64_t ack_errors = 0;         ///< CAN_ERR_ACK
  std::uint64_t lost_arbitration = 0;   ///< CAN_ERR_LOSTARB
  std::uint64_t tx_timeouts = 0;        ///< CAN_ERR_TX_TIMEOUT
  std::uint64_t bus_errors = 0;         ///< CAN_ERR_BUSERROR
  std::uint64_t transceiver_errors = 0; ///< CAN_ERR_TRX
  std::uint64_t rx_kernel_drops = 0;    ///< SO_RXQ_OVFL: frames the socket's queue dropped
  std::uint64_t tx_queue_full = 0;      ///< ENOBUFS / EAGAIN answers (each retry)
  std::uint64_t tx_dropped = 0;         ///< frames given up at the deadline
  std::uint64_t tx_rejected_bus_off = 0;///< sends refused while bus-off
  std::uint64_t interrupted = 0;        ///< EINTR retries
  std::uint64_t network_down = 0;       ///< ENETDOWN / ENODEV events
  std::uint64_t reconnects = 0;         ///< successful reopen after a down interface
  std::uint64_t io_errors = 0;          ///< any other errno
  std::uint64_t short_frames = 0;       ///< recvmsg returned fewer bytes than a can_frame
  std::uint64_t rx_fd_frames = 0;       ///< CAN FD frames (ignored)
  std::uint64_t rx_rtr_frames = 0;      ///< remote frames (ignored: the protocol uses none)
};

class SocketCan final : public hal::CanTransceiver {
 public:
  explicit SocketCan(const SysCalls& sys = real_syscalls()) noexcept : sys_(sys) {}
  ~SocketCan();  ///< closes the socket
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Opens and binds. Errors: kInvalidArgument (name null, empty or >= 16
  /// characters), kNetworkDown (no such interface, or it is down: the object
  /// stays usable and reconnects later), kIo (socket or option failed).
  hal::Status open(const SocketCanOptions& options) noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  const SocketCanCounters& counters() const noexcept { return c_; }
  /// The last error counters an error frame reported (data[6] tx, data[7] rx).
  std::uint8_t tx_error_count() const noexcept { return tec_; }
  std::uint8_t rx_error_count() const noexcept { return rec_; }
  const char* interface_name() const noexcept { return ifname_; }
  /// Writes an error frame (CAN_ERR_FLAG | error_class, DLC 8, `data`), as a
  /// controller reports bus-off or error-passive; on vcan every other socket
  /// receives it (can-utils' canerrsim does the same). For test tools and the
  /// mock's fault injection. Errors as send().
  hal::Status send_error_frame(std::uint32_t error_class, const std::uint8_t data[8]) noexcept;

 private:
  hal::Status driver_send(const hal::CanFrame& f, std::int64_t timeout_ns) noexcept override;
  hal::Status driver_receive(hal::CanFrame* out, std::int64_t timeout_ns) noexcept override;
  hal::Status driver_set_filters(const hal::CanFilter* filters, std::size_t count) noexcept override;
  hal::BusState driver_bus_state() noexcept override { return fd_ < 0 ? hal::BusState::kDown : state_; }

  hal::Status write_frame(const void* frame, std::int64_t timeout_ns) noexcept;
  hal::Status reopen() noexcept;
  hal::Status apply_filters() noexcept;
  hal::Status ensure_open() noexcept;
  hal::Status fail(int err) noexcept;
  void on_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;

  const SysCalls& sys_;
  SocketCanOptions opt_;
  char ifname_[16] = {0};
  int fd_ = -1;
  bool opened_once_ = false;
  hal::BusState state_ = hal::BusState::kActive;
  std::int64_t next_reconnect_ns_ = 0;
  std::uint32_t last_ovfl_ = 0;
  bool have_ovfl_ = false;
  std::uint8_t tec_ = 0, rec_ = 0;
  hal::CanFilter filters_[kMaxFilters];
  std::size_t filter_count_ = 1;  // default: one filter with mask 0 (accept all)
  SocketCanCounters c_;
};

}  // namespace drivers
}  // namespace slicegrasp
