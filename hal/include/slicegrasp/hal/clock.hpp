// slicegrasp/hal/clock.hpp — a monotonic time source.
//
// Why it exists: watchdogs, heartbeats and telemetry rates need time, and the
// node logic must not know whether it is a SysTick counter or clock_gettime.
#pragma once
#include <cstdint>

namespace slicegrasp {
namespace hal {

/// Monotonic clock. now_ns() never decreases; its origin is arbitrary (boot).
/// Resolution: implementation-defined, at least 1 ms (state it in the driver).
class Clock {
 protected:
  /// Not virtual: implementations are never deleted through the interface, so
  /// no deleting destructor (and no operator delete) reaches a firmware image.
  ~Clock() = default;

 public:
  /// Nanoseconds since an arbitrary origin; wraps after 292 years.
  std::int64_t now_ns() noexcept { return driver_now_ns(); }

 private:
  virtual std::int64_t driver_now_ns() noexcept = 0;
};

}  // namespace hal
}  // namespace slicegrasp
