// test_node_sim.cpp — node logic, plant and host client on an in-memory bus (no vcan).
//
// Simulated time (support/sim_bus.hpp) makes every case deterministic. The
// answers are independent of the code under test: frames are decoded with the
// codec and compared with hand-chosen expectations; the grasp's final angles
// with the plant's own joint angles and its geometric stop angles.
#include <doctest/doctest.h>

#include <cmath>
#include <new>
#include <string>
#include <vector>

#include "slicegrasp/gripper/gripper_client.hpp"
#include "slicegrasp/mock/mock_gripper.hpp"
#include "support/sim_bus.hpp"

using namespace slicegrasp;

namespace {

constexpr double kLsb = 2 * 3.14159265358979323846 / 16384;

// Whether the frame carries protocol command `cmd` (any node id).
bool is_cmd(const hal::CanFrame& f, std::uint8_t cmd) {
  std::uint8_t n = 0, c = 0;
  return sgp_split_id(static_cast<std::uint16_t>(f.id), &n, &c) && c == cmd;
}

// Frames the node sent, decoded by command.
std::vector<sgp_frame> drain(sgtest::SimEndpoint& host, std::uint8_t cmd) {
  std::vector<sgp_frame> out;
  for (const auto& f : host.inbox) {
    if (is_cmd(f, cmd)) {
      sgp_frame s;
      s.id = static_cast<std::uint16_t>(f.id);
      s.len = f.len;
      for (int i = 0; i < 8; ++i) s.data[i] = f.data[i];
      out.push_back(s);
    }
  }
  return out;
}

// Sends one frame through a transceiver (the node's side of the mock).
void push(const sgp_frame& f, hal::CanTransceiver& t) {
  hal::CanFrame c;
  c.id = f.id;
  c.len = f.len;
  for (int i = 0; i < 8; ++i) c.data[i] = f.data[i];
  REQUIRE(t.send(c, 0) == hal::Status::kOk);
}

// Queues one frame for the node.
void push(sgtest::SimEndpoint& node_end, const sgp_frame& f) {
  hal::CanFrame c;
  c.id = f.id;
  c.len = f.len;
  for (int i = 0; i < 8; ++i) c.data[i] = f.data[i];
  node_end.inbox.push_back(c);
}
void push_state(sgtest::SimEndpoint& to, sgp_e2e_sender& tx, std::uint8_t cmd) {
  sgp_state_cmd m{sgp_e2e_next(&tx), cmd};
  sgp_frame f;
  REQUIRE(sgp_pack_state_cmd(1, &m, &f) == SGP_OK);
  push(to, f);
}
void send_state(sgtest::SimWorld& w, sgp_e2e_sender& tx, std::uint8_t cmd) { push_state(w.node_end, tx, cmd); }

// Points of a cylinder with axis along y, in the gripper frame (identity pose).
std::vector<double> cylinder(double cx, double cz, double r) {
  std::vector<double> xyz;
  for (int k = 0; k < 720; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / 720;
    for (double y = -0.008; y <= 0.0081; y += 0.004) {
      xyz.push_back(cx + r * std::cos(a));
      xyz.push_back(y);
      xyz.push_back(cz + r * std::sin(a));
    }
  }
  return xyz;
}

}  // namespace

TEST_CASE("node state machine: boot-up, enable, quick stop, disable, fault reset, home, reboot") {
  sgtest::SimWorld w(default_gripper());
  sgp_e2e_sender tx{0};
  w.advance(1000000);
  auto versions = drain(w.host_end, SGP_CMD_VERSION);
  REQUIRE(versions.size() == 1);  // boot-up message
  sgp_version v;
  REQUIRE(sgp_unpack_version(&versions[0], &v) == SGP_OK);
  CHECK(v.protocol_major == SGP_PROTOCOL_MAJOR);
  CHECK(v.boot_reason == SGP_BOOT_POWER_ON);
  CHECK(w.node.state() == SGP_NODE_DISABLED);

  // tendon command while DISABLED: rejected (wrong state)
  sgp_tendon_cmd t{0, SGP_MODE_POSITION, 0.001f, 0.05f, 20.0f};
  sgp_frame f;
  REQUIRE(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_OK);
  hal::CanFrame c;
  c.id = f.id; c.len = f.len;
  for (int i = 0; i < 8; ++i) c.data[i] = f.data[i];
  w.node_end.inbox.push_back(c);
  w.advance(1000000);
  CHECK(w.node.counters().commands_rejected == 1);
  CHECK(w.node.finger(0).mode == SGP_MODE_IDLE);

  send_state(w, tx, SGP_STATE_CMD_FAULT_RESET);  // not in FAULT: rejected
  w.advance(1000000);
  CHECK(w.node.counters().commands_rejected == 2);

  send_state(w, tx, SGP_STATE_CMD_ENABLE);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  CHECK(w.node.finger(0).mode == SGP_MODE_IDLE);  // setpoints zeroed on enable
  send_state(w, tx, SGP_STATE_CMD_HOME);           // only in DISABLED
  w.advance(1000000);
  CHECK(w.node.counters().commands_rejected == 3);
  CHECK(w.node.set_parameter(SGP_PARAM_WATCHDOG_S, 1.0f) == SGP_PARAM_WRONG_STATE);

  send_state(w, tx, SGP_STATE_CMD_QUICK_STOP);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_QUICK_STOP);
  send_state(w, tx, SGP_STATE_CMD_DISABLE);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);

  // a repeated frame (same alive counter) is rejected by E2E
  sgp_state_cmd m{tx.next, SGP_STATE_CMD_ENABLE};
  REQUIRE(sgp_pack_state_cmd(1, &m, &f) == SGP_OK);
  c.id = f.id; c.len = f.len;
  for (int i = 0; i < 8; ++i) c.data[i] = f.data[i];
  w.node_end.inbox.push_back(c);
  w.node_end.inbox.push_back(c);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  CHECK(w.node.counters().e2e_rejected == 1);
  // a corrupted CRC is rejected
  tx.next = static_cast<std::uint8_t>(m.alive + 1);
  sgp_state_cmd d{sgp_e2e_next(&tx), SGP_STATE_CMD_DISABLE};
  REQUIRE(sgp_pack_state_cmd(1, &d, &f) == SGP_OK);
  f.data[0] ^= 0x5A;
  c.id = f.id; c.len = f.len;
  for (int i = 0; i < 8; ++i) c.data[i] = f.data[i];
  w.node_end.inbox.push_back(c);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  CHECK(w.node.counters().e2e_rejected == 2);

  w.host_end.inbox.clear();
  send_state(w, tx, SGP_STATE_CMD_REBOOT);
  w.advance(2000000);
  versions = drain(w.host_end, SGP_CMD_VERSION);
  REQUIRE(versions.size() == 1);
  REQUIRE(sgp_unpack_version(&versions[0], &v) == SGP_OK);
  CHECK(v.boot_reason == SGP_BOOT_REBOOT_CMD);
  CHECK(w.node.state() == SGP_NODE_DISABLED);
}

