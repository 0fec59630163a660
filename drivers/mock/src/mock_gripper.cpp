// mock_gripper.cpp — the mock gripper's real-time loop and fault injection.
#include "slicegrasp/mock/mock_gripper.hpp"

#include <linux/can/error.h>
#include <time.h>

#include "slicegrasp_proto/protocol.h"

namespace slicegrasp {
namespace mock {

FaultyCan::FaultyCan(drivers::SocketCan& inner, hal::Clock& clock, const FaultOptions& f)
    : inner_(inner), clock_(clock), f_(f), rng_(f.seed) {}

bool FaultyCan::silent() {
  return (f_.silence_after_s >= 0 && elapsed() >= f_.silence_after_s) || bus_off_phase_ == 1;
}

hal::Status FaultyCan::put_on_bus(const hal::CanFrame& out, std::int64_t timeout_ns) {
  const hal::Status s = inner_.send(out, timeout_ns);
  if (s != hal::Status::kOk) return s;
  std::uint8_t node = 0, cmd = 0;
  if (sgp_split_id(static_cast<std::uint16_t>(out.id), &node, &cmd) && cmd < SGP_CMD_COUNT) ++c_.sent_by_cmd[cmd];
  if ((cmd == SGP_CMD_ENCODER_F0 || cmd == SGP_CMD_ENCODER_F1) && out.len == SGP_LEN_ENCODER) {
    const int k = cmd - SGP_CMD_ENCODER_F0;
    if (c_.have_sent_sample[k] && static_cast<std::uint8_t>(out.data[7] - c_.last_sent_sample[k]) != 1)
      ++c_.sent_sample_gaps[k];
    c_.have_sent_sample[k] = true;
    c_.last_sent_sample[k] = out.data[7];
  }
  c_.sent_bytes += out.len;
  return s;
}

void FaultyCan::pump() {
  const std::int64_t now = delayed_.empty() ? 0 : clock_.now_ns();
  while (!delayed_.empty() && delayed_.front().first <= now) {
    // a frame due while the node is silenced (or bus-off) is lost like any other then
    if (silent()) ++c_.silenced;
    else (void)put_on_bus(delayed_.front().second, 0);  // counted as sent only when it was
    delayed_.pop_front();
  }
  if (f_.bus_off_at_s >= 0) {
    const double t = elapsed();
    std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    if (bus_off_phase_ == 0 && t >= f_.bus_off_at_s) {
      data[6] = 255;  // tx error counter at its top, as a controller reports at bus-off
      if (inner_.send_error_frame(CAN_ERR_BUSOFF, data) == hal::Status::kOk) ++c_.error_frames;
      bus_off_phase_ = 1;
    } else if (bus_off_phase_ == 1 && t >= f_.bus_off_at_s + f_.bus_off_duration_s) {
      if (inner_.send_error_frame(CAN_ERR_RESTARTED, data) == hal::Status::kOk) ++c_.error_frames;
      bus_off_phase_ = 2;
    }
  }
}

hal::Status FaultyCan::driver_send(const hal::CanFrame& f, std::int64_t timeout_ns) noexcept {
  if (silent()) {
    ++c_.silenced;
    return hal::Status::kOk;  // the node believes it sent: that is what silence looks like
  }
  if (chance(f_.drop)) {
    ++c_.tx_dropped;
    return hal::Status::kOk;
  }
  hal::CanFrame out = f;
  std::uint8_t node = 0, cmd = 0, crc_byte = 0;
  if (sgp_split_id(static_cast<std::uint16_t>(f.id), &node, &cmd) &&
      sgp_cmd_e2e_layout(cmd, &crc_byte, nullptr) && chance(f_.corrupt_crc)) {
    out.data[crc_byte] = static_cast<std::uint8_t>(~out.data[crc_byte]);
    ++c_.corrupted;
  }
  if (f_.delay_s > 0) {
    delayed_.emplace_back(clock_.now_ns() + static_cast<std::int64_t>(f_.delay_s * 1e9), out);
    ++c_.delayed;
    return hal::Status::kOk;
  }
  return put_on_bus(out, timeout_ns);
}

hal::Status FaultyCan::driver_receive(hal::CanFrame* out, std::int64_t timeout_ns) noexcept {
  for (;;) {
    const hal::Status s = inner_.receive(out, timeout_ns);
    if (s != hal::Status::kOk) return s;
    if (!chance(f_.drop)) return s;
    ++c_.rx_dropped;
  }
}

MockGripper::MockGripper(const GripperModel& g, const MockOptions& o)
    : opt_(o),
      faulty_(can_, clock_, o.faults),
      plant_(g, o.plant),
      m0_(plant_, 0),
      m1_(plant_, 1),
      enc_(plant_),
      node_(node::NodeConfig{o.node_id, static_cast<float>(g.tendon.spool_radius)}, faulty_, m0_, m1_,
            enc_, clock_) {
  node_.set_parameter(SGP_PARAM_ENCODER_RATE_HZ, static_cast<float>(o.encoder_rate_hz));
  node_.set_parameter(SGP_PARAM_WATCHDOG_S, static_cast<float>(o.watchdog_s));
  if (o.faults.magnet_low >= 0) enc_.magnet_low(o.faults.magnet_low, false);
}

hal::Status MockGripper::open() {
  drivers::SocketCanOptions so;
  so.interface = opt_.interface.c_str();
  return can_.open(so);
}

void MockGripper::run(const std::atomic<bool>& stop, double duration_s) {
  const std::int64_t period = 1000000;  // 1 ms
  const std::int64_t t0 = clock_.now_ns();
  faulty_.set_start(t0);
  std::int64_t next = t0, last = t0;
  bool injected = false;
  while (!stop.load(std::memory_order_relaxed)) {
    const std::int64_t now = clock_.now_ns();
    if (duration_s > 0 && static_cast<double>(now - t0) * 1e-9 >= duration_s) break;
    const double t = static_cast<double>(now - t0) * 1e-9;
    if (!injected && t >= opt_.faults.stuck_at_s) {
      if (opt_.faults.stuck_encoder >= 0) enc_.stick(opt_.faults.stuck_encoder);
      if (opt_.faults.magnet_low >= 0) enc_.magnet_low(opt_.faults.magnet_low, true);
      injected = true;
    }
    const double dt = static_cast<double>(now - last) * 1e-9;
    last = now;
    plant_.step(dt > 0.005 ? 0.005 : dt);  // a stalled loop must not explode the integrator
    node_.step();
    faulty_.pump();
    ++faulty_.counters().cycles;
    next += period;
    if (next < now - 20 * period) {  // far behind (a loaded machine): resynchronise
      ++faulty_.counters().overruns;
      next = now + period;
    }
    timespec ts{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
}

}  // namespace mock
}  // namespace slicegrasp
