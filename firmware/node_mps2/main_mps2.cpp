// main_mps2.cpp — the gripper node's firmware logic linked for the Cortex-M
// targets, with stub peripherals behind the HAL, run under QEMU.
//
// Why it exists: issue #6 asks that the node logic the mock gripper runs on
// the host (drivers/node) also links for the microcontroller, without a heap
// or the exception runtime, and that it runs there. The board has no CAN
// controller, motors or encoders under QEMU, so this image puts stubs behind
// the HAL:
//  * ScriptedCan: the host's side of the bus as a fixed script of frames
//    (packed with firmware_proto, E2E included) delivered at given times; every
//    frame the node sends is counted by command;
//  * StubMotor: spool velocity proportional to the commanded current, clamped
//    at the current limit, integrated on the simulated clock;
//  * StubEncoders: fixed raw angles, no flags;
//  * SimClock: advanced 1 ms per node step, so the run is deterministic.
// The script boots the node, enables it, sends host heartbeats every 100 ms
// and a position command of 2 mm on finger 0. After 1 s the image prints what
// the node did (key=value lines) and exits 0 only when the node is ENABLED
// without faults, streamed encoder frames at the configured 1 kHz per finger,
// sent heartbeats at 10 Hz, rejected nothing, and moved finger 0 toward its
// setpoint.
#include <cstddef>
#include <cstdint>

#include "board.hpp"
#include "slicegrasp/node/gripper_node.hpp"
#include "slicegrasp_proto/protocol.h"
#include "text.hpp"

namespace {

using namespace slicegrasp;

constexpr std::uint8_t kNode = 1;
constexpr std::int64_t kStepNs = 1000000;  // 1 kHz node loop
constexpr int kSteps = 1000;               // 1 s

class SimClock final : public hal::Clock {
 public:
  void advance(std::int64_t ns) noexcept { t_ += ns; }

 private:
  std::int64_t driver_now_ns() noexcept override { return t_; }
  std::int64_t t_ = 0;
};

class ScriptedCan final : public hal::CanTransceiver {
 public:
  struct Entry {
    std::int64_t at_ns;
    hal::CanFrame frame;
  };
  explicit ScriptedCan(hal::Clock& clock) noexcept : clock_(clock) {}
  bool add(std::int64_t at_ns, const sgp_frame& f) noexcept {
    if (n_ == kCap) return false;
    Entry& e = script_[n_++];
    e.at_ns = at_ns;
    e.frame.id = f.id;
    e.frame.len = f.len;
    for (std::uint8_t i = 0; i < f.len; ++i) e.frame.data[i] = f.data[i];
    return true;
  }
  std::uint32_t sent(std::uint8_t cmd) const noexcept { return cmd < 32 ? sent_[cmd] : 0; }
  std::uint32_t sent_other() const noexcept { return other_; }
  std::size_t pending() const noexcept { return n_ - next_; }

 private:
  static constexpr std::size_t kCap = 32;
  hal::Status driver_send(const hal::CanFrame& f, std::int64_t) noexcept override {
    std::uint8_t node = 0, cmd = 0;
    if (sgp_split_id(static_cast<std::uint16_t>(f.id), &node, &cmd) != 0 && node == kNode) {
      ++sent_[cmd];
    } else {
      ++other_;
    }
    return hal::Status::kOk;
  }
  hal::Status driver_receive(hal::CanFrame* out, std::int64_t) noexcept override {
    if (next_ == n_ || script_[next_].at_ns > clock_.now_ns()) {
      return hal::Status::kTimeout;
    }
    *out = script_[next_++].frame;
    return hal::Status::kOk;
  }
  hal::Status driver_set_filters(const hal::CanFilter*, std::size_t) noexcept override { return hal::Status::kOk; }
  hal::BusState driver_bus_state() noexcept override { return hal::BusState::kActive; }

  hal::Clock& clock_;
  Entry script_[kCap];
  std::size_t n_ = 0, next_ = 0;
  std::uint32_t sent_[32] = {};
  std::uint32_t other_ = 0;
};

class StubMotor final : public hal::TendonMotor {
 public:
  explicit StubMotor(hal::Clock& clock) noexcept : clock_(clock) {}

