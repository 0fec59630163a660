// slicegrasp/hal/encoder.hpp — the four magnetic joint encoders of the gripper.
//
// Why it exists: the node streams raw 14-bit angles with per-sensor flags; the
// driver behind this interface owns the SPI/I2C reads (AS5048A, AS5047P, ...).
#pragma once
#include <cstdint>

#include "slicegrasp/hal/status.hpp"

namespace slicegrasp {
namespace hal {

/// Sensor index: finger * 2 + joint (joint 0 proximal, 1 distal).
constexpr int kEncoderCount = 4;

/// One reading of all four sensors.
struct EncoderSample {
  std::uint16_t raw[kEncoderCount] = {0, 0, 0, 0};   ///< counts 0..16383 (2 pi / 16384 rad each)
  std::uint8_t flags[kEncoderCount] = {0, 0, 0, 0};  ///< SGP_ENC_* bits (parity, magnet low/high, stale)
};

class JointEncoders {
 protected:
  /// Not virtual: implementations are never deleted through the interface, so
  /// no deleting destructor (and no operator delete) reaches a firmware image.
  ~JointEncoders() = default;

 public:
  /// Reads all sensors once. A sensor that failed its read reports its flag
  /// (and its last good angle with the stale flag) instead of failing the call.
  /// Errors: kInvalidArgument (null), kIo (the bus to the sensors failed).
  /// Postcondition on kOk: every raw < 16384, every flags <= 15.
  Status read(EncoderSample* out) noexcept {
    if (out == nullptr) return Status::kInvalidArgument;
    const Status s = driver_read(out);
    if (s != Status::kOk) return s;
    for (int i = 0; i < kEncoderCount; ++i)
      if (out->raw[i] >= 16384u || out->flags[i] > 15u) return Status::kIo;
    return Status::kOk;
  }

 private:
  virtual Status driver_read(EncoderSample* out) noexcept = 0;
};

}  // namespace hal
}  // namespace slicegrasp
