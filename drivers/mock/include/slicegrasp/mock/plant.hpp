// slicegrasp/mock/plant.hpp — a simulated two-finger tendon gripper holding an object.
//
// Why it exists: the mock gripper runs the real node logic (gripper_node.hpp)
// against this plant, so every loop, limit and frame is exercised without
// hardware. Host-only code (uses the core's kinematics; allocates only in set_object()).
//
// Model, per finger (units SI; gripper.hpp for frames and joint angles):
//  * motor + spool: J w' = kt i - T r_s - b w, i limited to the motor's current
//    limit, integrated with `substeps` semi-implicit Euler steps per step();
//  * tendon: pulled length l = r_s (phi - phi_0). The underactuated finger as the
//    paper's springs and pulleys (k2 > k1, r1 > r2) make it: the proximal joint
//    takes the tendon first, theta1 = open1 + l / r1, carrying the distal link,
//    until its stop angle; then theta2 = open2 + (l - L1) / r2 until the distal
//    stop; beyond, the tendon stretches (stiffness k_t, damping c_t). Opening
//    runs the same path backwards (the springs keep the tendon taut). Slack
//    tendon (l < 0): no tension, finger open;
//  * tension while moving: the spring torque of the moving joint over its
//    pulley radius, (k (theta - lo) + preload) / r, never less than the
//    proximal phase's final tension;
//  * stop angles, from the object: the object's points in the finger plane's
//    slab (|y| <= max(palm depth, link width) / 2) in the gripper frame of the
//    grasp's pose; the proximal joint sweeps from its open angle until a link
//    (a segment of the finger's real length, as the planner's slice model)
//    first crosses a point, a link reaches the mid-plane x = 0, or the joint
//    reaches its upper limit; then the distal joint likewise. The crossing is
//    found by 1 mrad steps and bisection to 1e-9 rad, independently of the
//    planner's closed form. No object: the joints run to their limits;
//  * encoders: raw = (mount offset + round(theta / (2 pi / 16384)) + noise) mod
//    16384, noise -1 / 0 / +1 count with probability noise_probability.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "slicegrasp/gripper.hpp"
#include "slicegrasp/hal/encoder.hpp"
#include "slicegrasp/hal/motor.hpp"

namespace slicegrasp {
namespace mock {

/// The simulated motor and tendon. Every physical value must be finite and
/// > 0 (the viscous term and the damping may be 0); the plant does not check
/// them, except that substeps below 1 count as 1.
struct PlantConfig {
  double motor_inertia = 2e-6;       ///< kg m^2, rotor + spool
  double torque_constant = 0.02;     ///< N m / A
  double viscous = 2e-5;             ///< N m s / rad
  double current_limit = 10.0;       ///< A
  double tendon_stiffness = 20000;   ///< N / m, once both joints have stopped
  double tendon_damping = 20;        ///< N s / m, likewise
  int substeps = 20;                 ///< integration steps per step(), >= 1 (below 1: 1)
  double noise_probability = 0.2;    ///< per sample and sensor: +-1 count
  std::uint16_t mount_offset[4] = {1234, 15000, 8000, 16000};  ///< raw count at theta = 0
  std::uint64_t seed = 1;
};

/// Why a joint's sweep ended.
enum class StopReason : std::uint8_t { kLimit = 0, kContact = 1, kMidPlane = 2 };
const char* to_string(StopReason r) noexcept;

class GripperPlant {
 public:
  /// Fingers open, tendons slack, no object (stops at the joint limits).
  GripperPlant(const GripperModel& g, const PlantConfig& c) noexcept;

  /// Places the object: `xyz` (3 * count, object frame, m) seen from the grasp
  /// pose `pose` (gripper frame after the advance). Recomputes the stop angles.
  /// Cost O(count * 4000). Precondition: count > 0 and xyz not null, else
  /// the object is cleared (stops at the limits) and false is returned.
  bool set_object(const double* xyz, std::size_t count, const Pose& pose);

  /// Advances dt seconds with the currents last set.
  void step(double dt) noexcept;

  void set_current(int finger, double amps) noexcept;
  double current(int finger) const noexcept { return current_[finger & 1]; }
  double spool_angle(int finger) const noexcept { return phi_[finger & 1]; }
  double spool_velocity(int finger) const noexcept { return omega_[finger & 1]; }
  double tension(int finger) const noexcept { return tension_[finger & 1]; }
  /// Joint angle, rad: finger 0/1, joint 0 proximal / 1 distal.
  double joint(int finger, int j) const noexcept { return theta_[finger & 1][j & 1]; }
  double stop_angle(int finger, int j) const noexcept { return stop_[finger & 1][j & 1]; }
  StopReason stop_reason(int finger, int j) const noexcept { return reason_[finger & 1][j & 1]; }
  std::size_t slab_points() const noexcept { return slab_count_; }
  /// Raw 14-bit count of sensor i (finger * 2 + joint), with noise drawn now.
  std::uint16_t encoder_raw(int i) noexcept;
  const PlantConfig& config() const noexcept { return cfg_; }
  const GripperModel& gripper() const noexcept { return g_; }

 private:
  void compute_stops() noexcept;
  double sweep(int finger, int joint, double from, double to, double other, StopReason* why) const noexcept;
  bool crosses(int finger, int joint, double a, double b, double other) const noexcept;
  void kinematics(int finger, double l, double* t1, double* t2, double* tension, double* stretch) const noexcept;

  GripperModel g_;
  PlantConfig cfg_;
  double phi_[2] = {0, 0}, omega_[2] = {0, 0}, current_[2] = {0, 0}, tension_[2] = {0, 0};
  double theta_[2][2];
  double stop_[2][2];
  StopReason reason_[2][2];
  std::uint64_t rng_;
  // object points in the slab: gripper-frame x and z (filled by set_object only)
  std::vector<double> slab_x_, slab_z_;
  std::size_t slab_count_ = 0;
};

/// hal::TendonMotor of one plant finger.
class PlantMotor final : public hal::TendonMotor {
 public:
  PlantMotor(GripperPlant& p, int finger) noexcept : p_(p), f_(finger) {}
 private:
  hal::Status driver_set_current(float amps) noexcept override;
  hal::Status driver_read(hal::MotorReading* out) noexcept override;
  hal::Status driver_disable() noexcept override;  // the plant's current to 0
  float driver_current_limit_a() noexcept override { return static_cast<float>(p_.config().current_limit); }
  float driver_torque_constant() noexcept override { return static_cast<float>(p_.config().torque_constant); }
  GripperPlant& p_;
  int f_;
};

/// hal::JointEncoders of the plant, with fault injection.
class PlantEncoders final : public hal::JointEncoders {
 public:
  explicit PlantEncoders(GripperPlant& p) noexcept : p_(p) {}
  /// Sensor i reports its current count forever (a frozen reading the node cannot see).
  void stick(int i) noexcept { stuck_[i & 3] = true; }
  /// Sensor i reports the magnet-too-weak flag.
  void magnet_low(int i, bool on) noexcept { magnet_low_[i & 3] = on; }
 private:
  hal::Status driver_read(hal::EncoderSample* out) noexcept override;
  GripperPlant& p_;
  bool stuck_[4] = {false, false, false, false};
  bool magnet_low_[4] = {false, false, false, false};
  bool have_[4] = {false, false, false, false};
  std::uint16_t held_[4] = {0, 0, 0, 0};
};

}  // namespace mock
}  // namespace slicegrasp
