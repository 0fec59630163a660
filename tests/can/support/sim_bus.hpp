// sim_bus.hpp — an in-memory CAN bus on simulated time, for host tests without vcan.
//
// SimWorld owns a simulated clock, the plant, the node logic (GripperNode) and
// two bus endpoints (node, host). Whenever the host side waits for a frame,
// simulated time advances in 1 ms steps (plant.step, node.step), so a whole
// connect / execute runs deterministically and far faster than real time.
#pragma once
#include <deque>
#include <functional>

#include "slicegrasp/hal/can.hpp"
#include "slicegrasp/hal/clock.hpp"
#include "slicegrasp/mock/plant.hpp"
#include "slicegrasp/node/gripper_node.hpp"

namespace sgtest {

class SimClock final : public slicegrasp::hal::Clock {
 public:
  std::int64_t t = 1000000000;  // starts at 1 s
 private:
  std::int64_t driver_now_ns() noexcept override { return t; }
};

class SimEndpoint final : public slicegrasp::hal::CanTransceiver {
 public:
  std::deque<slicegrasp::hal::CanFrame> inbox;
  SimEndpoint* peer = nullptr;
  std::function<void()> tick;  // advances the world by 1 ms (host side only)
  std::function<bool(slicegrasp::hal::CanFrame&)> on_send;  // false: drop (fault injection)
  SimClock* clock = nullptr;
  std::size_t sent = 0;
  std::function<void()> on_read;  // after each frame read (e.g. time a slow host spends)

 private:
  using Status = slicegrasp::hal::Status;
  Status driver_send(const slicegrasp::hal::CanFrame& f, std::int64_t) noexcept override {
    slicegrasp::hal::CanFrame c = f;
    if (on_send && !on_send(c)) return Status::kOk;
    peer->inbox.push_back(c);
    ++sent;
    return Status::kOk;
  }
  Status driver_receive(slicegrasp::hal::CanFrame* out, std::int64_t timeout_ns) noexcept override {
    const std::int64_t deadline = clock->now_ns() + timeout_ns;
    while (inbox.empty()) {
      if (!tick || clock->now_ns() >= deadline) return Status::kTimeout;
      tick();
    }
    *out = inbox.front();
    inbox.pop_front();
    if (on_read) on_read();
    return Status::kOk;
  }
  Status driver_set_filters(const slicegrasp::hal::CanFilter*, std::size_t) noexcept override {
    return Status::kOk;
  }
  slicegrasp::hal::BusState driver_bus_state() noexcept override {
    return slicegrasp::hal::BusState::kActive;
  }
};

struct SimWorld {
  SimClock clock;
  SimEndpoint node_end, host_end;
  slicegrasp::mock::GripperPlant plant;
  slicegrasp::mock::PlantMotor m0, m1;
  slicegrasp::mock::PlantEncoders enc;
  slicegrasp::node::GripperNode node;
  bool host_heartbeat = true;

  explicit SimWorld(const slicegrasp::GripperModel& g,
                    const slicegrasp::mock::PlantConfig& pc = slicegrasp::mock::PlantConfig{})
      : plant(g, pc), m0(plant, 0), m1(plant, 1), enc(plant),
        node(slicegrasp::node::NodeConfig{1, static_cast<float>(g.tendon.spool_radius)}, node_end, m0,
             m1, enc, clock) {
    node_end.peer = &host_end;
    host_end.peer = &node_end;
    node_end.clock = host_end.clock = &clock;
    host_end.tick = [this] { advance(1000000); };
  }
  /// Advances simulated time in 1 ms steps.
  void advance(std::int64_t ns) {
    for (std::int64_t done = 0; done < ns; done += 1000000) {
      clock.t += 1000000;
      plant.step(0.001);
      node.step();
    }
  }
};

}  // namespace sgtest