TEST_CASE("parameters: ranges, read-only zeros, writes only while disabled") {
  sgtest::SimWorld w(default_gripper());
  w.advance(1000000);
  CHECK(w.node.set_parameter(SGP_PARAM_WATCHDOG_S, 0.005f) == SGP_PARAM_OUT_OF_RANGE);
  CHECK(w.node.set_parameter(SGP_PARAM_WATCHDOG_S, 11.0f) == SGP_PARAM_OUT_OF_RANGE);
  CHECK(w.node.set_parameter(SGP_PARAM_WATCHDOG_S, 0.5f) == SGP_PARAM_OK);
  CHECK(w.node.params().watchdog_s == 0.5f);
  CHECK(w.node.set_parameter(SGP_PARAM_ZERO_RAW_F0P, 1.0f) == SGP_PARAM_READ_ONLY);
  CHECK(w.node.set_parameter(99, 1.0f) == SGP_PARAM_UNKNOWN);
  CHECK(w.node.set_parameter(SGP_PARAM_ENCODER_RATE_HZ, 1001.0f) == SGP_PARAM_OUT_OF_RANGE);
  // the counts are whole numbers: a fraction is refused and changes nothing
  // (it was answered OK, used cut down to 2 and read back as 2.5)
  CHECK(w.node.set_parameter(SGP_PARAM_E2E_MAX_DELTA, 2.5f) == SGP_PARAM_OUT_OF_RANGE);
  CHECK(w.node.params().e2e_max_delta == 3.0f);
  CHECK(w.node.set_parameter(SGP_PARAM_ENCODER_FAULT_READS, 1.5f) == SGP_PARAM_OUT_OF_RANGE);
  CHECK(w.node.params().encoder_fault_reads == 10.0f);
  CHECK(w.node.set_parameter(SGP_PARAM_E2E_MAX_DELTA, 14.0f) == SGP_PARAM_OK);
  CHECK(w.node.params().e2e_max_delta == 14.0f);
  CHECK(w.node.set_parameter(SGP_PARAM_ENCODER_FAULT_READS, 1000.0f) == SGP_PARAM_OK);
  CHECK(w.node.set_parameter(SGP_PARAM_ENCODER_FAULT_READS, 999.75f) == SGP_PARAM_OUT_OF_RANGE);
  CHECK(w.node.params().encoder_fault_reads == 1000.0f);
}

TEST_CASE("watchdog: no host heartbeat or command -> safe state and a latched fault in time") {
  sgtest::SimWorld w(default_gripper());
  gripper::ClientConfig cfg;
  gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  client.service(500000000);  // heartbeats keep it enabled
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  client.set_heartbeat(false);
  const std::int64_t t0 = w.clock.now_ns();
  while (w.node.state() == SGP_NODE_ENABLED && w.clock.now_ns() - t0 < 2000000000) w.advance(1000000);
  const double reaction = static_cast<double>(w.clock.now_ns() - t0) * 1e-9;
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_WATCHDOG) != 0);
  // the last heartbeat left at most one heartbeat period (0.1 s) before t0
  CHECK(reaction <= 0.25 + 0.002);
  CHECK(reaction >= 0.25 - 0.1 - 0.002);
  CHECK(w.plant.current(0) == 0.0);
  CHECK(w.plant.current(1) == 0.0);
  CHECK(client.service(50000000) == gripper::ClientError::kNodeFault);
  CHECK(client.last_fault_code() == SGP_EMCY_WATCHDOG);
}

TEST_CASE("grasp on a simulated cylinder: final encoder angles equal the plant's contact angles") {
  const GripperModel g = default_gripper();
  sgtest::SimWorld w(g);
  const auto xyz = cylinder(0.0, 0.075, 0.03);
  REQUIRE(w.plant.set_object(xyz.data(), xyz.size() / 3, Pose{}));
  REQUIRE(w.plant.slab_points() > 0);
  gripper::ClientConfig cfg;
  gripper::GripperClient client(g, cfg, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  double target[2][2];
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < 2; ++j) target[f][j] = w.plant.stop_angle(f, j);
  CAPTURE(target[0][0]);
  CAPTURE(target[0][1]);
  CHECK(w.plant.stop_reason(0, 0) == mock::StopReason::kContact);
  gripper::ExecuteResult r;
  REQUIRE(client.execute(target, 5000000000, &r) == gripper::ClientError::kOk);
  for (int f = 0; f < 2; ++f) {
    for (int j = 0; j < 2; ++j) {
      CAPTURE(f);
      CAPTURE(j);
      CHECK(std::abs(w.plant.joint(f, j) - target[f][j]) < 1e-6);  // the plant stopped at contact
      CHECK(std::abs(r.theta[f][j] - target[f][j]) <= 2.5 * kLsb);  // quantisation + 1 count noise
    }
    CHECK(r.contact[f]);
    CHECK(r.stalled[f]);
  }
  CHECK(r.first_motion_latency_s > 0);
  CHECK(r.first_motion_latency_s < 0.05);
  CHECK(client.counters().encoder[0].wrong_crc == 0);
  CHECK(client.counters().encoder[0].lost == 0);
  REQUIRE(client.open_fingers(5000000000) == gripper::ClientError::kOk);
  // open = tendon at 0 within the at-target tolerance (2e-5 m of tendon over r1)
  CHECK(std::abs(w.plant.joint(0, 0) - static_cast<double>(g.finger.open_proximal)) <
        2e-5 / static_cast<double>(g.tendon.proximal_pulley_radius) + 1e-4);
}

