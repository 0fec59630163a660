// test_hil.cpp — hardware-in-the-loop tests: host driver + mock gripper on a real vcan0.
//
// Run by scripts/hil.sh (natively, or inside User-Mode Linux). Each case runs
// the mock gripper (node firmware logic + plant, own SocketCAN socket) in a
// thread and the host GripperClient (own socket) in the test thread. Fails, never
// skips, when vcan0 cannot be opened.
//
// Independent answers: the planner's joint angles (from `slicegrasp plan`'s
// JSON) for the final encoder angles; the fault injector's own tallies for the
// counters the driver reports.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <unistd.h>

#include "mesh_io.hpp"
#include "slicegrasp/drivers/posix_clock.hpp"
#include "slicegrasp/drivers/socketcan.hpp"
#include "slicegrasp/gripper/gripper_client.hpp"
#include "slicegrasp/gripper/plan_json.hpp"
#include "slicegrasp/mock/mock_gripper.hpp"

using namespace slicegrasp;

namespace {

constexpr double kLsb = 2 * 3.14159265358979323846 / 16384;
// Documented tolerance (docs/can.md): quantisation of the home reading and of
// the final reading (0.5 count each), encoder noise at home and at the end
// (1 count each), plus 0.5 count for the tendon loop's settling: 3.5 counts.
constexpr double kAngleTolerance = 3.5 * kLsb;

const char* kIf = "vcan0";

// The plan of the bundled bottle, computed once by the real command line.
const gripper::PlannedGrasp& bottle_plan() {
  static gripper::PlannedGrasp plan = [] {
    const std::string out = "/tmp/slicegrasp-hil-plan-" + std::to_string(::getpid()) + ".json";
    const std::string cmd = std::string("cd '") + SLICEGRASP_SOURCE_DIR + "' && '" + SLICEGRASP_CLI +
                            "' plan data/bottle.obj --json '" + out + "' > /dev/null";
    REQUIRE(std::system(cmd.c_str()) == 0);
    gripper::PlannedGrasp p = gripper::load_planned_grasp(out, 1);
    p.object_file = std::string(SLICEGRASP_SOURCE_DIR) + "/" + p.object_file;
    std::remove(out.c_str());
    return p;
  }();
  return plan;
}

struct MockThread {
  mock::MockGripper mock;
  std::atomic<bool> stop{false};
  std::thread th;
  MockThread(const mock::MockOptions& o, bool with_object) : mock(default_gripper(), o) {
    if (with_object) {
      const auto& p = bottle_plan();
      hostio::LoadOptions lo;
      lo.scale = p.scale;
      const auto pts = hostio::load_points(p.object_file, lo);
      REQUIRE(mock.set_object(pts.xyz.data(), pts.count, p.pose));
    }
    REQUIRE_MESSAGE(mock.open() == hal::Status::kOk, "cannot open " << o.interface << " for the mock");
    th = std::thread([this] { mock.run(stop); });
  }
  ~MockThread() { join(); }
  void join() {
    stop = true;
    if (th.joinable()) th.join();
  }
};

struct Host {
  drivers::SocketCan can;
  drivers::MonotonicClock clock;
  gripper::GripperClient client;
  explicit Host(const gripper::ClientConfig& cfg = gripper::ClientConfig{})
      : client(default_gripper(), cfg, can, clock) {
    drivers::SocketCanOptions so;
    so.interface = kIf;
    REQUIRE_MESSAGE(can.open(so) == hal::Status::kOk, "cannot open vcan0: is this a kernel with vcan?");
  }
};

// A client configuration for a bus on which each frame the node sends is lost
// with probability q (and, when `both_ways`, each frame the host sends too),
// so that by chance, with probability below 1e-10 each: every attempt of a
// given request fails; every node heartbeat of one supervision window is
// lost; and (both ways) every host heartbeat of one window of the node's
// watchdog (`watchdog_s`) is lost. A run has many such windows (about ten a
// second), so this bounds each, not the run. The defaults (3 retries, 0.6 s,
// a host heartbeat every 0.1 s) are for a sound bus: at 10 % loss each way a
// given encoder zero read of connect() fails in 1.3e-3 of the runs (0.19^4),
// one of its four in about 0.5 %, which a CI run met once.
gripper::ClientConfig lossy_config(double q, bool both_ways, double watchdog_s) {
  // the smallest k with p^k < 1e-10
  auto needed = [](double p) { return static_cast<int>(std::floor(std::log(1e-10) / std::log(p))) + 1; };
  gripper::ClientConfig c;
  c.retries = needed(both_ways ? 1 - (1 - q) * (1 - q) : q) - 1;
  // a window of k + 1 periods holds at least k heartbeats
  const int window = needed(q) + 1;
  const double period_s = 1.0 / static_cast<double>(node::NodeParams{}.heartbeat_rate_hz);
  c.node_timeout_ns = static_cast<std::int64_t>(std::llround(window * period_s * 1e9));
  if (both_ways) c.heartbeat_period_ns = static_cast<std::int64_t>(std::llround(watchdog_s / window * 1e9));
  return c;
}

void check_angles(const gripper::ExecuteResult& r, const gripper::PlannedGrasp& p) {
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < 2; ++j) {
      CAPTURE(f);
      CAPTURE(j);
      CAPTURE(r.theta[f][j]);
      CAPTURE(p.theta[f][j]);
      CHECK(std::abs(r.theta[f][j] - p.theta[f][j]) <= kAngleTolerance);
    }
}

