// slicegrasp-gripper — execute a planned grasp on a gripper node over CAN.
//
//   slicegrasp-gripper --if vcan0 --plan plan.json [--rank 1] [--timeout 10] [--open]
//
// Connects (version check, home, enable), closes the fingers to the plan's
// joint angles, prints the final joint angles, contact and stall per finger and
// the E2E counters (one `key value` per line), then opens the fingers (--open)
// and disables the node. Exit 0 on a settled grasp, 1 on input errors, 2 on
// usage, 3 on a gripper / bus error (a quick stop is sent first).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "io/options.hpp"
#include "slicegrasp/drivers/posix_clock.hpp"
#include "slicegrasp/drivers/socketcan.hpp"
#include "slicegrasp/gripper/gripper_client.hpp"
#include "slicegrasp/gripper/plan_json.hpp"

int main(int argc, char** argv) {
  using namespace slicegrasp;
  CLI::App app{"slicegrasp-gripper: execute a plan's grasp on a gripper over CAN"};
  app.footer("Exit status: 0 a settled grasp, 1 a plan file it cannot read, 2 bad arguments, 3 the bus or the gripper "
             "failed (a quick stop is sent first).");
  std::string ifname = "vcan0", plan_file;
  int rank = 1, node_id = 1;
  double timeout = 10;
  bool open_after = false;
  app.add_option("--if", ifname, "CAN interface")->check(hostio::iface_name())->capture_default_str();
  app.add_option("--node-id", node_id, "node id 1..3")->transform(hostio::whole_in(1, 3, "node id"))->capture_default_str();
  app.add_option("--plan", plan_file, "slicegrasp plan --json file")->required();
  app.add_option("--rank", rank, "grasp rank")
      ->transform(hostio::whole_in(1, 1000000, "grasp rank in the plan"))
      ->capture_default_str();
  // CLI11's PositiveNumber let NaN and inf through
  app.add_option("--timeout", timeout, "seconds for connect and for the grasp")
      ->check(hostio::number_in(0, 1e6, true, "timeout in seconds"))
      ->capture_default_str();
  app.add_flag("--open", open_after, "open the fingers again after reporting");
  std::string joints = "refined";
  app.add_option("--joints", joints,
                 "which joint angles to reach: 'refined' (closed on the mesh; the slice model's when the "
                 "plan has no refined grasp) or 'slice'")
      ->check(CLI::IsMember({"refined", "slice"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  gripper::PlannedGrasp g;
  try {
    g = gripper::load_planned_grasp(plan_file, rank);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slicegrasp-gripper: %s\n", e.what());
    return 1;
  }
  drivers::SocketCan can;
  drivers::SocketCanOptions so;
  so.interface = ifname.c_str();
  if (const hal::Status s = can.open(so); s != hal::Status::kOk) {
    std::fprintf(stderr, "slicegrasp-gripper: cannot open %s: %s\n", ifname.c_str(), hal::to_string(s));
    return 3;
  }
  drivers::MonotonicClock clock;
  gripper::ClientConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(node_id);
  gripper::GripperClient client(default_gripper(), cfg, can, clock);
  const auto ns = static_cast<std::int64_t>(timeout * 1e9);
  gripper::ClientError e = client.connect(ns);
  if (e != gripper::ClientError::kOk) {
    client.quick_stop();
    std::fprintf(stderr, "slicegrasp-gripper: connect: %s: %s (client state %s)\n", gripper::to_string(e),
                 client.failure(), gripper::to_string(client.state()));
    return 3;
  }
  std::printf("node %d protocol %u.%u firmware %u.%u.%u\n", node_id, client.version().protocol_major,
              client.version().protocol_minor, client.version().firmware[0], client.version().firmware[1],
              client.version().firmware[2]);
  gripper::ExecuteResult r;
  const bool refined = joints == "refined" && g.has_refined;
  const double(&target)[2][2] = refined ? g.refined_theta : g.theta;
  std::printf("joints: %s\n", refined ? "refined on the mesh" : "slice model");
  e = client.execute(target, ns, &r);
  if (e != gripper::ClientError::kOk) {
    client.quick_stop();
    std::fprintf(stderr, "slicegrasp-gripper: execute: %s (node faults 0x%04x)\n", gripper::to_string(e),
                 client.node_faults());
    return 3;
  }
  for (int f = 0; f < 2; ++f)
    std::printf("finger%d theta1 %.6f theta2 %.6f planned %.6f %.6f contact %d stalled %d\n", f, r.theta[f][0],
                r.theta[f][1], target[f][0], target[f][1], r.contact[f] ? 1 : 0, r.stalled[f] ? 1 : 0);
  const auto& c = client.counters();
  std::printf("duration_s %.3f\nfirst_motion_latency_s %.4f\nencoder_frames %llu\nencoder_lost %u\n"
              "encoder_wrong_crc %u\nencoder_wrong_sequence %u\n",
              r.duration_s, r.first_motion_latency_s, static_cast<unsigned long long>(c.encoder_frames),
              c.encoder[0].lost + c.encoder[1].lost, c.encoder[0].wrong_crc + c.encoder[1].wrong_crc,
              c.encoder[0].wrong_sequence + c.encoder[1].wrong_sequence);
  if (open_after) client.open_fingers(ns);
  client.disable(500000000);
  return 0;
}