TEST_CASE("encoder magnet-low for N reads latches a sensor fault") {
  sgtest::SimWorld w(default_gripper());
  w.advance(1000000);
  w.enc.magnet_low(2, true);
  w.advance(9000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);  // 9 bad reads: not yet
  w.advance(2000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_ENCODER_F1) != 0);
  auto faults = drain(w.host_end, SGP_CMD_FAULT);
  REQUIRE(faults.size() == 1);
  sgp_fault x;
  REQUIRE(sgp_unpack_fault(&faults[0], &x) == SGP_OK);
  CHECK(x.code == SGP_EMCY_SENSOR);
  CHECK(x.source == 2);
  CHECK(x.detail == (2 << 8 | SGP_ENC_MAGNET_LOW));
}

namespace {
// Makes the node's PARAM_RESP frames vanish: all of them, or the first `n`.
void lose_param_answers(sgtest::SimWorld& w, int n, int* lost) {
  w.node_end.on_send = [n, lost](hal::CanFrame& f) {
    if (!is_cmd(f, SGP_CMD_PARAM_RESP)) return true;
    if (n >= 0 && *lost >= n) return true;
    ++*lost;
    return false;
  };
}
}  // namespace

TEST_CASE("connect: a lost parameter answer is retried; no step waits past the deadline") {
  gripper::ClientConfig cfg;  // retries 3, request timeout 0.3 s
  const double request_s = static_cast<double>(cfg.request_timeout_ns) * 1e-9;
  SUBCASE("the first three answers lost: the fourth attempt of the first zero read succeeds") {
    sgtest::SimWorld w(default_gripper());
    int lost = 0;
    lose_param_answers(w, cfg.retries, &lost);
    gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
    const std::int64_t t0 = w.clock.now_ns();
    REQUIRE(client.connect(5000000000) == gripper::ClientError::kOk);
    const double took = static_cast<double>(w.clock.now_ns() - t0) * 1e-9;
    CHECK(lost == cfg.retries);
    CHECK(client.counters().retries == static_cast<std::uint64_t>(cfg.retries));
    CHECK(w.node.state() == SGP_NODE_ENABLED);
    CHECK(took >= cfg.retries * request_s);  // three request timeouts ran out
  }
  SUBCASE("no answer at all, plenty of time: the retries run out, then the step fails") {
    sgtest::SimWorld w(default_gripper());
    int lost = 0;
    lose_param_answers(w, -1, &lost);
    gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
    const std::int64_t t0 = w.clock.now_ns();
    CHECK(client.connect(10000000000) == gripper::ClientError::kTimeout);
    const double took = static_cast<double>(w.clock.now_ns() - t0) * 1e-9;
    CHECK(std::string(client.failure()) == "no answer to the encoder zero reads");
    CHECK(lost == cfg.retries + 1);
    CHECK(took >= (cfg.retries + 1) * request_s);
    CHECK(took < (cfg.retries + 1) * request_s + 0.5);
  }
  SUBCASE("no answer at all, less time than the retries take: connect returns at its deadline") {
    for (const std::int64_t timeout : {std::int64_t(0), std::int64_t(150000000), std::int64_t(500000000),
                                       std::int64_t(1000000000)}) {
      CAPTURE(timeout);
      sgtest::SimWorld w(default_gripper());
      int lost = 0;
      lose_param_answers(w, -1, &lost);
      gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
      const std::int64_t t0 = w.clock.now_ns();
      CHECK(client.connect(timeout) == gripper::ClientError::kTimeout);
      const std::int64_t took = w.clock.now_ns() - t0;
      CHECK(took <= timeout + 2000000);  // the simulated bus moves in 1 ms steps
      // Nothing answers in no time; given some, the zero reads wait out the rest.
      if (timeout == 0) {
        CHECK(std::string(client.failure()) == "no VERSION answer (connect timeout)");
      } else {
        CHECK(took >= timeout);
        CHECK(std::string(client.failure()) == "no answer to the encoder zero reads (connect timeout)");
      }
      CHECK(w.node.state() != SGP_NODE_ENABLED);
    }
  }
}

