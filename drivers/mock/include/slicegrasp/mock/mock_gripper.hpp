// slicegrasp/mock/mock_gripper.hpp — the mock gripper: node logic + plant on a CAN interface.
//
// Why it exists: the host driver, the tools and the HIL tests need a gripper
// on a (v)can bus. This runs the portable node firmware (GripperNode) over a
// SocketCAN socket against the simulated plant, in real time at 1 kHz, and
// injects faults on request.
//
// Fault injection (FaultOptions), applied between the node and the socket:
//  drop: each frame (either direction) is lost with this probability;
//  delay: every frame the node sends leaves this much later (FIFO);
//  corrupt_crc: each E2E-protected frame the node sends has its CRC byte
//    inverted with this probability (the receiver must see WRONG_CRC);
//  silence_after: from this time on the node sends nothing (it keeps running);
//  bus_off_at: an error frame CAN_ERR_BUSOFF is put on the bus at this time and
//    CAN_ERR_RESTARTED bus_off_duration later; the node sends nothing in between;
//  stuck_encoder / magnet_low: sensor index (finger * 2 + joint) from stuck_at.
// Host-only (std::deque for the delay line); the node logic it runs is not.
#pragma once
#include <atomic>
#include <cstdint>
#include <deque>
#include <random>
#include <string>

#include "slicegrasp/drivers/posix_clock.hpp"
#include "slicegrasp/drivers/socketcan.hpp"
#include "slicegrasp/mock/plant.hpp"
#include "slicegrasp/node/gripper_node.hpp"
#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace mock {

struct FaultOptions {
  double drop = 0.0;            ///< 0..1
  double delay_s = 0.0;         ///< >= 0
  double corrupt_crc = 0.0;     ///< 0..1
  double silence_after_s = -1;  ///< < 0: never
  double bus_off_at_s = -1;     ///< < 0: never
  double bus_off_duration_s = 0.1;
  int stuck_encoder = -1;       ///< 0..3, or -1
  int magnet_low = -1;          ///< 0..3, or -1
  double stuck_at_s = 0.0;
  std::uint64_t seed = 1;
};

struct MockOptions {
  std::string interface = "vcan0";
  std::uint8_t node_id = 1;
  double encoder_rate_hz = 1000;
  double watchdog_s = 0.25;
  FaultOptions faults;
  PlantConfig plant;
};

/// Counts of what the fault injection did (for the tests' independent tallies).
struct InjectionCounters {
  std::uint64_t tx_dropped = 0, rx_dropped = 0, corrupted = 0, delayed = 0, silenced = 0;
  std::uint64_t error_frames = 0, overruns = 0, cycles = 0;
  std::uint64_t sent_by_cmd[SGP_CMD_COUNT] = {};  ///< frames put on the bus, per command (delayed ones when sent)
  std::uint64_t sent_bytes = 0;                   ///< their payload bytes
  /// Encoder frames sent per finger whose sample counter did not follow the previous sent
  /// one by 1: samples the node took but did not send (its loop ran late), so a
  /// recorder's file may show exactly these gaps and no others.
  std::uint64_t sent_sample_gaps[2] = {0, 0};
  std::uint8_t last_sent_sample[2] = {0, 0};
  bool have_sent_sample[2] = {false, false};
};

/// hal::CanTransceiver between the node and the socket, applying FaultOptions.
class FaultyCan final : public hal::CanTransceiver {
 public:
  FaultyCan(drivers::SocketCan& inner, hal::Clock& clock, const FaultOptions& f);
  void set_start(std::int64_t t0_ns) { t0_ = t0_ns; }
  /// Releases delayed frames that are due, puts scheduled error frames on the bus.
  void pump();
  const InjectionCounters& counters() const { return c_; }
  InjectionCounters& counters() { return c_; }

 private:
  hal::Status driver_send(const hal::CanFrame& f, std::int64_t timeout_ns) noexcept override;
  hal::Status driver_receive(hal::CanFrame* out, std::int64_t timeout_ns) noexcept override;
  hal::Status driver_set_filters(const hal::CanFilter* filters, std::size_t count) noexcept override {
    return inner_.set_filters(filters, count);
  }
  hal::BusState driver_bus_state() noexcept override { return inner_.bus_state(); }
  bool chance(double p) { return p > 0 && u_(rng_) < p; }
  bool silent();  // --silence-after has passed, or the bus is off
  hal::Status put_on_bus(const hal::CanFrame& out, std::int64_t timeout_ns);  // sends and counts
  double elapsed() { return static_cast<double>(clock_.now_ns() - t0_) * 1e-9; }

  drivers::SocketCan& inner_;
  hal::Clock& clock_;
  FaultOptions f_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::deque<std::pair<std::int64_t, hal::CanFrame>> delayed_;
  std::int64_t t0_ = 0;
  int bus_off_phase_ = 0;  // 0 before, 1 off, 2 restarted
  InjectionCounters c_;
};

class MockGripper {
 public:
  MockGripper(const GripperModel& g, const MockOptions& o);
  /// Opens the socket. Errors as drivers::SocketCan::open().
  hal::Status open();
  /// Places the object (see GripperPlant::set_object).
  bool set_object(const double* xyz, std::size_t count, const Pose& pose) {
    return plant_.set_object(xyz, count, pose);
  }
  /// Runs the 1 kHz loop until `stop` is true or `duration_s` (> 0) has passed.
  void run(const std::atomic<bool>& stop, double duration_s = 0);

  const node::GripperNode& node() const { return node_; }
  GripperPlant& plant() { return plant_; }
  const InjectionCounters& injection() const { return faulty_.counters(); }
  const drivers::SocketCanCounters& socket_counters() const { return can_.counters(); }

 private:
  MockOptions opt_;
  drivers::MonotonicClock clock_;
  drivers::SocketCan can_;
  FaultyCan faulty_;
  GripperPlant plant_;
  PlantMotor m0_, m1_;
  PlantEncoders enc_;
  node::GripperNode node_;
};

}  // namespace mock
}  // namespace slicegrasp
