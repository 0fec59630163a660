// slicegrasp/hal/can.hpp — a classic-CAN transceiver: send, receive, filter.
//
// Why it exists: the node firmware and the host gripper driver speak to the bus
// through this one small interface, so the same logic runs over SocketCAN, a
// microcontroller's CAN peripheral or an in-memory test bus.
//
// libhal style: each public method validates its arguments and then calls the
// private virtual driver_*(); implementations override only those.
#pragma once
#include <cstddef>
#include <cstdint>

#include "slicegrasp/hal/status.hpp"

namespace slicegrasp {
namespace hal {

/// One classic CAN frame (no CAN FD, no RTR: the protocol uses requests).
struct CanFrame {
  std::uint32_t id = 0;          ///< 11-bit (0..0x7FF) or, with extended, 29-bit identifier
  bool extended = false;
  std::uint8_t len = 0;          ///< 0..8
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::int64_t timestamp_ns = 0; ///< receive time (driver's clock: SocketCAN gives the kernel's
                                 ///< CLOCK_REALTIME receive stamp); 0 when unknown or sent
};

/// Acceptance filter: a frame passes when (frame.id & mask) == (id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

/// Error state of the controller, as its error counters place it.
enum class BusState : std::uint8_t {
  kActive = 0,   ///< error counters < 96
  kWarning = 1,  ///< a counter >= 96
  kPassive = 2,  ///< a counter >= 128: the node may only send passive error flags
  kBusOff = 3,   ///< transmit counter >= 256: the controller is off the bus until restarted
  kDown = 4      ///< the interface is down or absent
};
const char* to_string(BusState s) noexcept;

class CanTransceiver {
 public:
  static constexpr std::size_t kMaxFilters = 16;
 protected:
  /// Not virtual: implementations are never deleted through the interface, so
  /// no deleting destructor (and no operator delete) reaches a firmware image.
  ~CanTransceiver() = default;

 public:

  /// Queues `f` for transmission, waiting at most `timeout_ns` (0: do not wait)
  /// for room. Errors: kInvalidArgument (len > 8, id beyond 11 / 29 bits,
  /// negative timeout), kTxQueueFull (no room before the deadline: the frame is
  /// dropped and counted), kBusOff, kNetworkDown, kIo.
  Status send(const CanFrame& f, std::int64_t timeout_ns) noexcept {
    if (f.len > 8 || timeout_ns < 0 || f.id > (f.extended ? 0x1FFFFFFFu : 0x7FFu))
      return Status::kInvalidArgument;
    return driver_send(f, timeout_ns);
  }

  /// Takes the next received frame that passes the filters, waiting at most
  /// `timeout_ns` (0: poll). Errors: kInvalidArgument (out null, negative
  /// timeout), kTimeout (none arrived), kNetworkDown, kIo.
  Status receive(CanFrame* out, std::int64_t timeout_ns) noexcept {
    if (out == nullptr || timeout_ns < 0) return Status::kInvalidArgument;
    return driver_receive(out, timeout_ns);
  }

  /// Replaces the acceptance filters by `count` filters (0: accept nothing;
  /// pass one filter with mask 0 to accept everything). Errors:
  /// kInvalidArgument (null with count > 0), kCapacityExceeded (count > kMaxFilters).
  Status set_filters(const CanFilter* filters, std::size_t count) noexcept {
    if (filters == nullptr && count > 0) return Status::kInvalidArgument;
    if (count > kMaxFilters) return Status::kCapacityExceeded;
    return driver_set_filters(filters, count);
  }

  /// The controller's error state as last reported (error frames or netlink).
  BusState bus_state() noexcept { return driver_bus_state(); }

 private:
  virtual Status driver_send(const CanFrame& f, std::int64_t timeout_ns) noexcept = 0;
  virtual Status driver_receive(CanFrame* out, std::int64_t timeout_ns) noexcept = 0;
  virtual Status driver_set_filters(const CanFilter* filters, std::size_t count) noexcept = 0;
  virtual BusState driver_bus_state() noexcept = 0;
};

inline const char* to_string(BusState s) noexcept {
  switch (s) {
    case BusState::kActive: return "error-active";
    case BusState::kWarning: return "error-warning";
    case BusState::kPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
    case BusState::kDown: return "down";
  }
  return "?";
}

}  // namespace hal
}  // namespace slicegrasp
