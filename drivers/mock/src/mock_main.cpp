// slicegrasp-mock — a simulated gripper node on a CAN interface.
//
//   slicegrasp-mock --if vcan0 [--plan plan.json --rank 1] [--object FILE --scale S]
//                   [--drop 0.1] [--delay-ms 5] [--corrupt-crc 0.2] [--silence-after 2]
//                   [--bus-off-at 1.5] [--stuck-encoder 0] [--magnet-low 1] [--duration 10]
//
// With --plan, the object is the plan's file (or --object) placed at the
// grasp's pose, so the fingers close on the object the planner saw. Runs until
// SIGINT/SIGTERM or --duration; prints the node's counters at the end (stdout,
// one `key value` per line; then the plant's joint angles `plant_theta_fF theta1 theta2`
// and the frames sent per id `sent_id 0xID count`). Exit 0, 1 on a bad input file, 2 on usage, 3 on CAN.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "io/options.hpp"
#include "mesh_io.hpp"
#include "slicegrasp/gripper/plan_json.hpp"
#include "slicegrasp/mock/mock_gripper.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace slicegrasp;
  CLI::App app{"slicegrasp-mock: a simulated tendon gripper node on a CAN interface"};
  app.footer("Exit status: 0 success, 1 a plan or object file it cannot read, 2 bad arguments, 3 the CAN interface "
             "cannot be opened.");
  // Every value is checked at parsing (exit 2): CLI11's Range let NaN through,
  // and the times had no check at all.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kMaxTime = 1e9;  // seconds: 31 years
  mock::MockOptions o;
  std::string plan_file, object_file;
  int rank = 1, node_id = 1;
  double scale = 0, duration = 0;
  app.add_option("--if", o.interface, "CAN interface")->check(hostio::iface_name())->capture_default_str();
  app.add_option("--node-id", node_id, "node id 1..3")->transform(hostio::whole_in(1, 3, "node id"))->capture_default_str();
  app.add_option("--plan", plan_file, "slicegrasp plan --json file: object and pose of a grasp");
  app.add_option("--rank", rank, "grasp rank in the plan file")
      ->transform(hostio::whole_in(1, 1000000, "grasp rank in the plan"))
      ->capture_default_str();
  app.add_option("--object", object_file, "object file (default: the plan's)");
  app.add_option("--scale", scale, "object file units to metres (default: the plan's)")
      ->check(hostio::number_in(0, kInf, false, "object file units to metres; 0: the plan's"));
  app.add_option("--encoder-rate", o.encoder_rate_hz, "encoder frames per finger, Hz")
      ->check(hostio::number_in(1, 1000, false, "encoder frames per finger, Hz"))
      ->capture_default_str();
  app.add_option("--watchdog", o.watchdog_s, "command watchdog, s")
      ->check(hostio::number_in(0.01, 10, false, "command watchdog, seconds"))
      ->capture_default_str();
  app.add_option("--noise", o.plant.noise_probability, "encoder noise probability (+-1 count)")
      ->check(hostio::number_in(0, 1, false, "encoder noise probability"))
      ->capture_default_str();
  app.add_option("--drop", o.faults.drop, "drop this fraction of frames (both directions)")
      ->check(hostio::number_in(0, 1, false, "fraction of frames dropped"));
  double delay_ms = 0;
  app.add_option("--delay-ms", delay_ms, "delay every frame the node sends")
      ->check(hostio::number_in(0, 10000, false, "frame delay, milliseconds"));
  app.add_option("--corrupt-crc", o.faults.corrupt_crc, "corrupt this fraction of E2E CRCs")
      ->check(hostio::number_in(0, 1, false, "fraction of E2E CRCs corrupted"));
  app.add_option("--silence-after", o.faults.silence_after_s, "stop sending after this many s")
      ->check(hostio::number_in(-kMaxTime, kMaxTime, false, "time before the node falls silent, seconds; < 0: never"));
  app.add_option("--bus-off-at", o.faults.bus_off_at_s, "inject a bus-off error frame at this time, s")
      ->check(hostio::number_in(-kMaxTime, kMaxTime, false, "time of the bus-off, seconds; < 0: never"));
  app.add_option("--bus-off-for", o.faults.bus_off_duration_s, "then CAN_ERR_RESTARTED this much later, s")
      ->check(hostio::number_in(0, kMaxTime, false, "bus-off duration, seconds"));
  app.add_option("--stuck-encoder", o.faults.stuck_encoder, "freeze sensor 0..3 (finger*2+joint)")
      ->transform(hostio::whole_in(0, 3, "sensor index, finger * 2 + joint"));
  app.add_option("--magnet-low", o.faults.magnet_low, "flag sensor 0..3 magnet-low")
      ->transform(hostio::whole_in(0, 3, "sensor index, finger * 2 + joint"));
  app.add_option("--fault-at", o.faults.stuck_at_s, "time of --stuck-encoder / --magnet-low, s")
      ->check(hostio::number_in(0, kMaxTime, false, "time of the sensor fault, seconds"));
  app.add_option("--seed", o.faults.seed, "seed of the fault injection and the encoder noise")
      ->transform(hostio::whole_in(0, std::numeric_limits<std::uint64_t>::max(), "seed"));
  app.add_option("--duration", duration, "run this long, s (0: until a signal)")
      ->check(hostio::number_in(0, kMaxTime, false, "run time in seconds; 0: until a signal"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  o.node_id = static_cast<std::uint8_t>(node_id);
  o.faults.delay_s = delay_ms * 1e-3;
  o.plant.seed = o.faults.seed;

  mock::MockGripper mock(default_gripper(), o);
  try {
    if (!plan_file.empty()) {
      const gripper::PlannedGrasp g = gripper::load_planned_grasp(plan_file, rank);
      hostio::LoadOptions lo;
      lo.scale = scale > 0 ? scale : g.scale;
      const hostio::LoadedPoints pts = hostio::load_points(object_file.empty() ? g.object_file : object_file, lo);
      mock.set_object(pts.xyz.data(), pts.count, g.pose);
      std::printf("object %s: %zu points, %zu in the finger slab\n", pts.path.c_str(), pts.count,
                  mock.plant().slab_points());
      for (int f = 0; f < 2; ++f)
        std::printf("finger %d stops: proximal %.6f rad (%s, planned %.6f), distal %.6f rad (%s, planned %.6f)\n", f,
                    mock.plant().stop_angle(f, 0), mock::to_string(mock.plant().stop_reason(f, 0)), g.theta[f][0],
                    mock.plant().stop_angle(f, 1), mock::to_string(mock.plant().stop_reason(f, 1)), g.theta[f][1]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slicegrasp-mock: %s\n", e.what());
    return 1;
  }
  const hal::Status s = mock.open();
  if (s != hal::Status::kOk) {
    std::fprintf(stderr, "slicegrasp-mock: cannot open %s: %s\n", o.interface.c_str(), hal::to_string(s));
    return 3;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("mock gripper node %d on %s\n", node_id, o.interface.c_str());
  std::fflush(stdout);
  mock.run(g_stop, duration);
  const auto& n = mock.node().counters();
  const auto& inj = mock.injection();
  std::printf("state %d\nfaults 0x%04x\nrx_frames %u\nrx_decode_errors %u\ne2e_rejected %u\ncommands_rejected %u\n"
              "tx_frames %u\ntx_failed %u\nwatchdog_trips %u\ncontrol_cycles %u\n"
              "injected_tx_dropped %llu\ninjected_rx_dropped %llu\ninjected_corrupted %llu\ninjected_error_frames %llu\n"
              "loop_overruns %llu\n",
              mock.node().state(), mock.node().faults(), n.rx_frames, n.rx_decode_errors, n.e2e_rejected,
              n.commands_rejected, n.tx_frames, n.tx_failed, n.watchdog_trips, n.control_cycles,
              static_cast<unsigned long long>(inj.tx_dropped), static_cast<unsigned long long>(inj.rx_dropped),
              static_cast<unsigned long long>(inj.corrupted), static_cast<unsigned long long>(inj.error_frames),
              static_cast<unsigned long long>(inj.overruns));
  // what the plant and the bus carried, for independent checks of recorders (tests/can/hil_canlog.sh)
  for (int f = 0; f < 2; ++f)
    std::printf("plant_theta_f%d %.9f %.9f\n", f, mock.plant().joint(f, 0), mock.plant().joint(f, 1));
  std::printf("sent_sample_gaps %llu %llu\n", static_cast<unsigned long long>(inj.sent_sample_gaps[0]),
              static_cast<unsigned long long>(inj.sent_sample_gaps[1]));
  for (std::uint8_t c = 0; c < SGP_CMD_COUNT; ++c)
    if (inj.sent_by_cmd[c] > 0)
      std::printf("sent_id 0x%03X %llu\n", static_cast<unsigned>(sgp_make_id(o.node_id, c)),
                  static_cast<unsigned long long>(inj.sent_by_cmd[c]));
  return 0;
}