std::uint64_t e2e_wrong_crc(const gripper::ClientCounters& c) {
  return std::uint64_t(c.encoder[0].wrong_crc) + c.encoder[1].wrong_crc + c.grasp.wrong_crc +
         c.heartbeat.wrong_crc + c.fault.wrong_crc;
}

}  // namespace

TEST_CASE("plan the bottle, execute on the mock: final encoder angles equal the planned joints") {
  const auto& plan = bottle_plan();
  mock::MockOptions o;
  MockThread m(o, true);
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < 2; ++j)  // the mock's own geometry agrees with the planner's closed form
      CHECK(std::abs(m.mock.plant().stop_angle(f, j) - plan.theta[f][j]) < 1e-6);
  Host h;
  REQUIRE(h.client.connect(5000000000) == gripper::ClientError::kOk);
  CHECK(h.client.version().protocol_major == SGP_PROTOCOL_MAJOR);
  gripper::ExecuteResult r;
  REQUIRE(h.client.execute(plan.theta, 15000000000, &r) == gripper::ClientError::kOk);
  check_angles(r, plan);
  CHECK(r.contact[0]);
  CHECK(r.contact[1]);
  MESSAGE("grasp settled in " << r.duration_s << " s; first motion after " << r.first_motion_latency_s
          << " s; encoder frames " << h.client.counters().encoder_frames);
  CHECK(h.client.open_fingers(10000000000) == gripper::ClientError::kOk);
  CHECK(h.client.disable(1000000000) == gripper::ClientError::kOk);
}

TEST_CASE("host heartbeat stops: the mock reaches its safe state within the watchdog time") {
  mock::MockOptions o;
  o.watchdog_s = 0.25;
  MockThread m(o, false);
  Host h;
  REQUIRE(h.client.connect(5000000000) == gripper::ClientError::kOk);
  h.client.service(300000000);
  REQUIRE(h.client.node_state() == SGP_NODE_ENABLED);
  h.client.set_heartbeat(false);
  drivers::MonotonicClock clock;
  const std::int64_t t0 = clock.now_ns();
  gripper::ClientError e = gripper::ClientError::kOk;
  while (h.client.node_state() != SGP_NODE_FAULT && clock.now_ns() - t0 < 3000000000)
    e = h.client.service(5000000);
  const double seen = static_cast<double>(clock.now_ns() - t0) * 1e-9;
  CHECK(h.client.node_state() == SGP_NODE_FAULT);
  CHECK(e == gripper::ClientError::kNodeFault);
  CHECK((h.client.node_faults() & SGP_FAULT_WATCHDOG) != 0);
  // watchdog 0.25 s after the last heartbeat (sent <= 0.1 s before t0), seen at
  // the next node heartbeat (0.1 s); UML's slow scheduling: + 0.15 s
  CHECK(seen <= 0.25 + 0.1 + 0.15);
  m.join();
  CHECK(m.mock.node().state() == SGP_NODE_FAULT);
  CHECK(m.mock.node().counters().watchdog_trips == 1);
  CHECK(m.mock.plant().current(0) == 0.0);
  CHECK(m.mock.plant().current(1) == 0.0);
  MESSAGE("watchdog fault seen by the host " << seen << " s after its heartbeat stopped");
}

TEST_CASE("a corrupted-CRC stream is detected and counted") {
  mock::MockOptions o;
  o.faults.corrupt_crc = 0.2;
  o.faults.seed = 11;
  o.encoder_rate_hz = 200;
  MockThread m(o, false);
  // Corrupted heartbeats count as missing; requests answered by heartbeats too.
  Host h(lossy_config(o.faults.corrupt_crc, false, o.watchdog_s));
  const auto ce = h.client.connect(10000000000);
  CAPTURE(std::string(h.client.failure()));
  REQUIRE(ce == gripper::ClientError::kOk);
  h.client.service(2000000000);
  m.join();
  h.client.service(20000000);  // what is still queued
  const std::uint64_t injected = m.mock.injection().corrupted;
  const std::uint64_t seen = e2e_wrong_crc(h.client.counters());
  MESSAGE("corrupted by the mock " << injected << ", wrong CRC counted by the host " << seen);
  CHECK(injected > 50);
  CHECK(seen <= injected);
  CHECK(seen + injected / 10 + h.can.counters().rx_kernel_drops >= injected);  // frames lost on the way may hide a few
}