TEST_CASE("a host thread not scheduled for a while: queued answers and heartbeats count") {
  // The host thread is not scheduled right after it asks for a parameter,
  // for longer than its request timeout (0.3 s), or than its node timeout
  // (0.6 s) too; meanwhile the node streams encoder frames for 5 ms,
  // answers, and streams on with its heartbeats. When the host runs again
  // the answer sits in its queue behind those frames, and the heartbeats
  // behind hundreds more. Last, a host that also reads slowly (0.2 ms per
  // frame, half the rate the node sends at): its first queued heartbeat
  // takes it tens of ms to reach.
  gripper::ClientConfig cfg;
  struct Case {
    std::int64_t pause, read_cost;
  };
  for (const Case k : {Case{cfg.request_timeout_ns + 100000000, 0}, Case{cfg.node_timeout_ns + 200000000, 0},
                       Case{cfg.node_timeout_ns + 200000000, 200000}}) {
    CAPTURE(k.pause);
    CAPTURE(k.read_cost);
    sgtest::SimWorld w(default_gripper());
    gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
    bool armed = false, starved = false;
    w.host_end.on_send = [&](hal::CanFrame& f) {
      if (!starved && is_cmd(f, SGP_CMD_PARAM_READ)) armed = true;
      return true;
    };
    std::size_t ahead = 0;
    std::int64_t spent = 0;
    w.host_end.tick = [&] {
      if (!armed) {
        w.advance(1000000);
        return;
      }
      armed = false;
      starved = true;
      auto& in = w.node_end.inbox;
      auto req = in.end();
      for (auto it = in.begin(); it != in.end(); ++it) {
        if (is_cmd(*it, SGP_CMD_PARAM_READ)) req = it;
      }
      REQUIRE(req != in.end());
      const hal::CanFrame r = *req;
      in.erase(req);
      w.advance(5000000);
      ahead = w.host_end.inbox.size();
      in.push_back(r);
      w.advance(k.pause - 5000000);
      if (k.read_cost > 0) {
        // from now on each frame read takes read_cost; the world steps on meanwhile
        w.host_end.on_read = [&w, &spent, cost = k.read_cost] {
          spent += cost;
          for (; spent >= 1000000; spent -= 1000000) w.advance(1000000);
        };
      }
    };
    const gripper::ClientError e = client.connect(5000000000);
    CAPTURE(std::string(client.failure()));
    REQUIRE(e == gripper::ClientError::kOk);
    CHECK(starved);
    CHECK(ahead >= 5);                      // frames queued before the answer
    CHECK(client.counters().retries == 0);  // the answer was used, not asked for again
    CHECK(client.counters().node_lost == 0);
    CHECK(w.node.state() == SGP_NODE_ENABLED);
  }
}

TEST_CASE("node heartbeats stop: the client calls the node lost after node_timeout, other frames or none") {
  gripper::ClientConfig cfg;  // node timeout 0.6 s; the node beats at 10 Hz
  for (const bool others_flow : {false, true}) {
    CAPTURE(others_flow);
    sgtest::SimWorld w(default_gripper());
    gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
    REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
    REQUIRE(client.service(300000000) == gripper::ClientError::kOk);
    // From now on the node's heartbeats (or all its frames) vanish; its
    // encoder stream goes on at 2 x 1 kHz when others_flow.
    const std::int64_t silenced_at = w.clock.now_ns();
    w.node_end.on_send = [&](hal::CanFrame& f) { return others_flow && !is_cmd(f, SGP_CMD_NODE_HEARTBEAT); };
    const std::int64_t t0 = w.clock.now_ns();
    gripper::ClientError e = gripper::ClientError::kOk;
    while (e == gripper::ClientError::kOk && w.clock.now_ns() - t0 < 2000000000) e = client.service(10000000);
    const double after = static_cast<double>(w.clock.now_ns() - silenced_at) * 1e-9;
    CHECK(e == gripper::ClientError::kNodeLost);
    CHECK(client.state() == gripper::ClientState::kFault);
    CHECK(client.counters().node_lost == 1);
    const double timeout_s = static_cast<double>(cfg.node_timeout_ns) * 1e-9;
    // the last heartbeat read left at most one period before silenced_at; one service slice late at most
    CHECK(after > timeout_s - 0.1 - 0.011);
    CHECK(after <= timeout_s + 0.011);
  }
}

TEST_CASE("disable with no time still sends DISABLE (outside connect() there is no deadline)") {
  sgtest::SimWorld w(default_gripper());
  gripper::ClientConfig cfg;
  gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  REQUIRE(w.node.state() == SGP_NODE_ENABLED);
  CHECK(client.disable(0) == gripper::ClientError::kTimeout);  // no time to see it
  w.advance(5000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);
}

TEST_CASE("a configuration field outside its range: connect sends nothing and failure() names it; stops still go out") {
  struct Case {
    const char* field;
    void (*set)(gripper::ClientConfig&);
  };
  // Each was a hang or a crash before: retries -1 divided by zero in
  // disable(), node id 0 or 4 timed out after the whole deadline.
  const Case cases[] = {
      {"node_id", [](gripper::ClientConfig& c) { c.node_id = 0; }},
      {"node_id", [](gripper::ClientConfig& c) { c.node_id = 4; }},
      {"retries", [](gripper::ClientConfig& c) { c.retries = -1; }},
      {"retries", [](gripper::ClientConfig& c) { c.retries = gripper::kMaxRetries + 1; }},
      {"request_timeout_ns", [](gripper::ClientConfig& c) { c.request_timeout_ns = 0; }},
      {"heartbeat_period_ns", [](gripper::ClientConfig& c) { c.heartbeat_period_ns = -1; }},
      {"command_period_ns", [](gripper::ClientConfig& c) { c.command_period_ns = 0; }},
      {"node_timeout_ns", [](gripper::ClientConfig& c) { c.node_timeout_ns = 0; }},
      {"margin_m", [](gripper::ClientConfig& c) { c.margin_m = -0.001; }},
      {"margin_m", [](gripper::ClientConfig& c) { c.margin_m = std::nan(""); }},
      {"max_velocity_mps", [](gripper::ClientConfig& c) { c.max_velocity_mps = 0; }},
      {"max_velocity_mps", [](gripper::ClientConfig& c) { c.max_velocity_mps = 0.7; }},  // beyond the field
      {"max_tension_n", [](gripper::ClientConfig& c) { c.max_tension_n = HUGE_VAL; }},
      {"max_tension_n", [](gripper::ClientConfig& c) { c.max_tension_n = 700; }},
      {"settle_ns", [](gripper::ClientConfig& c) { c.settle_ns = -1; }},
  };
  CHECK(gripper::config_problem(gripper::ClientConfig{}) == nullptr);
  for (const Case& k : cases) {
    CAPTURE(k.field);
    gripper::ClientConfig cfg;
    k.set(cfg);
    const char* why = gripper::config_problem(cfg);
    REQUIRE(why != nullptr);
    CHECK(std::string(why).find(std::string("ClientConfig::") + k.field + " must be") != std::string::npos);
    sgtest::SimWorld w(default_gripper());
    std::size_t sent = 0;
    w.host_end.on_send = [&](hal::CanFrame&) {
      ++sent;
      return true;
    };
    gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
    const std::int64_t t0 = w.clock.now_ns();
    CHECK(client.connect(2000000000) == gripper::ClientError::kInvalidArgument);
    CHECK(w.clock.now_ns() == t0);  // no wait
    CHECK(std::string(client.failure()) == why);
    CHECK(sent == 0);
    CHECK(client.state() == gripper::ClientState::kDisconnected);
    // A stop needs only what it uses: QUICK_STOP the node id, DISABLE also
    // the retry count (which divides its time; -1 divided by zero).
    const std::string f = k.field;
    const bool stop_ok = f != "node_id", disable_ok = stop_ok && f != "retries";
    CHECK(client.disable(0) == (disable_ok ? gripper::ClientError::kTimeout : gripper::ClientError::kInvalidArgument));
    CHECK((sent > 0) == disable_ok);
    const std::size_t before = sent;
    CHECK(client.quick_stop() == (stop_ok ? gripper::ClientError::kOk : gripper::ClientError::kInvalidArgument));
    CHECK(sent == before + (stop_ok ? 3u : 0u));
  }
  // the edges of the ranges are accepted
  gripper::ClientConfig edge;
  edge.node_id = SGP_NODE_ID_MAX;
  edge.retries = 0;
  edge.margin_m = 0;
  edge.settle_ns = 0;
  CHECK(gripper::config_problem(edge) == nullptr);
  edge.max_velocity_mps = 1e-5;
  edge.max_tension_n = 655.35;
  CHECK(gripper::config_problem(edge) == nullptr);
  edge.retries = gripper::kMaxRetries;
  edge.max_velocity_mps = 0.65535;
  edge.max_tension_n = 0.01;
  CHECK(gripper::config_problem(edge) == nullptr);
}

