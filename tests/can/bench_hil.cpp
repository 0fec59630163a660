// bench_hil.cpp — the HIL benchmark on vcan0: command-to-motion latency,
// sustained encoder streaming, bus load at the default rates.
//
// Prints, each line naming the environment (SLICEGRASP_HIL_ENV: User-Mode
// Linux or native vcan):
//  * latency from a tendon command to the first encoder frame showing motion
//    (>= 2 counts), over 5 closings (min / median / max);
//  * SLICEGRASP_BENCH_STREAM_S seconds (default 60) of streaming at 1 kHz per
//    finger: encoder frames sent by the mock, received by the host, lost, and
//    the socket's kernel drop counter;
//  * bus load at 1 Mbit/s from the frames the node actually sent per second:
//    nominal bits (47 + 8 DLC per standard frame, with interframe space) and
//    worst-case bit stuffing (+ floor((34 + 8 DLC - 1) / 4)).
// Exit status 1 when the load at the configured rates exceeds 50% (worst case),
// when nothing was streamed or the latency was never measured; lost frames are
// reported, not judged (User-Mode Linux cannot carry 1 kHz per finger and a
// reader on one virtual CPU: see docs/can.md for the measured numbers).
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "slicegrasp/drivers/posix_clock.hpp"
#include "slicegrasp/drivers/socketcan.hpp"
#include "slicegrasp/gripper/gripper_client.hpp"
#include "slicegrasp/mock/mock_gripper.hpp"

using namespace slicegrasp;

