// slicegrasp/tendon.hpp — from a grasp's joint angles to what the gripper node
// is told to do: tendon displacement, motor angle, encoder targets.
//
// Why it exists: the planner's answer is four joint angles; the firmware drives
// one motor per finger that winds a tendon on a spool, and reads 14-bit magnetic
// encoders on the joints. This is the one place the conversion is written down,
// for the host driver (drivers/gripper) and for firmware alike.
//
// Conventions (see gripper.hpp for the joint angles):
//  * Tendon displacement of finger f, m, positive = tendon pulled in (closing):
//      x_f = r1 (theta1 - theta1_open) + r2 (theta2 - theta2_open)
//    measured from the open pose, where the preloaded joint springs hold the
//    finger open and the tendon is at its rest length (taut, zero displacement).
//    The rest length and the spring preload are therefore subtracted by
//    construction: x = 0 is the open finger, whatever the preload. This is the
//    POSITION setpoint of the TENDON command (firmware_proto: 1 um units).
//  * Motor angle, rad: x_f / spool_radius (the spool winds the tendon).
//  * Holding tension, N: the tendon tension at which joint j's spring torque
//      k_j (theta_j - lo_j) + preload_j
//    is balanced by the tendon's torque T r_j; the larger of the two joints'
//    values is the least tension that holds the pose against both springs
//    (without contact). TENSION-mode setpoints start from it.
//  * Encoders: 14 bits, 2 pi / 16384 rad per count, zero_raw[i] is the raw
//    reading at the open pose (what HOME latches, drivers/node), i = 2 f + j
//    (f finger 0/1, j 0 proximal / 1 distal: hal::EncoderSample order). Target
//      raw = (zero_raw + round((theta - theta_open) * 16384 / (2 pi))) mod 16384
//    which inverts the driver's theta = open + wrap(raw - zero_raw) 2 pi / 16384.
//
// Units: metres, radians, newtons, encoder counts. No heap, no exceptions.
#pragma once

#include <cstdint>

#include "slicegrasp/gripper.hpp"

namespace slicegrasp {

constexpr std::uint32_t kEncoderCountsPerRev = 16384;  ///< 14-bit magnetic encoders

/// Zero offsets of the four joint encoders, index 2 f + j.
struct EncoderCalibration {
  std::uint16_t zero_raw[4] = {0, 0, 0, 0};  ///< counts 0..16383 at the open pose
};

struct TendonCommand {
  Real displacement_m[2] = {0, 0};   ///< per finger, m, >= 0 for a closing grasp
  Real motor_rad[2] = {0, 0};        ///< per finger, rad
  Real holding_tension_n[2] = {0, 0};  ///< per finger, N (see above)
  std::uint16_t encoder_counts[4] = {0, 0, 0, 0};  ///< target raw counts, index 2 f + j
};

/// Tendon displacement of one finger, m (the formula above). No checks.
Real tendon_displacement(const GripperModel& g, Real theta1, Real theta2) noexcept;

/// Raw encoder count of angle `theta` for an encoder reading `zero_raw` at
/// `theta_open` (the formula above), for any theta: whole turns wrap (so
/// 1e300 rad is a defined count); a NaN or infinite theta - theta_open gives
/// zero_raw mod kEncoderCountsPerRev.
std::uint16_t encoder_target(Real theta, Real theta_open, std::uint16_t zero_raw) noexcept;

/// The command for joint angles theta[f][j]. Errors: kInvalidArgument when the
/// gripper does not validate, an angle is not finite or lies outside its joint
/// limits, or a zero_raw is >= 16384 (out is then untouched).
Status tendon_command(const GripperModel& g, const Real theta[2][2],
                      const EncoderCalibration& cal, TendonCommand* out) noexcept;

}  // namespace slicegrasp
