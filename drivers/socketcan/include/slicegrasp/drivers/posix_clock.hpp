// slicegrasp/drivers/posix_clock.hpp — hal::Clock on CLOCK_MONOTONIC (Linux, host).
#pragma once
#include <time.h>

#include "slicegrasp/hal/clock.hpp"

namespace slicegrasp {
namespace drivers {

/// Nanosecond CLOCK_MONOTONIC; resolution that of the kernel (1 ns nominal).
class MonotonicClock final : public hal::Clock {
 private:
  std::int64_t driver_now_ns() noexcept override {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }
};

}  // namespace drivers
}  // namespace slicegrasp