// ---- faults that must stay faults (from a review of the node and the client) ----

namespace {

void push_tendon(sgtest::SimEndpoint& to, sgp_e2e_sender& tx, int finger, std::uint8_t mode, float setpoint) {
  sgp_tendon_cmd t{sgp_e2e_next(&tx), mode, setpoint, 0.05f, 20.0f};
  sgp_frame f;
  REQUIRE(sgp_pack_tendon_cmd(1, static_cast<std::uint8_t>(finger), &t, &f) == SGP_OK);
  push(to, f);
}
void push_heartbeat(sgtest::SimEndpoint& to, sgp_e2e_sender& tx) {
  sgp_host_heartbeat h{sgp_e2e_next(&tx), 1};
  sgp_frame f;
  REQUIRE(sgp_pack_host_heartbeat(1, &h, &f) == SGP_OK);
  push(to, f);
}

// Encoders whose bus can fail (kIo), a motor whose reading can turn NaN or
// whose driver can refuse a current, in front of the plant's.
struct FlakyEncoders final : public hal::JointEncoders {
  explicit FlakyEncoders(hal::JointEncoders& in) : inner(in) {}
  hal::JointEncoders& inner;
  bool io = false;
  bool glitch = false;  // sensor 3 (finger 1 distal) reports a parity error every other read
  int reads = 0;
  hal::Status driver_read(hal::EncoderSample* out) noexcept override {
    if (io) return hal::Status::kIo;
    const hal::Status s = inner.read(out);
    if (glitch && (reads++ & 1) == 0) out->flags[3] = static_cast<std::uint8_t>(out->flags[3] | SGP_ENC_PARITY);
    return s;
  }
};
struct FlakyMotor final : public hal::TendonMotor {
  explicit FlakyMotor(hal::TendonMotor& in) : inner(in) {}
  hal::TendonMotor& inner;
  bool nan = false, refuse = false, disable_fails = false;
  int disables = 0;
  hal::Status driver_set_current(float a) noexcept override {
    return refuse ? hal::Status::kIo : inner.set_current(a);  // a dead driver: 0 A refused too
  }
  hal::Status driver_disable() noexcept override {  // the enable line, apart from the command path
    ++disables;
    return disable_fails ? hal::Status::kIo : inner.disable();
  }
  hal::Status driver_read(hal::MotorReading* out) noexcept override {
    const hal::Status s = inner.read(out);
    if (nan) out->spool_angle_rad = std::nanf("");
    return s;
  }
  float driver_current_limit_a() noexcept override { return inner.current_limit_a(); }
  float driver_torque_constant() noexcept override { return inner.torque_constant_nm_per_a(); }
};
struct FlakyWorld {
  sgtest::SimClock clock;
  sgtest::SimEndpoint node_end, host_end;
  mock::GripperPlant plant;
  mock::PlantMotor pm0, pm1;
  mock::PlantEncoders penc;
  FlakyMotor m0;
  FlakyEncoders enc;
  node::GripperNode node;
  explicit FlakyWorld(const GripperModel& g)
      : plant(g, mock::PlantConfig{}), pm0(plant, 0), pm1(plant, 1), penc(plant), m0(pm0), enc(penc),
        node(node::NodeConfig{1, static_cast<float>(g.tendon.spool_radius)}, node_end, m0, pm1, enc, clock) {
    node_end.peer = &host_end;
    host_end.peer = &node_end;
    node_end.clock = host_end.clock = &clock;
  }
  void advance(std::int64_t ns) {
    for (std::int64_t d = 0; d < ns; d += 1000000) {
      clock.t += 1000000;
      plant.step(0.001);
      node.step();
    }
  }
};

// ENABLE, then no host heartbeat until the watchdog latches its fault.
template <typename World>
void enable_then_trip_watchdog(World& w, sgp_e2e_sender& st) {
  w.advance(2000000);
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  w.advance(1000000);
  REQUIRE(w.node.state() == SGP_NODE_ENABLED);
  w.advance(400000000);
  REQUIRE(w.node.state() == SGP_NODE_FAULT);
}

}  // namespace

