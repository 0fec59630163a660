// slicegrasp/hal/clock.hpp — a monotonic time source.
//
// Why it exists: watchdogs, heartbeats and telemetry rates need time, and the
// node logic must not know whether it is a SysTick counter or clock_gettime.
#pragma once
#include <cstdint>
#include <limits>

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

/// `now_ns + timeout_ns` (ns on a Clock's time line), saturated at the largest
/// time: a timeout of INT64_MAX means "no limit" and must not wrap to the past.
/// Preconditions: now_ns >= 0, timeout_ns >= 0.
inline std::int64_t deadline_after(std::int64_t now_ns, std::int64_t timeout_ns) noexcept {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  return timeout_ns > kMax - now_ns ? kMax : now_ns + timeout_ns;
}

}  // namespace hal
}  // namespace slicegrasp