 private:
  static constexpr float kLimitA = 2.0f;
  static constexpr float kRadPerSPerA = 20.0f;  // no-load speed per ampere
  hal::Status driver_set_current(float amps) noexcept override {
    integrate();
    current_ = amps > kLimitA ? kLimitA : (amps < -kLimitA ? -kLimitA : amps);
    return hal::Status::kOk;
  }
  hal::Status driver_read(hal::MotorReading* out) noexcept override {
    integrate();
    out->spool_angle_rad = angle_;
    out->spool_velocity_rad_s = current_ * kRadPerSPerA;
    out->current_a = current_;
    out->supply_v = 24.0f;
    return hal::Status::kOk;
  }
  hal::Status driver_disable() noexcept override {
    integrate();
    current_ = 0.0f;
    return hal::Status::kOk;
  }
  float driver_current_limit_a() noexcept override { return kLimitA; }
  float driver_torque_constant() noexcept override { return 0.02f; }
  void integrate() noexcept {
    const std::int64_t now = clock_.now_ns();
    angle_ += current_ * kRadPerSPerA * static_cast<float>(now - last_ns_) * 1e-9f;
    last_ns_ = now;
  }
  hal::Clock& clock_;
  float current_ = 0.0f, angle_ = 0.0f;
  std::int64_t last_ns_ = 0;
};

class StubEncoders final : public hal::JointEncoders {
  hal::Status driver_read(hal::EncoderSample* out) noexcept override {
    for (std::size_t k = 0; k < hal::kEncoderCount; ++k) {
      out->raw[k] = static_cast<std::uint16_t>(1000 + 2000 * k);
      out->flags[k] = 0;
    }
    return hal::Status::kOk;
  }
};

SimClock g_clock;
ScriptedCan g_can(g_clock);
StubMotor g_motor0(g_clock), g_motor1(g_clock);
StubEncoders g_encoders;
char g_text[1024];

// The host's frames: ENABLE at 10 ms, heartbeats every 100 ms, a position
// command of 2 mm on finger 0 at 20 ms. False when one does not pack or fit.
bool write_script() noexcept {
  bool ok = true;
  sgp_frame f;
  sgp_state_cmd enable{0, SGP_STATE_CMD_ENABLE};
  ok = ok && sgp_pack_state_cmd(kNode, &enable, &f) == SGP_OK && g_can.add(10000000, f);
  sgp_tendon_cmd cmd{0, SGP_MODE_POSITION, 0.002f, 0.05f, 20.0f};
  ok = ok && sgp_pack_tendon_cmd(kNode, 0, &cmd, &f) == SGP_OK && g_can.add(20000000, f);
  for (std::uint8_t k = 0; k < 10; ++k) {
    sgp_host_heartbeat hb{static_cast<std::uint8_t>(k & 0x0F), 1};
    ok = ok && sgp_pack_host_heartbeat(kNode, &hb, &f) == SGP_OK &&
         g_can.add(5000000 + 100000000 * static_cast<std::int64_t>(k), f);
  }
  return ok;
}

}  // namespace

int mps2::image_main() {
  onboard::TextBuffer out(g_text, sizeof g_text);
  node::NodeConfig cfg;
  cfg.node_id = kNode;
  node::GripperNode nd(cfg, g_can, g_motor0, g_motor1, g_encoders, g_clock);
  const bool scripted = write_script();
  for (int i = 0; i < kSteps; ++i) {
    nd.step();
    g_clock.advance(kStepNs);
  }
  const node::NodeCounters& c = nd.counters();
  const std::uint32_t enc = g_can.sent(SGP_CMD_ENCODER_F0) + g_can.sent(SGP_CMD_ENCODER_F1);
  const std::uint32_t hb = g_can.sent(SGP_CMD_NODE_HEARTBEAT);
  const float x0 = nd.finger(0).position_m;
  out.key("node_valid").uinteger(nd.valid() ? 1u : 0u).text("\n");
  out.key("node_state").uinteger(static_cast<std::uint32_t>(nd.state())).text("\n");
  out.key("node_faults").uinteger(nd.faults()).text("\n");
  out.key("rx_frames").uinteger(c.rx_frames).text("\n");
  out.key("commands_rejected").uinteger(c.commands_rejected).text("\n");
  out.key("e2e_rejected").uinteger(c.e2e_rejected).text("\n");
  out.key("tx_frames").uinteger(c.tx_frames).text("\n");
  out.key("tx_version").uinteger(g_can.sent(SGP_CMD_VERSION)).text("\n");
  out.key("tx_encoder").uinteger(enc).text("\n");
  out.key("tx_heartbeat").uinteger(hb).text("\n");
  out.key("tx_motor").uinteger(g_can.sent(SGP_CMD_MOTOR_F0) + g_can.sent(SGP_CMD_MOTOR_F1)).text("\n");
  out.key("finger0_position_um").integer(static_cast<std::int64_t>(x0 * 1e6f)).text("\n");
  out.key("stack_used").uinteger(mps2::stack_high_water()).text("\n");
  // The node enabled at 10 ms streams both fingers at 1 kHz (about 2 x 990
  // frames; the boot step sends none) and heartbeats at 10 Hz.
  const bool pass = scripted && nd.valid() && nd.state() == SGP_NODE_ENABLED && nd.faults() == 0 &&
                    c.commands_rejected == 0 && c.e2e_rejected == 0 && g_can.pending() == 0 &&
                    g_can.sent(SGP_CMD_VERSION) == 1 && enc >= 1900 && enc <= 2002 && hb >= 9 &&
                    hb <= 11 && x0 > 0.0005f && x0 < 0.0025f;
  out.key("node_check").text(pass ? "pass" : "FAIL").text("\n");
  mps2::console_write(g_text);
  return pass ? 0 : 1;
}
