// slicegrasp/hal/motor.hpp — one tendon motor (motor + spool), current-driven.
//
// Why it exists: the node's position / velocity / tension loops run in the node
// logic; the motor driver only has to apply a current and report what it sees.
#pragma once
#include "slicegrasp/hal/status.hpp"

namespace slicegrasp {
namespace hal {

/// What the motor driver measures. Spool angle and rate are positive when the
/// spool winds the tendon in (closes the finger).
struct MotorReading {
  float spool_angle_rad = 0.0f;     ///< multi-turn, since power-up (any origin)
  float spool_velocity_rad_s = 0.0f;
  float current_a = 0.0f;           ///< measured phase/armature current, A (torque-producing)
  float temperature_c = 25.0f;      ///< winding or driver temperature, degC
  float supply_v = 0.0f;            ///< bus voltage, V
};

class TendonMotor {
 protected:
  /// Not virtual: implementations are never deleted through the interface, so
  /// no deleting destructor (and no operator delete) reaches a firmware image.
  ~TendonMotor() = default;

 public:

  /// Commands a current, A. Precondition: finite and |amps| <= current_limit_a(),
  /// else kInvalidArgument and the previous command stays. 0 unpowers the motor.
  Status set_current(float amps) noexcept {
    const float lim = current_limit_a();
    if (!(amps == amps) || amps > lim || amps < -lim) return Status::kInvalidArgument;
    return driver_set_current(amps);
  }
  /// Removes the motor's drive power by a path that does not depend on
  /// set_current() being accepted (a gate driver's enable line, safe torque
  /// off): what the node does when a driver refuses even 0 A. The motor stays
  /// unpowered until the next set_current() the driver accepts. A driver with
  /// no separate path sets 0 A as set_current(0) would. Errors: kIo (the path
  /// failed too: the caller has nothing further to try).
  Status disable() noexcept { return driver_disable(); }
  /// Latest measurement. Errors: kInvalidArgument (null), kIo.
  Status read(MotorReading* out) noexcept {
    if (out == nullptr) return Status::kInvalidArgument;
    return driver_read(out);
  }
  /// Hardware current limit, A (> 0).
  float current_limit_a() noexcept { return driver_current_limit_a(); }
  /// Torque constant, N·m/A (> 0): spool torque = kt * current.
  float torque_constant_nm_per_a() noexcept { return driver_torque_constant(); }

 private:
  virtual Status driver_set_current(float amps) noexcept = 0;
  virtual Status driver_read(MotorReading* out) noexcept = 0;
  virtual Status driver_disable() noexcept = 0;
  virtual float driver_current_limit_a() noexcept = 0;
  virtual float driver_torque_constant() noexcept = 0;
};

}  // namespace hal
}  // namespace slicegrasp
