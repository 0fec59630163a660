// canlog/raw_socket.hpp — a raw CAN socket that sees every frame: data, remote, error and CAN FD.
//
// Why it exists: drivers::SocketCan (drivers/socketcan) is the protocol's
// transceiver: it returns classic data frames only and turns error frames into
// counters. A logger must record everything on the wire as candump does, with
// the kernel's receive time and the socket's drop counter; a replayer must
// send remote and FD frames too. This is that thin socket, nothing more.
//
// open(): socket(PF_CAN, SOCK_RAW, CAN_RAW), CAN_RAW_FD_FRAMES on (classic
// and FD frames), CAN_RAW_ERR_FILTER = all error classes, SO_TIMESTAMPNS,
// SO_RXQ_OVFL, SO_RCVBUFFORCE (root) or SO_RCVBUF of `rcvbuf` bytes, bound to
// the interface. receive(): one frame without blocking (kAgain when the queue
// is empty); time = the kernel's CLOCK_REALTIME receive stamp, truncated to
// microseconds (what SO_TIMESTAMP, candump's option, reports). send(): one
// frame; error frames are refused (kInvalid). Not thread-safe.
#pragma once
#include <cstdint>
#include <string>

#include "candump_line.hpp"

namespace slicegrasp {
namespace canlog {

class RawCanSocket {
 public:
  enum class Result { kOk, kAgain, kInterrupted, kNetworkDown, kGone, kTxFull, kInvalid, kError };
  RawCanSocket() = default;
  ~RawCanSocket();
  RawCanSocket(const RawCanSocket&) = delete;
  RawCanSocket& operator=(const RawCanSocket&) = delete;

  /// false with error() ("no such interface vcan9", ...) on failure.
  bool open(const std::string& iface, int rcvbuf = 8 << 20);
  void close();
  int fd() const noexcept { return fd_; }
  /// Waits up to timeout_ms for a frame to read (false on timeout or EINTR).
  bool wait_readable(int timeout_ms) noexcept;
  /// Reads one frame if one is queued. `out->iface` is set to the bound interface.
  Result receive(LogFrame* out) noexcept;
  /// Sends one frame (classic, remote or FD). kTxFull when the queue is full (retry).
  Result send(const LogFrame& f) noexcept;
  /// The socket's cumulative receive-queue drop count (SO_RXQ_OVFL), as last reported.
  std::uint32_t drops() const noexcept { return drops_; }
  const std::string& error() const noexcept { return error_; }
  int last_errno() const noexcept { return errno_; }

 private:
  int fd_ = -1;
  std::string iface_;
  std::uint32_t drops_ = 0;
  std::string error_;
  int errno_ = 0;
};

}  // namespace canlog
}  // namespace slicegrasp