TEST_CASE("FAULT_RESET is refused while the cause persists; REBOOT keeps the faults latched") {
  sgtest::SimWorld w(default_gripper());
  sgp_e2e_sender st{0}, tt{0}, hb{0};
  w.advance(2000000);
  w.enc.magnet_low(0, true);
  w.advance(20000000);  // N = 10 bad reads latch the fault
  REQUIRE(w.node.state() == SGP_NODE_FAULT);
  // the magnet is still low: FAULT_RESET is refused with FAULT_ACTIVE, named in the next heartbeat
  w.host_end.inbox.clear();
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
  w.advance(150000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  auto hbs = drain(w.host_end, SGP_CMD_NODE_HEARTBEAT);
  REQUIRE(!hbs.empty());
  sgp_node_heartbeat h{};
  REQUIRE(sgp_unpack_node_heartbeat(&hbs.back(), &h) == SGP_OK);
  CHECK(h.state == SGP_NODE_FAULT);
  CHECK(h.last_reject == SGP_REJECT_FAULT_ACTIVE);
  CHECK((h.faults & SGP_FAULT_ENCODER_F0) != 0);
  // and the batch that used to drive the motor (FAULT_RESET, ENABLE, a command) leaves it at 0 A
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  push_tendon(w.node_end, tt, 0, SGP_MODE_VELOCITY, 0.05f);
  double max_current = 0;
  for (int i = 0; i < 30; ++i) {
    if (i % 5 == 0) push_heartbeat(w.node_end, hb);
    w.advance(1000000);
    CHECK(w.node.state() == SGP_NODE_FAULT);
    max_current = std::max(max_current, std::abs(w.plant.current(0)));
  }
  CHECK(max_current == 0.0);
  // REBOOT: VERSION again, but the latched fault brings it back to FAULT, not DISABLED
  w.host_end.inbox.clear();
  push_state(w.node_end, st, SGP_STATE_CMD_REBOOT);
  w.advance(2000000);
  CHECK(drain(w.host_end, SGP_CMD_VERSION).size() == 1);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_ENCODER_F0) != 0);
  st = sgp_e2e_sender{0};  // the node's receivers restart with REBOOT
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  w.advance(2000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  // the magnet back: FAULT_RESET now clears it, and ENABLE works
  w.enc.magnet_low(0, false);
  w.advance(2000000);
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);
  CHECK(w.node.faults() == 0);
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_ENABLED);
}

TEST_CASE("REBOOT after a watchdog fault: VERSION, then FAULT until FAULT_RESET; ENABLE is refused") {
  sgtest::SimWorld w(default_gripper());
  sgp_e2e_sender st{0};
  enable_then_trip_watchdog(w, st);
  push_state(w.node_end, st, SGP_STATE_CMD_REBOOT);
  w.advance(2000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_WATCHDOG) != 0);
  st = sgp_e2e_sender{0};
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);  // the watchdog's cause is gone with this command
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);
}

TEST_CASE("an encoder read that fails (kIo): the angles sent are flagged STALE and N failures latch a fault") {
  FlakyWorld w(default_gripper());
  w.advance(5000000);
  w.enc.io = true;
  w.host_end.inbox.clear();
  w.advance(20000000);  // 20 failed reads, N = 10
  int frames = 0, stale = 0;
  for (const sgp_frame& s : drain(w.host_end, SGP_CMD_ENCODER_F0)) {
    sgp_encoder e{};
    REQUIRE(sgp_unpack_encoder(&s, nullptr, &e) == SGP_OK);
    ++frames;
    if ((e.flags[0] & SGP_ENC_STALE) && (e.flags[1] & SGP_ENC_STALE)) ++stale;
  }
  CHECK(frames > 10);
  CHECK(stale == frames);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_ENCODER_F0) != 0);
  CHECK((w.node.faults() & SGP_FAULT_ENCODER_F1) != 0);
  CHECK(w.node.counters().encoder_read_failures >= 20);
  // FAULT_RESET while the reads still fail is refused; once they work again it is accepted
  sgp_e2e_sender st{0};
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  w.enc.io = false;
  w.advance(2000000);
  push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
  w.advance(1000000);
  CHECK(w.node.state() == SGP_NODE_DISABLED);
}

// ENABLE, then finger 0 closing toward 20 mm of tendon under a host
// heartbeat; the host's inbox emptied.
void enable_and_close_finger0(FlakyWorld& w, sgp_e2e_sender& st, sgp_e2e_sender& tt, sgp_e2e_sender& hb) {
  w.advance(2000000);
  push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
  w.advance(1000000);
  REQUIRE(w.node.state() == SGP_NODE_ENABLED);
  push_tendon(w.node_end, tt, 0, SGP_MODE_POSITION, 0.020f);
  push_heartbeat(w.node_end, hb);
  w.advance(3000000);
  REQUIRE(std::abs(w.plant.current(0)) > 0.1);  // closing
  w.host_end.inbox.clear();
}

TEST_CASE("a motor reading of NaN, or a current the driver refuses, unpowers the motor and latches a motor fault") {
  for (const bool nan : {true, false}) {
    CAPTURE(nan);
    FlakyWorld w(default_gripper());
    sgp_e2e_sender st{0}, tt{0}, hb{0};
    enable_and_close_finger0(w, st, tt, hb);
    (nan ? w.m0.nan : w.m0.refuse) = true;
    for (int k = 0; k < 4; ++k) {
      push_heartbeat(w.node_end, hb);
      w.advance(50000000);
    }
    CHECK(w.node.state() == SGP_NODE_FAULT);
    CHECK((w.node.faults() & SGP_FAULT_MOTOR) != 0);
    // A driver that refuses every current, 0 A too, is unpowered through disable().
    CHECK(w.plant.current(0) == 0.0);
    CHECK(w.plant.current(1) == 0.0);
    if (nan) CHECK(w.m0.disables == 0);  // 0 A was accepted: no need
    if (!nan) CHECK(w.m0.disables > 0);
    CHECK(drain(w.host_end, SGP_CMD_FAULT).size() == 1);  // one EMCY for the fault
    // still failing: FAULT_RESET is refused
    push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
    w.advance(2000000);
    CHECK(w.node.state() == SGP_NODE_FAULT);
    (nan ? w.m0.nan : w.m0.refuse) = false;
    w.advance(2000000);
    push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
    w.advance(2000000);
    CHECK(w.node.state() == SGP_NODE_DISABLED);
  }
}

