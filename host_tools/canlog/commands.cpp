// canlog/commands.cpp — CLI11 wiring of log / decode / replay / ctl, and `ctl` itself.
#include "commands.hpp"

#include <CLI/CLI.hpp>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <net/if.h>

#include "io/options.hpp"
#include "io/shown.hpp"
#include "offline.hpp"
#include "recorder.hpp"
#include "slicegrasp/drivers/posix_clock.hpp"
#include "slicegrasp/drivers/socketcan.hpp"
#include "slicegrasp/gripper/gripper_client.hpp"
#include "slicegrasp/gripper/plan_json.hpp"

namespace slicegrasp {
namespace cli {
namespace {

static_assert(hostio::kMaxInterfaceName == canlog::kMaxIfaceLen, "one interface-name limit");
using hostio::iface_name;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

/// A transceiver between GripperClient and SocketCan that remembers the last
/// MOTOR frame per finger (the client counts them but keeps no current).
class MotorTap final : public hal::CanTransceiver {
 public:
  MotorTap(drivers::SocketCan& inner, std::uint8_t node) : inner_(inner), node_(node) {}
  bool have[2] = {false, false};
  sgp_motor motor[2] = {};

 private:
  hal::Status driver_send(const hal::CanFrame& f, std::int64_t t) noexcept override { return inner_.send(f, t); }
  hal::Status driver_receive(hal::CanFrame* out, std::int64_t t) noexcept override {
    const hal::Status s = inner_.receive(out, t);
    std::uint8_t node = 0, cmd = 0;
    if (s == hal::Status::kOk && !out->extended && sgp_split_id(static_cast<std::uint16_t>(out->id), &node, &cmd) &&
        node == node_ && (cmd == SGP_CMD_MOTOR_F0 || cmd == SGP_CMD_MOTOR_F1)) {
      sgp_frame f{};
      f.id = static_cast<std::uint16_t>(out->id);
      f.len = out->len;
      for (int i = 0; i < 8; ++i) f.data[i] = out->data[i];
      std::uint8_t finger = 0;
      sgp_motor m{};
      if (sgp_unpack_motor(&f, &finger, &m) == SGP_OK) {
        have[finger] = true;
        motor[finger] = m;
      }
    }
    return s;
  }
  hal::Status driver_set_filters(const hal::CanFilter* f, std::size_t n) noexcept override {
    return inner_.set_filters(f, n);
  }
  hal::BusState driver_bus_state() noexcept override { return inner_.bus_state(); }
  drivers::SocketCan& inner_;
  std::uint8_t node_;
};

const char* node_state_name(std::uint8_t s) {
  switch (s) {
    case SGP_NODE_BOOT: return "BOOT";
    case SGP_NODE_DISABLED: return "DISABLED";
    case SGP_NODE_ENABLED: return "ENABLED";
    case SGP_NODE_QUICK_STOP: return "QUICK_STOP";
    case SGP_NODE_FAULT: return "FAULT";
    default: return "?";
  }
}

std::string fault_names(std::uint16_t f) {
  static const char* const names[] = {"watchdog", "encoder_f0", "encoder_f1", "overcurrent",
                                      "e2e",      "overtemp",   "undervoltage", "motor"};
  std::string s;
  for (int i = 0; i < 8; ++i)
    if (f & (1u << i)) s += (s.empty() ? "" : ",") + std::string(names[i]);
  return s.empty() ? "none" : s;
}

struct CtlArgs {
  std::string iface, command, plan;
  int node_id = 1, rank = 1;
  double timeout = 10, duration = 0;
  bool hold = false, watch = false;
};

void print_status(const gripper::GripperClient& c, const MotorTap& tap, const CtlArgs& a, bool clear) {
  if (clear) std::printf("\033[H\033[2J");
  const std::int64_t age = c.node_heartbeat_age_ns();
  std::printf("slicegrasp ctl %s node %d  client %s\n", a.iface.c_str(), a.node_id, gripper::to_string(c.state()));
  if (age < 0) {
    std::printf("node: no heartbeat seen\n");
  } else {
    std::printf("node state %s  faults 0x%04x (%s)  last EMCY 0x%04x  heartbeat age %.0f ms\n",
                node_state_name(c.node_state()), c.node_faults(), fault_names(c.node_faults()).c_str(),
                c.last_fault_code(), static_cast<double>(age) * 1e-6);
  }
  const bool homed = c.state() == gripper::ClientState::kReady || c.state() == gripper::ClientState::kExecuting;
  for (int f = 0; f < 2; ++f) {
    std::printf("finger %d", f);
    for (int j = 0; j < 2; ++j) {
      std::printf("  %s raw %5u", j == 0 ? "proximal" : "distal", static_cast<unsigned>(c.raw(f, j)));
      if (homed) std::printf(" = %+.4f rad", c.joint(f, j));
    }
    if (tap.have[f])
      std::printf("  current %+.3f A  tendon %+.3f mm  %.0f degC  %.1f V", static_cast<double>(tap.motor[f].current_a),
                  static_cast<double>(tap.motor[f].position_m) * 1e3, static_cast<double>(tap.motor[f].temperature_c),
                  static_cast<double>(tap.motor[f].supply_v));
    std::printf("\n");
  }
  const auto& k = c.counters();
  std::printf("frames: encoder %" PRIu64 " motor %" PRIu64 " fault %" PRIu64 "  e2e lost %u wrong crc %u\n",
              k.encoder_frames, k.motor_frames, k.fault_frames, k.encoder[0].lost + k.encoder[1].lost,
              k.encoder[0].wrong_crc + k.encoder[1].wrong_crc);
  std::fflush(stdout);
}

int run_ctl(const CtlArgs& a) {
  gripper::PlannedGrasp plan;
  if (a.command == "execute") {
    if (a.plan.empty()) {
      std::fprintf(stderr, "slicegrasp ctl: error: execute needs a PLAN.json (slicegrasp plan --json)\n");
      return 2;
    }
    try {
      plan = gripper::load_planned_grasp(a.plan, a.rank);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "slicegrasp ctl: error: %s\n", e.what());
      return 2;
    }
    // Checked before the bus is touched: execute() would refuse these only
    // after connect, home and enable (and then send a quick stop).
    const FingerModel& fm = default_gripper().finger;
    for (int f = 0; f < 2; ++f) {
      for (int j = 0; j < 2; ++j) {
        const JointLimits& lim = j == 0 ? fm.proximal_limits : fm.distal_limits;
        const double t = plan.theta[f][j];
        if (!lim.contains(t)) {
          std::fprintf(stderr,
                       "slicegrasp ctl: error: %s: grasp %d: finger %d %s joint %g rad is outside the gripper's "
                       "limits [%g, %g] rad\n",
                       a.plan.c_str(), a.rank, f, j == 0 ? "proximal" : "distal", t, static_cast<double>(lim.lo),
                       static_cast<double>(lim.hi));
          return 2;
        }
      }
    }
    if (!plan.found)
      std::fprintf(stderr, "slicegrasp ctl: warning: %s: grasp %d was not found by the planner (below the epsilon "
                   "threshold or not force closure)\n", a.plan.c_str(), a.rank);
  } else if (!a.plan.empty()) {
    std::fprintf(stderr, "slicegrasp ctl: error: only 'execute' takes a plan file, not '%s'\n", a.command.c_str());
    return 2;
  }
  drivers::SocketCan can;
  drivers::SocketCanOptions so;
  so.interface = a.iface.c_str();
  if (const hal::Status s = can.open(so); s != hal::Status::kOk) {
    // the driver reports a missing interface as down (it may appear later); ctl says which
    const bool missing = s == hal::Status::kNetworkDown && if_nametoindex(a.iface.c_str()) == 0;
    std::fprintf(stderr, "slicegrasp ctl: error: cannot open %s: %s\n", a.iface.c_str(),
                 missing ? "no such network interface" : hal::to_string(s));
    return 1;
  }
  install_stop_handlers();
  MotorTap tap(can, static_cast<std::uint8_t>(a.node_id));
  drivers::MonotonicClock clock;
  gripper::ClientConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(a.node_id);
  // an interactive tool on a possibly loaded host: more patience per request than the
  // library's defaults (3 x 0.3 s), still bounded by --timeout
  cfg.retries = 5;
  cfg.request_timeout_ns = 500000000;
  gripper::GripperClient client(default_gripper(), cfg, tap, clock);
  const auto ns = static_cast<std::int64_t>(a.timeout * 1e9);
  auto fail = [&](const char* what, gripper::ClientError e) {
    client.quick_stop();
    std::fprintf(stderr, "slicegrasp ctl: error: %s: %s (%s; node state %s, faults 0x%04x); quick stop sent\n", what,
                 gripper::to_string(e), client.failure(), node_state_name(client.node_state()), client.node_faults());
    return 1;
  };
  const std::string& cmd = a.command;
  if (cmd == "stop") {
    client.quick_stop();
    std::printf("quick stop sent to node %d on %s\n", a.node_id, a.iface.c_str());
    return 0;
  }
  if (cmd == "status") {
    const std::int64_t t0 = clock.now_ns();
    client.service(500000000);
    if (!a.watch) {
      print_status(client, tap, a, false);
      return client.node_heartbeat_age_ns() < 0 ? 1 : 0;
    }
    do {  // at least one view, however short --duration is
      print_status(client, tap, a, true);
      client.service(200000000);
    } while (!g_stop.load() && (a.duration <= 0 || static_cast<double>(clock.now_ns() - t0) * 1e-9 < a.duration));
    return client.node_heartbeat_age_ns() < 0 ? 1 : 0;  // as plain status: 1 when no node answered
  }
  if (cmd == "disable") {
    const gripper::ClientError e = client.disable(ns);
    if (e != gripper::ClientError::kOk) return fail("disable", e);
    std::printf("node %d DISABLED\n", a.node_id);
    return 0;
  }
  // enable, home, open, close, execute: discover, check version, home, enable
  gripper::ClientError e = client.connect(ns);
  if (e != gripper::ClientError::kOk) return fail("connect", e);
  std::printf("node %d protocol %u.%u firmware %u.%u.%u: homed and enabled\n", a.node_id,
              client.version().protocol_major, client.version().protocol_minor, client.version().firmware[0],
              client.version().firmware[1], client.version().firmware[2]);
  if (cmd == "open") {
    if ((e = client.open_fingers(ns)) != gripper::ClientError::kOk) return fail("open", e);
  } else if (cmd == "close" || cmd == "execute") {
    const FingerModel& fm = default_gripper().finger;
    double theta[2][2];
    for (int f = 0; f < 2; ++f) {
      theta[f][0] = cmd == "close" ? static_cast<double>(fm.proximal_limits.hi) : plan.theta[f][0];
      theta[f][1] = cmd == "close" ? static_cast<double>(fm.distal_limits.hi) : plan.theta[f][1];
    }
    gripper::ExecuteResult r;
    if ((e = client.execute(theta, ns, &r)) != gripper::ClientError::kOk) return fail(cmd.c_str(), e);
    for (int f = 0; f < 2; ++f)
      std::printf("finger %d: proximal %+.6f rad, distal %+.6f rad, %s%s\n", f, r.theta[f][0], r.theta[f][1],
                  r.contact[f] ? "contact" : "no contact", r.stalled[f] ? ", stalled" : "");
    std::printf("settled in %.3f s\n", r.duration_s);
  }
  if (a.hold || a.watch) {
    const std::int64_t t0 = clock.now_ns();
    while (!g_stop.load() && (a.duration <= 0 || static_cast<double>(clock.now_ns() - t0) * 1e-9 < a.duration)) {
      if (a.watch) print_status(client, tap, a, true);
      e = client.service(200000000);
      if (e == gripper::ClientError::kNodeLost || e == gripper::ClientError::kNodeFault) return fail("hold", e);
    }
  } else if (cmd != "enable" && cmd != "home") {
    print_status(client, tap, a, false);
  }
  if (cmd == "enable" && !a.hold && !a.watch) {
    std::printf("note: the node's watchdog disables it when no host heartbeat follows; use --hold to keep it enabled\n");
  }
  if ((e = client.disable(2000000000)) != gripper::ClientError::kOk) return fail("disable", e);
  std::printf("node %d DISABLED\n", a.node_id);
  return 0;
}

}  // namespace

struct CanTools::Impl {
  CLI::App* log = nullptr;
  CLI::App* decode = nullptr;
  CLI::App* replay = nullptr;
  CLI::App* ctl = nullptr;
  canlog::RecordOptions rec;
  canlog::DecodeOptions dec;
  canlog::ReplayOptions rep;
  CtlArgs ctl_args;
};

CanTools::CanTools(CLI::App& app) : impl_(new Impl) {
  Impl& m = *impl_;
  m.log = app.add_subcommand("log",
                             "Record every CAN frame of IFACE to a candump -l compatible log (kernel timestamps), "
                             "with a sidecar JSON of counts, drops, sample-counter gaps and E2E faults; "
                             "or decode / replay a log (see 'log decode --help', 'log replay --help')");
  m.log->add_option("IFACE", m.rec.iface, "CAN interface to record (e.g. vcan0, can0)")->check(iface_name());
  m.log->add_option("-o,--output", m.rec.log_path,
                    "Log file (default candump-YYYY-MM-DD_HHMMSS.log); the sidecar is its name with .json")
      ->type_name("FILE.log");
  m.log->add_option("--csv", m.rec.csv_path, "Also write the decoded encoder samples as CSV")->type_name("FILE.csv");
  auto* rs = m.log->add_option("--rotate-size", m.rec.rotate_bytes,
                               "Start a new file (STEM_000.log, STEM_001.log, ...) before one exceeds BYTES (>= 4096)")
                 ->transform(hostio::whole_in(4096, 1ull << 50, "rotation size in bytes"))
                 ->type_name("BYTES");
  auto* rt = m.log->add_option("--rotate-time", m.rec.rotate_s, "Start a new file every S seconds of frames")
                 ->check(hostio::number_in(0, 1e9, true, "rotation period in seconds"))
                 ->type_name("S");
  rs->excludes(rt);
  m.log->add_option("--duration", m.rec.duration_s, "Stop after S seconds (default: at SIGINT / SIGTERM)")
      ->check(hostio::number_in(0, 1e9, false, "recording time in seconds; 0: until stopped"))
      ->type_name("S");
  m.log->footer("Exit status: 0 success, 1 runtime failure (socket, write error), 2 bad arguments.");

  m.decode = m.log->add_subcommand("decode", "Decode a recorded log (ours or candump -l's): summary, CSV, SVG plot");
  m.decode->add_option("FILE", m.dec.log_path, "candump -l log file")->required();
  m.decode->add_option("--csv", m.dec.csv_path, "Decoded encoder samples as CSV")->type_name("OUT.csv");
  m.decode->add_option("--plot", m.dec.plot_path, "Joint angles and motor current against time, SVG")
      ->type_name("OUT.svg");
  m.decode->add_option("--json", m.dec.json_path, "The accounting as JSON")->type_name("OUT.json");
  m.decode->footer("Exit status: 0 success, 1 an output cannot be written, 2 malformed or unreadable log.");

  m.replay = m.log->add_subcommand("replay", "Send a recorded log's frames on IFACE with their original timing");
  m.replay->add_option("FILE", m.rep.log_path, "candump -l log file")->required();
  m.replay->add_option("IFACE", m.rep.iface, "CAN interface to send on")->required()->check(iface_name());
  m.replay->add_option("--speed", m.rep.speed, "Time factor: 2 plays twice as fast (default 1)")
      ->check(hostio::number_in(1e-6, 1e9, false, "replay speed factor"))
      ->type_name("X");
  m.replay->footer("Exit status: 0 all frames sent, 1 socket error or dropped frames, 2 bad input.");

  CtlArgs& c = m.ctl_args;
  m.ctl = app.add_subcommand("ctl", "Command a gripper node over CAN with the host driver (GripperClient)");
  m.ctl->add_option("IFACE", c.iface, "CAN interface")->required()->check(iface_name());
  m.ctl->add_option("COMMAND", c.command,
                    "enable (discover, home, enable), disable, home, open, close (to contact or the joint "
                    "limits), stop (quick stop), execute PLAN.json, status")
      ->required()
      ->check(CLI::IsMember({"enable", "disable", "home", "open", "close", "stop", "execute", "status"}));
  m.ctl->add_option("PLAN", c.plan, "slicegrasp plan --json file (execute only)");
  m.ctl->add_option("--node-id", c.node_id, "Node id 1..3 (default 1)")->transform(hostio::whole_in(1, 3, "node id"));
  m.ctl->add_option("--rank", c.rank, "Grasp rank in the plan (default 1)")->transform(hostio::whole_in(1, 1000000, "grasp rank in the plan"));
  m.ctl->add_option("--timeout", c.timeout, "Seconds for connect and for each motion (default 10)")
      ->check(hostio::number_in(0, 1e6, true, "timeout in seconds"));
  m.ctl->add_flag("--hold", c.hold, "Keep the node enabled (host heartbeat) until SIGINT / --duration, then disable");
  m.ctl->add_flag("--watch", c.watch, "Live status view refreshing 5 times a second (implies --hold after a command)");
  m.ctl->add_option("--duration", c.duration, "End --hold / --watch after S seconds")
      ->check(hostio::number_in(0, 1e9, false, "--hold / --watch time in seconds; 0: until stopped"));
  m.ctl->footer(
      "Commands that move the fingers first connect: version check, HOME with the fingers open, ENABLE.\n"
      "Without --hold the node is disabled again when the command is done.\n"
      "Exit status: 0 success, 1 runtime failure (bus, gripper fault or timeout), 2 bad arguments or plan file.");
}

CanTools::~CanTools() { delete impl_; }

bool CanTools::is_command(const std::string& name) { return name == "log" || name == "ctl"; }

bool CanTools::parsed() const { return impl_->log->parsed() || impl_->ctl->parsed(); }

int CanTools::run() {
  Impl& m = *impl_;
  try {
    if (m.decode->parsed()) return canlog::decode(m.dec, stdout, stderr);
    if (m.replay->parsed()) {
      install_stop_handlers();
      return canlog::replay(m.rep, g_stop, stdout, stderr);
    }
    if (m.log->parsed()) {
      if (m.rec.iface.empty()) {
        std::fprintf(stderr, "slicegrasp log: error: IFACE is required (or 'log decode' / 'log replay')\n");
        return 2;
      }
      install_stop_handlers();
      return canlog::record(m.rec, g_stop, stdout, stderr);
    }
    if (m.ctl->parsed()) return run_ctl(m.ctl_args);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "slicegrasp: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slicegrasp: error: %s\n", e.what());
    return 1;
  }
  return 2;
}

}  // namespace cli
}  // namespace slicegrasp
