// test_proto.cpp — the protocol codec, CRC-8 SAE J1850 and the E2E receiver.
//
// Independent answers: the CRC check value and the AUTOSAR CRC library's
// SAE-J1850 vectors; frames whose bytes (and CRC) were computed by hand / by a
// separate Python implementation; crafted counter sequences for the receiver.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"
#include "support/seed.hpp"

namespace {

std::uint8_t crc_of(std::initializer_list<std::uint8_t> bytes) {
  std::uint8_t buf[16];
  std::size_t n = 0;
  for (auto b : bytes) buf[n++] = b;
  return sgp_crc8_j1850(buf, static_cast<std::uint32_t>(n));
}

void check_bytes(const sgp_frame& f, std::uint16_t id, std::initializer_list<int> bytes) {
  CHECK(f.id == id);
  REQUIRE(f.len == bytes.size());
  std::size_t i = 0;
  for (int b : bytes) {
    CAPTURE(i);
    CHECK(int(f.data[i]) == b);
    ++i;
  }
}

// Field-wise equality (the structs have padding, so no memcmp).
bool same(const sgp_fault& a, const sgp_fault& b) {
  return a.alive == b.alive && a.code == b.code && a.error_register == b.error_register &&
         a.source == b.source && a.detail == b.detail;
}
bool same(const sgp_encoder& a, const sgp_encoder& b) {
  return a.alive == b.alive && a.raw[0] == b.raw[0] && a.raw[1] == b.raw[1] &&
         a.flags[0] == b.flags[0] && a.flags[1] == b.flags[1] && a.sample == b.sample;
}
bool same(const sgp_grasp& a, const sgp_grasp& b) {
  return a.alive == b.alive && a.state[0] == b.state[0] && a.state[1] == b.state[1] &&
         a.stalled[0] == b.stalled[0] && a.stalled[1] == b.stalled[1];
}
bool same(const sgp_node_heartbeat& a, const sgp_node_heartbeat& b) {
  return a.alive == b.alive && a.state == b.state && a.faults == b.faults &&
         a.mode[0] == b.mode[0] && a.mode[1] == b.mode[1] && a.rejected == b.rejected &&
         a.last_reject == b.last_reject;
}
bool same(const sgp_host_heartbeat& a, const sgp_host_heartbeat& b) {
  return a.alive == b.alive && a.host_state == b.host_state;
}
bool same(const sgp_param_write& a, const sgp_param_write& b) {
  return a.alive == b.alive && a.index == b.index && a.value == b.value;
}
bool same(const sgp_param_read& a, const sgp_param_read& b) {
  return a.alive == b.alive && a.index == b.index;
}
bool same(const sgp_param_resp& a, const sgp_param_resp& b) {
  return a.index == b.index && a.status == b.status && a.value == b.value;
}
bool same(const sgp_version& a, const sgp_version& b) {
  return a.protocol_major == b.protocol_major && a.protocol_minor == b.protocol_minor &&
         a.firmware[0] == b.firmware[0] && a.firmware[1] == b.firmware[1] &&
         a.firmware[2] == b.firmware[2] && a.hardware == b.hardware && a.node_id == b.node_id &&
         a.boot_reason == b.boot_reason;
}

}  // namespace

TEST_CASE("CRC-8 SAE J1850: check value and the AUTOSAR vectors") {
  const char* check = "123456789";
  CHECK(sgp_crc8_j1850(reinterpret_cast<const std::uint8_t*>(check), 9) == 0x4B);
  CHECK(crc_of({0x00, 0x00, 0x00, 0x00}) == 0x59);
  CHECK(crc_of({0xF2, 0x01, 0x83}) == 0x37);
  CHECK(crc_of({0x0F, 0xAA, 0x00, 0x55}) == 0x79);
  CHECK(crc_of({0x00, 0xFF, 0x55, 0x11}) == 0xB8);
  CHECK(crc_of({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}) == 0xCB);
  CHECK(crc_of({0x92, 0x6B, 0x55}) == 0x8C);
  CHECK(crc_of({0xFF, 0xFF, 0xFF, 0xFF}) == 0x74);
  CHECK(sgp_crc8_j1850(nullptr, 0) == 0x00);  // init 0xFF xor 0xFF
}

