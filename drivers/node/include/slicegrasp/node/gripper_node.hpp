// slicegrasp/node/gripper_node.hpp — the gripper node's firmware logic, portable.
//
// Why it exists: the real node (a Cortex-M with a CAN peripheral, two motor
// drivers and four magnetic encoders) and the mock gripper run this same code;
// only the HAL objects behind it differ. No heap, no exceptions, no RTTI, no
// OS calls: it builds for a microcontroller unchanged.
//
// What it does, each time step() is called (call it at >= 1 kHz):
//  * drains the CAN receive queue (non-blocking) and executes every frame of its
//    node id: state commands, tendon commands, host heartbeats, parameter reads
//    and writes, version requests. E2E-protected frames go through one receiver
//    per command; only OK / OK_SOME_LOST frames are executed, the rest are
//    rejected and counted (heartbeat field `rejected`, `last_reject`);
//  * runs the node state machine (docs/can.md):
//        BOOT --(VERSION sent)--> DISABLED --ENABLE--> ENABLED --QUICK_STOP--> QUICK_STOP
//        ENABLED/QUICK_STOP --DISABLE--> DISABLED;  any --fault--> FAULT
//        FAULT --FAULT_RESET (no cause left)--> DISABLED;  any --REBOOT--> BOOT
//        HOME only in DISABLED; parameter writes only in DISABLED or BOOT.
//    Faults stay latched until FAULT_RESET, through REBOOT too: BOOT with a
//    latched fault goes to FAULT, not DISABLED, and ENABLE is refused (wrong
//    state) while any fault is latched. FAULT_RESET is refused with
//    SGP_REJECT_FAULT_ACTIVE while the cause of a latched fault persists in the
//    latest readings: for an encoder fault a flag (parity, magnet, stale) on
//    that finger's sensors or a failed encoder read, for the motor fault a
//    failed or non-finite motor reading or a refused current;
//    ENABLE puts both fingers in IDLE with setpoint 0 (no kick from a stale command);
//  * the command watchdog: in ENABLED and QUICK_STOP, when neither an accepted
//    tendon command nor an accepted host heartbeat arrived for the watchdog time
//    (parameter 1, default 0.25 s), both motors get 0 A and the node latches
//    SGP_FAULT_WATCHDOG and enters FAULT (EMCY 0x8130 sent);
//  * the tendon loops, per finger, on the tendon displacement x = r_spool *
//    (spool angle - home angle): POSITION: v* = kp (x* - x) clipped to the max
//    velocity; VELOCITY: v* = setpoint clipped; then a PI velocity loop gives the
//    current, clipped to min(motor limit, max tension * r_spool / kt); TENSION:
//    i = T* r_spool / kt, but the velocity is limited by the same max velocity;
//  * encoder streaming at the configured rate (default 1 kHz per finger), motor
//    telemetry (200 Hz), grasp state (50 Hz), heartbeat (10 Hz); an encoder whose
//    parity / magnet / stale flag is set for N reads in a row latches a fault
//    (N: parameter 14). A failed encoder read repeats the last angles with the
//    STALE flag set and counts as a bad read of all four sensors;
//  * a motor whose read fails or returns NaN / inf, or whose driver refuses a
//    current command, gets 0 A and latches SGP_FAULT_MOTOR (EMCY sent); when
//    its driver refuses 0 A too, the motor's disable() path unpowers it. Every
//    place the node unpowers a motor (leaving ENABLED, a fault) does the same.
//
// Memory: one GripperNode object, about 700 bytes; no other storage.
// Not thread-safe: one thread calls step().
#pragma once
#include <cstdint>

#include "slicegrasp/hal/can.hpp"
#include "slicegrasp/hal/clock.hpp"
#include "slicegrasp/hal/encoder.hpp"
#include "slicegrasp/hal/motor.hpp"
#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace node {

/// Fixed properties of the node (not parameters: they do not change at run time).
struct NodeConfig {
  std::uint8_t node_id = 1;                 ///< 1..3
  float spool_radius_m = 0.006f;            ///< tendon spool radius, m (> 0)
  std::uint8_t firmware[3] = {0, 1, 0};
  std::uint8_t hardware = 1;
  float velocity_kp_a_per_mps = 5.0f;       ///< velocity loop P gain, A per m/s of tendon
  float velocity_ki_a_per_m = 500.0f;       ///< velocity loop I gain, A per m of tendon
  float moving_threshold_mps = 0.0005f;     ///< |v| above this counts as moving
  float stall_current_fraction = 0.9f;      ///< |i| >= this * current limit and not moving: stalled
  std::int64_t settle_ns = 60000000;        ///< a finger must be still this long to be "stopped"
};

/// Run-time parameters (protocol parameter indices 1..14; see protocol.h).
struct NodeParams {
  float watchdog_s = 0.25f;
  float encoder_rate_hz = 1000.0f;
  float motor_rate_hz = 200.0f;
  float heartbeat_rate_hz = 10.0f;
  float max_tension_n = 40.0f;
  float max_velocity_mps = 0.1f;
  float position_kp_per_s = 40.0f;
  float position_tol_m = 2e-5f;
  std::uint16_t zero_raw[4] = {0, 0, 0, 0};
  float e2e_max_delta = 3.0f;
  float encoder_fault_reads = 10.0f;
};