TEST_CASE("10% frame loss: the grasp still completes, the loss is counted") {
  const auto& plan = bottle_plan();
  mock::MockOptions o;
  o.faults.drop = 0.10;
  o.faults.seed = 5;
  MockThread m(o, true);
  const gripper::ClientConfig cfg = lossy_config(o.faults.drop, true, o.watchdog_s);
  CHECK(cfg.retries == 13);                     // 0.19^14 < 1e-10 < 0.19^13
  CHECK(cfg.node_timeout_ns == 1200000000);     // 12 periods: at least 11 heartbeats, 0.1^11
  CHECK(cfg.heartbeat_period_ns == 20833333);   // 0.25 s / 12
  Host h(cfg);
  const auto ce = h.client.connect(10000000000);
  CAPTURE(std::string(h.client.failure()));
  REQUIRE(ce == gripper::ClientError::kOk);
  gripper::ExecuteResult r;
  const auto ee = h.client.execute(plan.theta, 20000000000, &r);
  CAPTURE(std::string(gripper::to_string(ee)));
  REQUIRE(ee == gripper::ClientError::kOk);
  check_angles(r, plan);
  const auto& c = h.client.counters();
  const std::uint64_t lost = c.encoder[0].lost + c.encoder[1].lost;
  MESSAGE("mock dropped tx " << m.mock.injection().tx_dropped << " rx " << m.mock.injection().rx_dropped
          << "; host counted encoder frames lost " << lost << ", wrong sequence "
          << c.encoder[0].wrong_sequence + c.encoder[1].wrong_sequence);
  CHECK(m.mock.injection().tx_dropped > 0);
  CHECK(m.mock.injection().rx_dropped > 0);
  CHECK(lost > 0);
}

TEST_CASE("a bus-off error frame is reported by the driver and recovered from") {
  mock::MockOptions o;
  o.faults.bus_off_at_s = 1.0;
  // Long enough for a host loop starved by a loaded UML guest to still poll
  // the bus-off state between the two error frames (0.1 s was not, once); short
  // enough that the silenced node's heartbeats stay within the client's 0.6 s.
  o.faults.bus_off_duration_s = 0.3;
  // This test is about bus-off, not the watchdog: a loaded UML guest can starve
  // the host's loop past the default 0.25 s around the bus-off and trip it.
  o.watchdog_s = 2.0;
  MockThread m(o, false);
  gripper::ClientConfig cfg;
  Host h(cfg);
  REQUIRE(h.client.connect(5000000000) == gripper::ClientError::kOk);
  drivers::MonotonicClock clock;
  const std::int64_t t0 = clock.now_ns();
  // The live state can be polled between the two error frames only if they
  // were read in different service() calls. The node is silent while bus-off,
  // so the frames are adjacent in the host's receive queue: a host loop that
  // fell behind (a UML guest loaded by the other tests, twice in CI) drains
  // both in one call however often it comes round. So the state is checked
  // at every poll the counters say falls between them, and a run without such
  // a poll says so; the counters are checked in every run.
  int polls_while_off = 0, wrong_state = 0;
  while (clock.now_ns() - t0 < 2500000000) {
    h.client.service(2000000);
    const auto& c = h.can.counters();
    if (c.bus_off == 1 && c.restarted == 0) {
      ++polls_while_off;
      if (h.can.bus_state() != hal::BusState::kBusOff) ++wrong_state;
    }
  }
  const auto& sc = h.can.counters();
  CHECK(sc.bus_off == 1);
  CHECK(sc.restarted == 1);
  CHECK(sc.rx_error_frames == 2);
  CHECK(wrong_state == 0);
  if (polls_while_off == 0)
    MESSAGE("both error frames were read in one service() call (the host loop fell behind): "
            "the bus-off state could not be polled between them");
  CHECK(h.can.bus_state() == hal::BusState::kActive);
  CHECK(h.can.tx_error_count() == 0);  // RESTARTED frame carries counters 0
  // after recovery the node is still supervised (its heartbeat within the
  // client's node_timeout, which a UML guest loaded by other tests can stretch
  // the 10 Hz beat toward: 378 ms was seen under ctest -j2) and commandable
  CHECK(h.client.node_heartbeat_age_ns() < cfg.node_timeout_ns);
  CHECK(h.client.disable(2000000000) == gripper::ClientError::kOk);
}

TEST_CASE("interface down: the driver reports it, reconnects when it is up, frames flow again") {
  mock::MockOptions o;
  o.watchdog_s = 2.0;
  MockThread m(o, false);
  Host h;
  REQUIRE(h.client.connect(5000000000) == gripper::ClientError::kOk);
  h.client.service(200000000);
  REQUIRE(std::system("ip link set vcan0 down") == 0);
  h.client.service(400000000);
  CHECK(h.can.bus_state() == hal::BusState::kDown);
  CHECK(h.can.counters().network_down >= 1);
  REQUIRE(std::system("ip link set vcan0 up") == 0);
  const std::uint64_t before = h.client.counters().encoder_frames;
  h.client.service(1500000000);
  CHECK(h.can.counters().reconnects >= 1);
  CHECK(h.can.bus_state() == hal::BusState::kActive);
  CHECK(h.client.counters().encoder_frames > before + 100);
  m.join();
  CHECK(m.mock.socket_counters().network_down >= 1);
  CHECK(m.mock.socket_counters().reconnects >= 1);
}