TEST_CASE("a driver whose disable path fails too: the motor fault is latched all the same") {
  // The HAL's limit: with set_current() and disable() both refused, the
  // driver keeps its last current and only the fault (and its EMCY) is left.
  FlakyWorld w(default_gripper());
  sgp_e2e_sender st{0}, tt{0}, hb{0};
  enable_and_close_finger0(w, st, tt, hb);
  w.m0.refuse = w.m0.disable_fails = true;
  push_heartbeat(w.node_end, hb);
  w.advance(20000000);
  CHECK(w.node.state() == SGP_NODE_FAULT);
  CHECK((w.node.faults() & SGP_FAULT_MOTOR) != 0);
  CHECK(w.m0.disables > 0);                // tried
  CHECK(w.plant.current(0) != 0.0);        // and failed: the driver kept a current
  CHECK(w.plant.current(1) == 0.0);        // the other finger is unpowered
  CHECK(drain(w.host_end, SGP_CMD_FAULT).size() == 1);
}

TEST_CASE("execute(): a tendon command the protocol cannot carry is an error, with nothing sent") {
  sgtest::SimWorld w(default_gripper());
  gripper::ClientConfig cfg;
  cfg.margin_m = 0.010;  // 24.1 mm at the joint limits + 10 mm: beyond the field's 32.767 mm
  gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  std::size_t tendon_frames = 0;
  w.host_end.on_send = [&](hal::CanFrame& f) {
    if (is_cmd(f, SGP_CMD_TENDON_F0) || is_cmd(f, SGP_CMD_TENDON_F1)) ++tendon_frames;
    return true;
  };
  const GripperModel g = default_gripper();
  const double hi[2] = {static_cast<double>(g.finger.proximal_limits.hi), static_cast<double>(g.finger.distal_limits.hi)};
  const double theta[2][2] = {{hi[0], hi[1]}, {hi[0], hi[1]}};
  gripper::ExecuteResult r;
  CHECK(client.execute(theta, 5000000000, &r) == gripper::ClientError::kInvalidArgument);
  CHECK(tendon_frames == 0);
  CHECK(std::string(client.failure()).find("tendon command outside the protocol") != std::string::npos);
  CHECK(client.state() == gripper::ClientState::kReady);
  // the same client still executes a reachable grasp
  const double ok[2][2] = {{0.3, 0.2}, {0.3, 0.2}};
  CHECK(client.execute(ok, 5000000000, &r) == gripper::ClientError::kOk);
  CHECK(tendon_frames > 0);
}

TEST_CASE("execute(): a node fault mid-grasp is kNodeFault even when the heartbeats after it are lost") {
  const GripperModel g = default_gripper();
  for (const bool lose_emcy : {false, true}) {
    CAPTURE(lose_emcy);
    sgtest::SimWorld w(g);
    gripper::GripperClient client(g, gripper::ClientConfig{}, w.host_end, w.clock);
    REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
    // finger 0's encoder fails 50 ms into the grasp; the first two node
    // heartbeats after the fault are lost (and, in the second run, the EMCY)
    const std::int64_t t0 = w.clock.now_ns();
    int dropped = 0;
    w.node_end.on_send = [&](hal::CanFrame& f) {
      if (w.clock.now_ns() - t0 >= 50000000) w.enc.magnet_low(0, true);
      if (w.node.state() != SGP_NODE_FAULT) return true;
      if (lose_emcy && is_cmd(f, SGP_CMD_FAULT)) return false;
      if (dropped < 2 && is_cmd(f, SGP_CMD_NODE_HEARTBEAT)) {
        ++dropped;
        return false;
      }
      return true;
    };
    const double theta[2][2] = {{0.6, 0.5}, {0.6, 0.5}};
    gripper::ExecuteResult r;
    CHECK(client.execute(theta, 5000000000, &r) == gripper::ClientError::kNodeFault);
    CHECK(w.node.state() == SGP_NODE_FAULT);
    CHECK(client.state() == gripper::ClientState::kFault);
  }
}