TEST_CASE("ids: node << 5 | cmd, nodes 1..3, all inside CANopen's unused 0x001..0x07F") {
  CHECK(sgp_make_id(1, SGP_CMD_STATE) == 0x020);
  CHECK(sgp_make_id(3, SGP_CMD_VERSION) == 0x06F);
  CHECK(sgp_make_id(0, SGP_CMD_STATE) == 0);
  CHECK(sgp_make_id(4, SGP_CMD_STATE) == 0);
  CHECK(sgp_make_id(1, 32) == 0);
  // what sgp_split_id() would not call a protocol id is not made either
  for (unsigned c = SGP_CMD_COUNT; c < 32; ++c) CHECK(sgp_make_id(1, static_cast<std::uint8_t>(c)) == 0);
  for (std::uint8_t n = 1; n <= 3; ++n)
    for (std::uint8_t c = 0; c < SGP_CMD_COUNT; ++c) {
      std::uint16_t id = sgp_make_id(n, c);
      CHECK(id >= 0x001);
      CHECK(id <= 0x07F);
      std::uint8_t nn = 0, cc = 0;
      CHECK(sgp_split_id(id, &nn, &cc) == 1);
      CHECK(nn == n);
      CHECK(cc == c);
      CHECK(sgp_cmd_length(c) >= 0);
      CHECK(sgp_cmd_length(c) <= 8);
    }
  CHECK(sgp_split_id(0x000, nullptr, nullptr) == 0);
  CHECK(sgp_split_id(0x080, nullptr, nullptr) == 0);  // would be node 4: CANopen EMCY range
  CHECK(sgp_split_id(0x030, nullptr, nullptr) == 0);  // node 1 cmd 16: unassigned
  CHECK(sgp_split_id(0x7FF, nullptr, nullptr) == 0);
  CHECK(sgp_split_id(0xFFFF, nullptr, nullptr) == 0);
  CHECK(std::strcmp(sgp_cmd_name(SGP_CMD_ENCODER_F1), "ENCODER_F1") == 0);
  CHECK(std::strcmp(sgp_cmd_name(200), "?") == 0);
}

TEST_CASE("hand-computed frames") {
  sgp_frame f;
  SUBCASE("encoder, node 1 finger 0") {
    sgp_encoder e{5, {0x1234, 0x0ABC}, {SGP_ENC_MAGNET_LOW, SGP_ENC_STALE}, 0x7F};
    REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
    check_bytes(f, 0x024, {0xCA, 0x05, 0x34, 0x12, 0xBC, 0x0A, 0x82, 0x7F});
  }
  SUBCASE("tendon position, node 2 finger 1") {
    sgp_tendon_cmd t{9, SGP_MODE_POSITION, 0.012345f, 0.05f, 20.0f};
    REQUIRE(sgp_pack_tendon_cmd(2, 1, &t, &f) == SGP_OK);
    check_bytes(f, 0x043, {0x3B, 0x19, 0x39, 0x30, 0x88, 0x13, 0xD0, 0x07});
  }
  SUBCASE("fault, EMCY shape, node 1") {
    sgp_fault x{2, SGP_EMCY_WATCHDOG, SGP_ERRREG_GENERIC | SGP_ERRREG_COMMUNICATION, 0, 0x00FA};
    REQUIRE(sgp_pack_fault(1, &x, &f) == SGP_OK);
    check_bytes(f, 0x021, {0x30, 0x81, 0x11, 0x96, 0x02, 0x00, 0xFA, 0x00});
  }
  SUBCASE("version, node 3 (no E2E)") {
    sgp_version v{SGP_PROTOCOL_MAJOR, SGP_PROTOCOL_MINOR, {2, 7, 1}, 4, 3, SGP_BOOT_POWER_ON};
    REQUIRE(sgp_pack_version(3, &v, &f) == SGP_OK);
    check_bytes(f, 0x06F, {1, 0, 2, 7, 1, 4, 3, 0});
  }
  SUBCASE("motor telemetry: signed little-endian fields") {
    sgp_motor m{-0.000002f, 0.1f, -1.5f, -40.0f, 24.0f};
    REQUIRE(sgp_pack_motor(1, 1, &m, &f) == SGP_OK);
    // -2 -> FE FF; 10000 -> 10 27; -1500 -> 24 FA; -40 -> D8; 240 -> F0
    check_bytes(f, 0x02A, {0xFE, 0xFF, 0x10, 0x27, 0x24, 0xFA, 0xD8, 0xF0});
  }
}