/// Monotonic counters (never reset except by REBOOT for the E2E receivers).
struct NodeCounters {
  std::uint32_t rx_frames = 0;        ///< frames received with this node's ids
  std::uint32_t rx_other = 0;         ///< frames for other ids (ignored)
  std::uint32_t rx_decode_errors = 0; ///< length / range errors
  std::uint32_t e2e_rejected = 0;     ///< wrong CRC, repeated, wrong sequence
  std::uint32_t e2e_lost = 0;         ///< frames inferred lost from alive counters
  std::uint32_t commands_rejected = 0;
  std::uint32_t tx_frames = 0;
  std::uint32_t tx_failed = 0;        ///< send() returned an error (frame dropped)
  std::uint32_t watchdog_trips = 0;
  std::uint32_t encoder_bad_reads = 0;     ///< sensor readings with a PARITY / MAGNET / STALE flag
  std::uint32_t encoder_read_failures = 0; ///< reads the encoder driver failed (angles repeated, STALE)
  std::uint32_t control_cycles = 0;
};

/// What one finger is doing (for tests and the mock's log).
struct FingerStatus {
  std::uint8_t mode = SGP_MODE_IDLE;
  float setpoint = 0.0f;
  float position_m = 0.0f;
  float velocity_mps = 0.0f;
  float current_a = 0.0f;
  std::uint8_t grasp = SGP_GRASP_AT_TARGET;
  bool stalled = false;
};

class GripperNode {
 public:
  /// All references must outlive the node. Precondition: config.node_id in 1..3
  /// and spool_radius_m > 0, else valid() is false and step() does nothing.
  GripperNode(const NodeConfig& config, hal::CanTransceiver& can, hal::TendonMotor& motor0,
              hal::TendonMotor& motor1, hal::JointEncoders& encoders, hal::Clock& clock) noexcept;

  bool valid() const noexcept { return valid_; }
  /// One pass: receive, state machine, control, telemetry. O(frames received).
  void step() noexcept;

  sgp_node_state state() const noexcept { return static_cast<sgp_node_state>(state_); }
  std::uint16_t faults() const noexcept { return faults_; }
  const NodeCounters& counters() const noexcept { return counters_; }
  const NodeParams& params() const noexcept { return params_; }
  const FingerStatus& finger(int f) const noexcept { return finger_[f & 1]; }
  /// Sets a parameter as a PARAM_WRITE would (same ranges and state rules);
  /// returns an sgp_param_status. For the node's own start-up configuration.
  std::uint8_t set_parameter(std::uint16_t index, float value) noexcept { return set_param(index, value); }

 private:
  struct Finger {
    std::uint8_t mode = SGP_MODE_IDLE;
    float setpoint = 0.0f, max_velocity = 0.0f, max_tension = 0.0f;
    float integral = 0.0f;
    float home_angle = 0.0f;
    std::int64_t last_moving_ns = 0, command_ns = 0;
    std::uint16_t bad_reads[2] = {0, 0};
  };

  void enter(std::uint8_t state, std::uint8_t boot_reason) noexcept;
  void handle(const hal::CanFrame& f) noexcept;
  void handle_state(const sgp_frame& f) noexcept;
  void handle_tendon(const sgp_frame& f) noexcept;
  void handle_param_write(const sgp_frame& f) noexcept;
  void handle_param_read(const sgp_frame& f) noexcept;
  void reject(std::uint8_t reason) noexcept;
  void raise_fault(std::uint16_t bit, std::uint16_t emcy, std::uint8_t errreg, std::uint8_t source,
                   std::uint16_t detail) noexcept;
  void control(std::int64_t now, float dt) noexcept;
  void unpower(int k) noexcept;  // 0 A; the driver's disable() when it refuses that
  void telemetry(std::int64_t now) noexcept;
  void send(const sgp_frame& f) noexcept;
  void send_version(std::uint8_t reason) noexcept;
  void send_param(std::uint16_t index, std::uint8_t status) noexcept;
  bool param_value(std::uint16_t index, float* value) const noexcept;
  std::uint8_t set_param(std::uint16_t index, float value) noexcept;
  float current_limit(int f) noexcept;
  bool cause_persists() const noexcept;
  sgp_e2e_receiver* receiver(std::uint8_t cmd) noexcept;

  NodeConfig cfg_;
  hal::CanTransceiver& can_;
  hal::TendonMotor* motor_[2];
  hal::JointEncoders& enc_;
  hal::Clock& clock_;
  bool valid_ = false;
  std::uint8_t state_ = SGP_NODE_BOOT;
  std::uint8_t boot_reason_ = SGP_BOOT_POWER_ON;
  std::uint16_t faults_ = 0;
  std::uint8_t rejected_ = 0, last_reject_ = SGP_REJECT_NONE;
  NodeParams params_;
  NodeCounters counters_;
  Finger fingers_[2];
  FingerStatus finger_[2];
  hal::EncoderSample last_sample_;
  hal::MotorReading reading_[2];
  bool encoder_read_ok_ = true, motor_read_ok_[2] = {true, true};  // the latest control cycle's reads
  std::uint8_t sample_counter_ = 0;
  std::int64_t last_valid_rx_ns_ = 0, last_control_ns_ = 0, quick_stop_ns_ = 0;
  std::int64_t next_encoder_ns_ = 0, next_motor_ns_ = 0, next_heartbeat_ns_ = 0, next_grasp_ns_ = 0;
  // E2E: receivers for STATE, TENDON_F0, TENDON_F1, HOST_HEARTBEAT, PARAM_WRITE, PARAM_READ
  sgp_e2e_receiver rx_[6];
  // senders for ENCODER_F0/F1, GRASP, NODE_HEARTBEAT, FAULT
  sgp_e2e_sender tx_enc_[2] = {{0}, {0}}, tx_grasp_ = {0}, tx_hb_ = {0}, tx_fault_ = {0};
};

}  // namespace node
}  // namespace slicegrasp