int main() {
  const char* env = std::getenv("SLICEGRASP_HIL_ENV");
  const std::string where = env ? env : "unknown environment";
  const char* ss = std::getenv("SLICEGRASP_BENCH_STREAM_S");
  const double stream_s = ss ? std::atof(ss) : 60.0;

  mock::MockOptions o;  // default rates: encoders 1 kHz per finger, motor 200 Hz, grasp 50 Hz, heartbeat 10 Hz
  mock::MockGripper m(default_gripper(), o);
  if (m.open() != hal::Status::kOk) {
    std::fprintf(stderr, "bench: cannot open vcan0 for the mock\n");
    return 1;
  }
  std::atomic<bool> stop{false};
  std::thread th([&] { m.run(stop); });

  drivers::SocketCan can;
  drivers::SocketCanOptions so;
  so.interface = "vcan0";
  drivers::MonotonicClock clock;
  if (can.open(so) != hal::Status::kOk) {
    std::fprintf(stderr, "bench: cannot open vcan0 for the host\n");
    stop = true;
    th.join();
    return 1;
  }
  gripper::GripperClient client(default_gripper(), gripper::ClientConfig{}, can, clock);
  int rc = 0;
  if (client.connect(10000000000) != gripper::ClientError::kOk) {
    std::fprintf(stderr, "bench: connect failed\n");
    stop = true;
    th.join();
    return 1;
  }

  // 1. latency: close to mid-travel from open, five times
  std::vector<double> lat;
  const double target[2][2] = {{0.5, 0.0}, {0.5, 0.0}};
  for (int i = 0; i < 5; ++i) {
    gripper::ExecuteResult r;
    if (client.execute(target, 10000000000, &r) != gripper::ClientError::kOk) break;
    if (r.first_motion_latency_s >= 0) lat.push_back(r.first_motion_latency_s * 1e3);
    if (client.open_fingers(10000000000) != gripper::ClientError::kOk) break;
    client.service(200000000);
  }
  std::sort(lat.begin(), lat.end());
  if (lat.empty()) {
    std::printf("[%s] latency tendon command -> first encoder frame showing motion: not measured\n", where.c_str());
    rc = 1;
  } else {
    std::printf("[%s] latency tendon command -> first encoder frame showing motion: min %.2f ms, median %.2f ms, "
                "max %.2f ms (%zu closings)\n",
                where.c_str(), lat.front(), lat[lat.size() / 2], lat.back(), lat.size());
  }

  // 2. sustained streaming
  const mock::InjectionCounters before = m.injection();
  const std::uint64_t rx_before = client.counters().encoder_frames;
  const std::uint64_t drops_before = can.counters().rx_kernel_drops;
  const std::int64_t t0 = clock.now_ns();
  client.service(static_cast<std::int64_t>(stream_s * 1e9));
  const double secs = static_cast<double>(clock.now_ns() - t0) * 1e-9;
  client.service(50000000);  // drain
  const mock::InjectionCounters after = m.injection();
  const std::uint64_t sent = after.sent_by_cmd[SGP_CMD_ENCODER_F0] + after.sent_by_cmd[SGP_CMD_ENCODER_F1] -
                             before.sent_by_cmd[SGP_CMD_ENCODER_F0] - before.sent_by_cmd[SGP_CMD_ENCODER_F1];
  const std::uint64_t got = client.counters().encoder_frames - rx_before;
  const std::uint64_t lost = sent > got ? sent - got : 0;
  std::printf("[%s] encoder streaming %.1f s: sent %llu (%.0f frames/s), received %llu, lost %llu (%.3f%%), "
              "socket drop counter +%llu, mock loop overruns %llu\n",
              where.c_str(), secs, static_cast<unsigned long long>(sent), static_cast<double>(sent) / secs,
              static_cast<unsigned long long>(got), static_cast<unsigned long long>(lost),
              sent ? 100.0 * static_cast<double>(lost) / static_cast<double>(sent) : 0.0,
              static_cast<unsigned long long>(can.counters().rx_kernel_drops - drops_before),
              static_cast<unsigned long long>(after.overruns - before.overruns));
  if (sent == 0 || got == 0) rc = 1;

  // 3. bus load from what the node sent during the stream
  double nominal = 0, worst = 0;
  for (std::uint8_t c = 0; c < SGP_CMD_COUNT; ++c) {
    const double n = static_cast<double>(after.sent_by_cmd[c] - before.sent_by_cmd[c]);
    const int dlc = sgp_cmd_length(c);
    nominal += n * (47 + 8 * dlc);
    worst += n * (47 + 8 * dlc + (34 + 8 * dlc - 1) / 4);
  }
  // plus the host's traffic at its default rates: heartbeat 10 Hz (DLC 3)
  nominal += secs * 10 * (47 + 24);
  worst += secs * 10 * (47 + 24 + (34 + 24 - 1) / 4);
  const double load_nominal = nominal / secs / 1e6 * 100, load_worst = worst / secs / 1e6 * 100;
  std::printf("[%s] bus load at 1 Mbit/s, default rates (encoders 2 x 1 kHz, motor 2 x 200 Hz, grasp 50 Hz, "
              "heartbeats 10 Hz each way): %.1f%% nominal, %.1f%% with worst-case bit stuffing (limit 50%%)\n",
              where.c_str(), load_nominal, load_worst);
  // and from the configured rates alone (what a node that keeps its schedule puts on the bus)
  struct Rate { std::uint8_t cmd; double hz; };
  const Rate rates[] = {{SGP_CMD_ENCODER_F0, 1000}, {SGP_CMD_ENCODER_F1, 1000}, {SGP_CMD_MOTOR_F0, 200},
                        {SGP_CMD_MOTOR_F1, 200},    {SGP_CMD_GRASP, 50},        {SGP_CMD_NODE_HEARTBEAT, 10},
                        {SGP_CMD_HOST_HEARTBEAT, 10}};
  double cfg_nominal = 0, cfg_worst = 0;
  for (const Rate& r : rates) {
    const int dlc = sgp_cmd_length(r.cmd);
    cfg_nominal += r.hz * (47 + 8 * dlc);
    cfg_worst += r.hz * (47 + 8 * dlc + (34 + 8 * dlc - 1) / 4);
  }
  std::printf("[%s] bus load at the configured rates: %.1f%% nominal, %.1f%% worst case (measured rates above "
              "are lower when the machine cannot keep the mock's 1 kHz loop)\n",
              where.c_str(), cfg_nominal / 1e4, cfg_worst / 1e4);
  if (cfg_worst / 1e4 > 50.0) rc = 1;

  stop = true;
  th.join();
  // every frame the mock put on the bus, per id, for a recorder running alongside (scripts/hil-inner.sh)
  const mock::InjectionCounters total = m.injection();
  std::printf("[%s] mock sent by id:", where.c_str());
  for (std::uint8_t c = 0; c < SGP_CMD_COUNT; ++c)
    if (total.sent_by_cmd[c] > 0)
      std::printf(" 0x%03X=%llu", static_cast<unsigned>(sgp_make_id(o.node_id, c)),
                  static_cast<unsigned long long>(total.sent_by_cmd[c]));
  std::printf("\n[%s] mock sample-counter gaps in what it sent: finger0=%llu finger1=%llu\n", where.c_str(),
              static_cast<unsigned long long>(total.sent_sample_gaps[0]),
              static_cast<unsigned long long>(total.sent_sample_gaps[1]));
  return rc;
}