TEST_CASE("every message round-trips") {
  std::mt19937_64 rng(sgtest::g_seed);
  auto u = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int iter = 0; iter < 500; ++iter) {
    const auto node = static_cast<std::uint8_t>(u(1, 3));
    const auto alive = static_cast<std::uint8_t>(u(0, 15));
    sgp_frame f;
    {
      sgp_state_cmd a{alive, static_cast<std::uint8_t>(u(1, 6))}, b{};
      REQUIRE(sgp_pack_state_cmd(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_state_cmd(&f, &b) == SGP_OK);
      CHECK(b.alive == a.alive);
      CHECK(b.command == a.command);
    }
    {
      sgp_fault a{alive, static_cast<std::uint16_t>(u(0, 65535)), static_cast<std::uint8_t>(u(0, 255)),
                  static_cast<std::uint8_t>(u(0, 3)), static_cast<std::uint16_t>(u(0, 65535))};
      sgp_fault b{};
      REQUIRE(sgp_pack_fault(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_fault(&f, &b) == SGP_OK);
      CHECK(same(a, b));
    }
    {
      const auto finger = static_cast<std::uint8_t>(u(0, 1));
      const auto mode = static_cast<std::uint8_t>(u(0, 3));
      const int vraw = mode == 0 ? u(0, 65535) : u(1, 65535);
      const int traw = mode == 0 ? u(0, 65535) : u(1, 65535);
      int sraw = 0;
      double scale = 1;
      if (mode == SGP_MODE_POSITION) { sraw = u(-32768, 32767); scale = 1e-6; }
      if (mode == SGP_MODE_VELOCITY) { sraw = u(-32768, 32767); scale = 1e-5; }
      if (mode == SGP_MODE_TENSION) { sraw = u(0, std::min(traw, 32767)); scale = 0.01; }
      sgp_tendon_cmd a{alive, mode, float(sraw * scale), float(vraw * 1e-5), float(traw * 0.01)};
      sgp_tendon_cmd b{};
      std::uint8_t fb = 9;
      REQUIRE(sgp_pack_tendon_cmd(node, finger, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_tendon_cmd(&f, &fb, &b) == SGP_OK);
      CHECK(fb == finger);
      CHECK(b.mode == mode);
      CHECK(b.alive == alive);
      CHECK(b.setpoint == doctest::Approx(a.setpoint).epsilon(1e-6));
      CHECK(b.max_velocity_mps == doctest::Approx(a.max_velocity_mps).epsilon(1e-6));
      CHECK(b.max_tension_n == doctest::Approx(a.max_tension_n).epsilon(1e-6));
      // repacking the decoded values gives the same bytes
      sgp_frame g;
      REQUIRE(sgp_pack_tendon_cmd(node, finger, &b, &g) == SGP_OK);
      CHECK(std::memcmp(f.data, g.data, 8) == 0);
    }
    {
      const auto finger = static_cast<std::uint8_t>(u(0, 1));
      sgp_encoder a{alive,
                    {static_cast<std::uint16_t>(u(0, 16383)), static_cast<std::uint16_t>(u(0, 16383))},
                    {static_cast<std::uint8_t>(u(0, 15)), static_cast<std::uint8_t>(u(0, 15))},
                    static_cast<std::uint8_t>(u(0, 255))};
      sgp_encoder b{};
      std::uint8_t fb = 9;
      REQUIRE(sgp_pack_encoder(node, finger, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_encoder(&f, &fb, &b) == SGP_OK);
      CHECK(fb == finger);
      CHECK(same(a, b));
    }
    {
      sgp_grasp a{alive, {static_cast<std::uint8_t>(u(0, 3)), static_cast<std::uint8_t>(u(0, 3))},
                  {static_cast<std::uint8_t>(u(0, 1)), static_cast<std::uint8_t>(u(0, 1))}};
      sgp_grasp b{};
      REQUIRE(sgp_pack_grasp(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_grasp(&f, &b) == SGP_OK);
      CHECK(same(a, b));
    }
    {
      sgp_node_heartbeat a{alive, static_cast<std::uint8_t>(u(0, 4)), static_cast<std::uint16_t>(u(0, 255)),
                           {static_cast<std::uint8_t>(u(0, 3)), static_cast<std::uint8_t>(u(0, 3))},
                           static_cast<std::uint8_t>(u(0, 255)), static_cast<std::uint8_t>(u(0, 5))};
      sgp_node_heartbeat b{};
      REQUIRE(sgp_pack_node_heartbeat(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_node_heartbeat(&f, &b) == SGP_OK);
      CHECK(same(a, b));
    }
    {
      sgp_host_heartbeat a{alive, static_cast<std::uint8_t>(u(0, 1))}, b{};
      REQUIRE(sgp_pack_host_heartbeat(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_host_heartbeat(&f, &b) == SGP_OK);
      CHECK(same(a, b));
    }
    {
      const auto finger = static_cast<std::uint8_t>(u(0, 1));
      sgp_motor a{float(u(-32768, 32767) * 1e-6), float(u(-32768, 32767) * 1e-5),
                  float(u(-32768, 32767) * 1e-3), float(u(-128, 127)), float(u(0, 255) * 0.1)};
      sgp_motor b{};
      std::uint8_t fb = 9;
      REQUIRE(sgp_pack_motor(node, finger, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_motor(&f, &fb, &b) == SGP_OK);
      CHECK(fb == finger);
      CHECK(b.position_m == doctest::Approx(a.position_m).epsilon(1e-6));
      CHECK(b.velocity_mps == doctest::Approx(a.velocity_mps).epsilon(1e-6));
      CHECK(b.current_a == doctest::Approx(a.current_a).epsilon(1e-6));
      CHECK(b.temperature_c == a.temperature_c);
      CHECK(b.supply_v == doctest::Approx(a.supply_v).epsilon(1e-6));
    }
    {
      sgp_param_write a{alive, static_cast<std::uint16_t>(u(0, 65535)),
                        float(u(-100000, 100000)) * 1.25e-3f};
      sgp_param_write b{};
      REQUIRE(sgp_pack_param_write(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_param_write(&f, &b) == SGP_OK);
      CHECK(same(a, b));
      sgp_param_read c{alive, a.index}, d{};
      REQUIRE(sgp_pack_param_read(node, &c, &f) == SGP_OK);
      REQUIRE(sgp_unpack_param_read(&f, &d) == SGP_OK);
      CHECK(same(c, d));
      sgp_param_resp e{a.index, static_cast<std::uint8_t>(u(0, 4)), a.value}, g{};
      REQUIRE(sgp_pack_param_resp(node, &e, &f) == SGP_OK);
      REQUIRE(sgp_unpack_param_resp(&f, &g) == SGP_OK);
      CHECK(same(e, g));
    }
    {
      sgp_version a{static_cast<std::uint8_t>(u(0, 255)), static_cast<std::uint8_t>(u(0, 255)),
                    {static_cast<std::uint8_t>(u(0, 255)), static_cast<std::uint8_t>(u(0, 255)),
                     static_cast<std::uint8_t>(u(0, 255))},
                    static_cast<std::uint8_t>(u(0, 255)), node, static_cast<std::uint8_t>(u(0, 3))};
      sgp_version b{};
      REQUIRE(sgp_pack_version(node, &a, &f) == SGP_OK);
      REQUIRE(sgp_unpack_version(&f, &b) == SGP_OK);
      CHECK(same(a, b));
      REQUIRE(sgp_pack_version_req(node, &f) == SGP_OK);
      CHECK(f.len == 0);
      CHECK(sgp_unpack_version_req(&f) == SGP_OK);
    }
  }
}

TEST_CASE("every field's range is checked on pack and on unpack") {
  sgp_frame f;
  // pack: out of range values are errors, never clamped
  sgp_state_cmd sc{0, 0};
  CHECK(sgp_pack_state_cmd(1, &sc, &f) == SGP_ERR_RANGE);
  sc.command = 7;
  CHECK(sgp_pack_state_cmd(1, &sc, &f) == SGP_ERR_RANGE);
  sc = {16, SGP_STATE_CMD_ENABLE};
  CHECK(sgp_pack_state_cmd(1, &sc, &f) == SGP_ERR_RANGE);  // alive is 4 bits
  sc.alive = 0;
  CHECK(sgp_pack_state_cmd(0, &sc, &f) == SGP_ERR_ID);
  CHECK(sgp_pack_state_cmd(4, &sc, &f) == SGP_ERR_ID);
  CHECK(sgp_pack_state_cmd(1, nullptr, &f) == SGP_ERR_NULL);
  CHECK(sgp_pack_state_cmd(1, &sc, nullptr) == SGP_ERR_NULL);

  sgp_tendon_cmd t{0, SGP_MODE_POSITION, 0.0327675f, 0.1f, 10.0f};
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // > 32767.5 um
  t.setpoint = 0.032767f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_OK);
  t.setpoint = -0.032768f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_OK);
  t.setpoint = -0.0328f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);
  t.setpoint = std::nanf("");
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);
  t.setpoint = 0.001f;
  t.max_velocity_mps = 0.0f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // zero limit outside IDLE
  t.max_velocity_mps = 0.7f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // > 0.65535 m/s
  t.max_velocity_mps = 0.1f;
  t.max_tension_n = -1.0f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);
  t = {0, SGP_MODE_TENSION, 12.0f, 0.1f, 10.0f};
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // tension above its own limit
  t.setpoint = -1.0f;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // a tendon cannot push
  t = {0, 4, 0.0f, 0.1f, 10.0f};
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // unknown mode
  t = {0, SGP_MODE_IDLE, 0.001f, 0.0f, 0.0f};
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_ERR_RANGE);  // idle carries setpoint 0
  t.setpoint = 0;
  CHECK(sgp_pack_tendon_cmd(1, 0, &t, &f) == SGP_OK);
  CHECK(sgp_pack_tendon_cmd(1, 2, &t, &f) == SGP_ERR_RANGE);  // finger 0 or 1

  sgp_encoder e{0, {16384, 0}, {0, 0}, 0};
  CHECK(sgp_pack_encoder(1, 0, &e, &f) == SGP_ERR_RANGE);
  e = {0, {0, 16384}, {0, 0}, 0};
  CHECK(sgp_pack_encoder(1, 0, &e, &f) == SGP_ERR_RANGE);
  e = {0, {16383, 16383}, {16, 0}, 0};
  CHECK(sgp_pack_encoder(1, 0, &e, &f) == SGP_ERR_RANGE);
  e.flags[0] = 15;
  REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
  // unpack: angle bits 14-15 set, counter byte high nibble, wrong DLC, wrong id
  sgp_encoder d{};
  sgp_frame g = f;
  g.data[3] |= 0x40;
  CHECK(sgp_unpack_encoder(&g, nullptr, &d) == SGP_ERR_RANGE);
  g = f; g.data[5] |= 0x80;
  CHECK(sgp_unpack_encoder(&g, nullptr, &d) == SGP_ERR_RANGE);
  g = f; g.data[1] |= 0x10;
  CHECK(sgp_unpack_encoder(&g, nullptr, &d) == SGP_ERR_RANGE);
  g = f; g.len = 7;
  CHECK(sgp_unpack_encoder(&g, nullptr, &d) == SGP_ERR_LENGTH);
  g = f; g.id = sgp_make_id(1, SGP_CMD_GRASP);
  CHECK(sgp_unpack_encoder(&g, nullptr, &d) == SGP_ERR_ID);
  CHECK(sgp_unpack_encoder(nullptr, nullptr, &d) == SGP_ERR_NULL);

  sgp_grasp gr{0, {4, 0}, {0, 0}};
  CHECK(sgp_pack_grasp(1, &gr, &f) == SGP_ERR_RANGE);
  gr = {0, {0, 0}, {2, 0}};
  CHECK(sgp_pack_grasp(1, &gr, &f) == SGP_ERR_RANGE);
  gr = {0, {3, 3}, {1, 1}};
  REQUIRE(sgp_pack_grasp(1, &gr, &f) == SGP_OK);
  f.data[2] |= 0x40;
  CHECK(sgp_unpack_grasp(&f, &gr) == SGP_ERR_RANGE);

  sgp_node_heartbeat hb{0, 5, 0, {0, 0}, 0, 0};
  CHECK(sgp_pack_node_heartbeat(1, &hb, &f) == SGP_ERR_RANGE);
  hb = {0, 1, 0x100, {0, 0}, 0, 0};
  CHECK(sgp_pack_node_heartbeat(1, &hb, &f) == SGP_ERR_RANGE);
  hb = {0, 1, 0, {4, 0}, 0, 0};
  CHECK(sgp_pack_node_heartbeat(1, &hb, &f) == SGP_ERR_RANGE);
  hb = {0, 1, 0, {0, 0}, 0, 6};
  CHECK(sgp_pack_node_heartbeat(1, &hb, &f) == SGP_ERR_RANGE);

  sgp_host_heartbeat hh{0, 2};
  CHECK(sgp_pack_host_heartbeat(1, &hh, &f) == SGP_ERR_RANGE);

  sgp_motor m{0.04f, 0, 0, 0, 0};
  CHECK(sgp_pack_motor(1, 0, &m, &f) == SGP_ERR_RANGE);
  m = {0, 0, 0, 128.0f, 0};
  CHECK(sgp_pack_motor(1, 0, &m, &f) == SGP_ERR_RANGE);
  m = {0, 0, 0, 0, 25.6f};
  CHECK(sgp_pack_motor(1, 0, &m, &f) == SGP_ERR_RANGE);
  m = {0, 0, 33.0f, 0, 0};
  CHECK(sgp_pack_motor(1, 0, &m, &f) == SGP_ERR_RANGE);

  sgp_param_write pw{0, 1, std::numeric_limits<float>::infinity()};
  CHECK(sgp_pack_param_write(1, &pw, &f) == SGP_ERR_RANGE);
  sgp_param_resp pr{1, 5, 0};
  CHECK(sgp_pack_param_resp(1, &pr, &f) == SGP_ERR_RANGE);

  sgp_version v{1, 0, {0, 0, 0}, 0, 2, 0};
  CHECK(sgp_pack_version(1, &v, &f) == SGP_ERR_RANGE);  // node id must match the id
  v.node_id = 1;
  v.boot_reason = 4;
  CHECK(sgp_pack_version(1, &v, &f) == SGP_ERR_RANGE);
  sgp_fault fa{0, 0, 0, 4, 0};
  CHECK(sgp_pack_fault(1, &fa, &f) == SGP_ERR_RANGE);
}

TEST_CASE("sgp_e2e_crc: the data id and the payload but the CRC byte; a len above 8 reads 8 bytes") {
  std::mt19937_64 rng(sgtest::g_seed + 3);
  for (int iter = 0; iter < 2000; ++iter) {
    auto* f = new sgp_frame;  // on the heap, so AddressSanitizer sees a read past it
    f->id = static_cast<std::uint16_t>(rng() % 0x800);
    f->len = static_cast<std::uint8_t>(rng() % 256);
    for (auto& b : f->data) b = static_cast<std::uint8_t>(rng());
    const auto crc_byte = static_cast<std::uint8_t>(rng() % 10);
    // independent answer: the bytes laid out by hand, one CRC call
    const unsigned len = f->len <= SGP_MAX_DLC ? f->len : SGP_MAX_DLC;
    std::vector<std::uint8_t> bytes = {static_cast<std::uint8_t>(f->id & 0xFF), static_cast<std::uint8_t>(f->id >> 8)};
    for (unsigned i = 0; i < len; ++i)
      if (i != crc_byte) bytes.push_back(f->data[i]);
    CAPTURE(unsigned(f->len));
    CHECK(sgp_e2e_crc(f, crc_byte) == sgp_crc8_j1850(bytes.data(), static_cast<std::uint32_t>(bytes.size())));
    delete f;
  }
}

TEST_CASE("unpack never misbehaves on arbitrary frames") {
  std::mt19937_64 rng(sgtest::g_seed + 1);
  std::size_t accepted = 0;
  for (int iter = 0; iter < 200000; ++iter) {
    sgp_frame f;
    f.id = static_cast<std::uint16_t>(rng() % 0x900);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    union {
      sgp_state_cmd s; sgp_fault fa; sgp_tendon_cmd t; sgp_encoder e; sgp_grasp g;
      sgp_node_heartbeat nh; sgp_host_heartbeat hh; sgp_motor m; sgp_param_write pw;
      sgp_param_read pr; sgp_param_resp ps; sgp_version v;
    } out;
    int ok = 0;
    ok += sgp_unpack_state_cmd(&f, &out.s) == SGP_OK;
    ok += sgp_unpack_fault(&f, &out.fa) == SGP_OK;
    ok += sgp_unpack_tendon_cmd(&f, nullptr, &out.t) == SGP_OK;
    ok += sgp_unpack_encoder(&f, nullptr, &out.e) == SGP_OK;
    ok += sgp_unpack_grasp(&f, &out.g) == SGP_OK;
    ok += sgp_unpack_node_heartbeat(&f, &out.nh) == SGP_OK;
    ok += sgp_unpack_host_heartbeat(&f, &out.hh) == SGP_OK;
    ok += sgp_unpack_motor(&f, nullptr, &out.m) == SGP_OK;
    ok += sgp_unpack_param_write(&f, &out.pw) == SGP_OK;
    ok += sgp_unpack_param_read(&f, &out.pr) == SGP_OK;
    ok += sgp_unpack_param_resp(&f, &out.ps) == SGP_OK;
    ok += sgp_unpack_version(&f, &out.v) == SGP_OK;
    ok += sgp_unpack_version_req(&f) == SGP_OK;
    CHECK(ok <= 1);  // at most the one message the id names
    accepted += static_cast<std::size_t>(ok);
    sgp_e2e_receiver r;
    sgp_e2e_init(&r, 3);
    (void)sgp_e2e_check(&r, &f);
  }
  CHECK(accepted > 0);
}

namespace {
sgp_frame encoder_frame(std::uint8_t alive) {
  sgp_encoder e{alive, {100, 200}, {0, 0}, alive};
  sgp_frame f;
  REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
  return f;
}
}  // namespace

TEST_CASE("E2E receiver classifies crafted sequences") {
  sgp_e2e_receiver r;
  REQUIRE(sgp_e2e_init(&r, 3) == SGP_OK);
  auto check = [&](std::uint8_t alive) {
    const sgp_frame f = encoder_frame(alive);
    return sgp_e2e_check(&r, &f);
  };
  CHECK(check(7) == SGP_E2E_OK);             // first frame: any counter
  CHECK(check(8) == SGP_E2E_OK);
  CHECK(check(8) == SGP_E2E_REPEATED);
  CHECK(check(10) == SGP_E2E_OK_SOME_LOST);  // one lost
  CHECK(r.lost == 1);
  CHECK(check(13) == SGP_E2E_OK_SOME_LOST);  // two lost (delta 3 = max)
  CHECK(r.lost == 3);
  CHECK(check(1) == SGP_E2E_WRONG_SEQUENCE); // delta 4 > 3 (wraps 13 -> 1)
  CHECK(check(2) == SGP_E2E_OK);             // resynchronised
  CHECK(check(15) == SGP_E2E_WRONG_SEQUENCE);// going backwards = delta 13
  CHECK(check(0) == SGP_E2E_OK);             // wrap 15 -> 0
  sgp_frame bad = encoder_frame(1);
  bad.data[4] ^= 0x01;                       // one payload bit
  CHECK(sgp_e2e_check(&r, &bad) == SGP_E2E_WRONG_CRC);
  bad = encoder_frame(1);
  bad.id = sgp_make_id(1, SGP_CMD_ENCODER_F1);  // same payload, other data id
  CHECK(sgp_e2e_check(&r, &bad) == SGP_E2E_WRONG_CRC);
  CHECK(check(1) == SGP_E2E_OK);             // the CRC failures did not move the counter
  sgp_frame motor;
  sgp_motor m{0, 0, 0, 0, 0};
  REQUIRE(sgp_pack_motor(1, 0, &m, &motor) == SGP_OK);
  CHECK(sgp_e2e_check(&r, &motor) == SGP_E2E_NOT_PROTECTED);
  CHECK(r.ok == 5);
  CHECK(r.some_lost == 2);
  CHECK(r.repeated == 1);
  CHECK(r.wrong_sequence == 2);
  CHECK(r.wrong_crc == 2);
  CHECK(r.not_protected == 1);
  CHECK(sgp_e2e_accepted(SGP_E2E_OK_SOME_LOST));
  CHECK(!sgp_e2e_accepted(SGP_E2E_REPEATED));
  CHECK(std::strcmp(sgp_e2e_class_name(SGP_E2E_WRONG_CRC), "wrong crc") == 0);

  // every single-bit error of a protected frame is caught (CRC-8 detects all 1-bit errors)
  sgp_frame good = encoder_frame(3);
  for (int byte = 0; byte < good.len; ++byte)
    for (int bit = 0; bit < 8; ++bit) {
      sgp_e2e_receiver q;
      sgp_e2e_init(&q, 3);
      sgp_frame x = good;
      x.data[byte] = static_cast<std::uint8_t>(x.data[byte] ^ (1u << bit));
      CHECK(sgp_e2e_check(&q, &x) == SGP_E2E_WRONG_CRC);
    }
  sgp_e2e_receiver q;
  CHECK(sgp_e2e_init(&q, 0) == SGP_ERR_RANGE);
  CHECK(q.max_delta == 1);
  CHECK(sgp_e2e_init(&q, 15) == SGP_ERR_RANGE);
  CHECK(q.max_delta == 14);
  sgp_e2e_sender s{};
  for (int i = 0; i < 40; ++i) CHECK(sgp_e2e_next(&s) == i % 16);
}
