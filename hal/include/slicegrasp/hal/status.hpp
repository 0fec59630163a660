// slicegrasp/hal/status.hpp — the error values every HAL call returns.
//
// Why it exists: HAL code runs in firmware built with -fno-exceptions; a failed
// bus write or sensor read is a value the caller must look at, never a throw.
#pragma once
#include <cstdint>

namespace slicegrasp {
namespace hal {

enum class Status : std::int8_t {
  kOk = 0,
  kTimeout = -1,            ///< nothing arrived / could be sent within the timeout
  kInvalidArgument = -2,    ///< a precondition of the call was violated (checked, nothing done)
  kCapacityExceeded = -3,   ///< more items than the implementation can hold (e.g. filters)
  kBusOff = -4,             ///< the CAN controller is bus-off: no frame can be sent
  kNetworkDown = -5,        ///< the interface is down or gone; the driver keeps trying to reconnect
  kTxQueueFull = -6,        ///< the transmit queue stayed full until the deadline (frame dropped)
  kIo = -7,                 ///< any other device / operating-system error
  kNotReady = -8            ///< the device has not been opened / initialised
};

/// Short lower-case name, e.g. "timeout".
inline const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kTimeout: return "timeout";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kBusOff: return "bus off";
    case Status::kNetworkDown: return "network down";
    case Status::kTxQueueFull: return "tx queue full";
    case Status::kIo: return "i/o error";
    case Status::kNotReady: return "not ready";
  }
  return "?";
}

}  // namespace hal
}  // namespace slicegrasp