TEST_CASE("connect() again after the node was lost asks the node afresh (no stale heartbeat)") {
  sgtest::SimWorld w(default_gripper());
  gripper::ClientConfig cfg;
  gripper::GripperClient client(default_gripper(), cfg, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  bool blocked = true;
  const std::int64_t t_block = w.clock.now_ns();
  w.node_end.on_send = [&](hal::CanFrame& f) {
    if (!blocked) return true;
    if (is_cmd(f, SGP_CMD_NODE_HEARTBEAT) && w.clock.now_ns() - t_block > 1000000000) blocked = false;
    return false;
  };
  gripper::ClientError e = gripper::ClientError::kOk;
  while (e == gripper::ClientError::kOk) e = client.service(10000000);
  REQUIRE(e == gripper::ClientError::kNodeLost);
  while (blocked) w.advance(1000000);  // the link comes back just after a node heartbeat
  w.host_end.inbox.clear();
  REQUIRE(w.node.state() == SGP_NODE_FAULT);  // its watchdog tripped meanwhile
  CHECK_MESSAGE(client.connect(5000000000) == gripper::ClientError::kOk, client.failure());
  CHECK(w.node.state() == SGP_NODE_ENABLED);
  CHECK(client.counters().node_lost == 1);
}

namespace {
// A socket that takes every frame written (for the mock's FaultyCan in front of it).
int written_frames = 0;
int k_socket(int, int, int) { return 42; }
int k_bind(int, const void*, unsigned) { return 0; }
int k_setsockopt(int, int, int, const void*, unsigned) { return 0; }
int k_close(int) { return 0; }
int k_poll(pollfd*, unsigned long, int) { return 0; }
long k_recvmsg(int, msghdr*, int) {
  errno = EAGAIN;
  return -1;
}
long k_write(int, const void*, unsigned long n) {
  ++written_frames;
  return static_cast<long>(n);
}
int k_ifindex(const char*, bool* up) {
  *up = true;
  return 3;
}
std::int64_t k_now() { return 0; }
void k_sleep(std::int64_t) {}
const drivers::SysCalls kTakeAll{k_socket, k_bind, k_setsockopt, k_close, k_poll,
                                 k_recvmsg, k_write, k_ifindex, k_now, k_sleep};
}  // namespace

TEST_CASE("mock --delay-ms: delayed frames count as sent when they go out, and not during silence") {
  for (const bool silence : {false, true}) {
    CAPTURE(silence);
    drivers::SocketCan sock(kTakeAll);
    REQUIRE(sock.open(drivers::SocketCanOptions{}) == hal::Status::kOk);
    sgtest::SimClock clk;
    mock::FaultOptions fo;
    fo.delay_s = 0.005;
    if (silence) fo.silence_after_s = 0.002;  // silent before the delayed frames are due
    mock::FaultyCan fc(sock, clk, fo);
    fc.set_start(clk.t);
    written_frames = 0;
    for (int i = 0; i < 10; ++i) {  // every frame skips one sample: 9 gaps
      sgp_encoder e{static_cast<std::uint8_t>(i & 15), {100, 200}, {0, 0}, static_cast<std::uint8_t>(2 * i)};
      sgp_frame f;
      REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
      push(f, fc);
    }
    clk.t += 10000000;
    fc.pump();
    const mock::InjectionCounters& c = fc.counters();
    CHECK(c.delayed == 10);
    CHECK(written_frames == (silence ? 0 : 10));
    CHECK(c.silenced == (silence ? 10u : 0u));
    CHECK(c.sent_by_cmd[SGP_CMD_ENCODER_F0] == (silence ? 0u : 10u));
    CHECK(c.sent_bytes == (silence ? 0u : 10u * SGP_LEN_ENCODER));
    CHECK(c.sent_sample_gaps[0] == (silence ? 0u : 9u));
  }
}

TEST_CASE("a sensor that glitches without latching a fault does not block the reset of another fault") {
  FlakyWorld w(default_gripper());
  sgp_e2e_sender st{0};
  w.enc.glitch = true;  // parity on sensor 3 every other read: never N = 10 in a row
  enable_then_trip_watchdog(w, st);
  REQUIRE(w.node.faults() == SGP_FAULT_WATCHDOG);
  // A reset is judged on the latest read, the one the last ENCODER frame
  // carries: try it once after a glitched read and once after a clean one
  // (the 1 ms between the two waits changes the parity).
  bool judged_glitched[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    auto enc = drain(w.host_end, SGP_CMD_ENCODER_F1);
    REQUIRE(!enc.empty());
    sgp_encoder e{};
    REQUIRE(sgp_unpack_encoder(&enc.back(), nullptr, &e) == SGP_OK);
    judged_glitched[k] = (e.flags[1] & SGP_ENC_PARITY) != 0;
    w.host_end.inbox.clear();
    push_state(w.node_end, st, SGP_STATE_CMD_FAULT_RESET);
    w.advance(1000000);
    CHECK(w.node.state() == SGP_NODE_DISABLED);
    push_state(w.node_end, st, SGP_STATE_CMD_ENABLE);
    w.advance(1000000);
    REQUIRE(w.node.state() == SGP_NODE_ENABLED);
    w.advance(k == 0 ? 401000000 : 400000000);
    REQUIRE(w.node.state() == SGP_NODE_FAULT);
  }
  CHECK(judged_glitched[0] != judged_glitched[1]);
}

TEST_CASE("after the node restarts, connect() resynchronises the client's E2E: its first EMCY is not refused") {
  const GripperModel g = default_gripper();
  sgtest::SimWorld w(g);
  gripper::GripperClient client(g, gripper::ClientConfig{}, w.host_end, w.clock);
  REQUIRE(client.connect(2000000000) == gripper::ClientError::kOk);
  w.enc.magnet_low(0, true);  // a first fault: EMCY with alive counter 0
  client.service(100000000);
  REQUIRE(client.counters().fault_frames == 1);
  w.enc.magnet_low(0, false);
  // the node loses power and starts again: its EMCY alive counter restarts at 0
  w.node.~GripperNode();
  new (&w.node) node::GripperNode(node::NodeConfig{1, static_cast<float>(g.tendon.spool_radius)}, w.node_end, w.m0,
                                  w.m1, w.enc, w.clock);
  REQUIRE(client.connect(5000000000) == gripper::ClientError::kOk);
  const std::int64_t t0 = w.clock.now_ns();
  std::int64_t t_fault = -1;
  w.node_end.on_send = [&](hal::CanFrame&) {
    if (w.clock.now_ns() - t0 >= 50000000) w.enc.magnet_low(0, true);
    if (t_fault < 0 && w.node.state() == SGP_NODE_FAULT) t_fault = w.clock.now_ns();
    return true;
  };
  const double theta[2][2] = {{0.6, 0.5}, {0.6, 0.5}};
  gripper::ExecuteResult r;
  CHECK(client.execute(theta, 5000000000, &r) == gripper::ClientError::kNodeFault);
  CHECK(client.counters().fault_frames == 2);
  REQUIRE(t_fault > 0);
  CHECK(w.clock.now_ns() - t_fault < 5000000);  // at the EMCY, not at the next heartbeat (up to 100 ms)
}
