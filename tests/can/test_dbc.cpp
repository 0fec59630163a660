// test_dbc.cpp — firmware_proto/slicegrasp.dbc describes exactly what the codec writes.
//
// The test parses the DBC file itself (BO_, SG_ with multiplexing, SIG_VALTYPE_),
// then, for every message, builds random frames from the DBC's signal
// definitions alone (start bit, length, sign, scale, range), and demands that
//  * the codec accepts them and decodes every signal to the DBC's physical value;
//  * packing the decoded struct again gives the same bytes (no bit the DBC does
//    not describe is written, none it describes is dropped);
//  * the DBC's CRC / Alive signals sit where the codec's E2E layout puts them;
//  * the DBC has one message per command, with the codec's DLC and name.
// (Debian 12 has no python3-cantools, so no second DBC reader is used.)
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "slicegrasp_proto/e2e.h"
#include "slicegrasp_proto/protocol.h"
#include "support/seed.hpp"

namespace {

struct Signal {
  std::string name;
  int start = 0, len = 0;
  bool is_signed = false, is_float = false;
  int mux = -1;            // >= 0: present only when the multiplexor equals this
  bool multiplexor = false;
  double scale = 1, offset = 0, min = 0, max = 0;
};
struct Message {
  unsigned id = 0;
  std::string name;
  int dlc = 0;
  std::vector<Signal> signals;
};

std::map<unsigned, Message> parse_dbc(const std::string& path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in.good(), "cannot open " << path);
  std::map<unsigned, Message> msgs;
  Message* cur = nullptr;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "BO_" && line.rfind(kw, 0) == 0) {
      Message m;
      std::string name, sender;
      char colon;
      ls >> m.id >> name >> m.dlc >> sender;
      (void)colon;
      REQUIRE(!name.empty());
      REQUIRE(name.back() == ':');
      m.name = name.substr(0, name.size() - 1);
      cur = &(msgs[m.id] = m);
    } else if (kw == "SG_") {
      REQUIRE(cur != nullptr);
      Signal s;
      std::string tok;
      ls >> s.name >> tok;
      if (tok == "M") {
        s.multiplexor = true;
        ls >> tok;
      } else if (tok.size() > 1 && tok[0] == 'm') {
        s.mux = std::stoi(tok.substr(1));
        ls >> tok;
      }
      REQUIRE(tok == ":");
      std::string layout, factor, range;
      ls >> layout >> factor >> range;
      // start|len@1+
      const auto bar = layout.find('|'), at = layout.find('@');
      s.start = std::stoi(layout.substr(0, bar));
      s.len = std::stoi(layout.substr(bar + 1, at - bar - 1));
      REQUIRE_MESSAGE(layout[at + 1] == '1', "only Intel byte order is used: " << line);
      s.is_signed = layout[at + 2] == '-';
      const auto comma = factor.find(',');
      s.scale = std::stod(factor.substr(1, comma - 1));
      s.offset = std::stod(factor.substr(comma + 1, factor.size() - comma - 2));
      const auto rbar = range.find('|');
      s.min = std::stod(range.substr(1, rbar - 1));
      s.max = std::stod(range.substr(rbar + 1, range.size() - rbar - 2));
      cur->signals.push_back(s);
    } else if (kw == "SIG_VALTYPE_" && line.rfind(kw, 0) == 0) {  // not the NS_ list entry
      unsigned id;
      std::string name, colon;
      int type;
      ls >> id >> name >> colon >> type;
      REQUIRE(msgs.count(id) == 1);
      bool found = false;
      for (auto& s : msgs[id].signals)
        if (s.name == name) {
          s.is_float = type == 1;
          found = true;
        }
      REQUIRE_MESSAGE(found, "SIG_VALTYPE_ of unknown signal " << name);
    }
  }
  return msgs;
}

std::uint64_t bits_of(const sgp_frame& f) {
  std::uint64_t v = 0;
  for (int i = 0; i < f.len && i < 8; ++i) v |= std::uint64_t(f.data[i]) << (8 * i);
  return v;
}

double dbc_decode(const Signal& s, const sgp_frame& f) {
  const std::uint64_t raw = (bits_of(f) >> s.start) & ((s.len == 64 ? 0 : (std::uint64_t(1) << s.len)) - 1);
  if (s.is_float) {
    float x;
    const auto u = static_cast<std::uint32_t>(raw);
    std::memcpy(&x, &u, 4);
    return x;
  }
  double v = double(raw);
  if (s.is_signed && (raw >> (s.len - 1)) & 1u) v -= std::ldexp(1.0, s.len);
  return v * s.scale + s.offset;
}

void dbc_encode_raw(const Signal& s, std::uint64_t raw, sgp_frame* f) {
  std::uint64_t v = bits_of(*f);
  const std::uint64_t mask = ((std::uint64_t(1) << s.len) - 1) << s.start;
  v = (v & ~mask) | ((raw << s.start) & mask);
  for (int i = 0; i < f->len && i < 8; ++i) f->data[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

bool active(const Message& m, const Signal& s, const sgp_frame& f) {
  if (s.mux < 0) return true;
  for (const auto& x : m.signals)
    if (x.multiplexor) return int(dbc_decode(x, f)) == s.mux;
  return false;
}

// The codec's view of a frame: every decoded field under its DBC signal name.
// Returns false when the codec rejects the frame.
bool codec_fields(const sgp_frame& f, std::map<std::string, double>* out) {
  auto& o = *out;
  std::uint8_t node = 0, cmd = 0, finger = 0;
  REQUIRE(sgp_split_id(f.id, &node, &cmd));
  switch (cmd) {
    case SGP_CMD_STATE: {
      sgp_state_cmd m;
      if (sgp_unpack_state_cmd(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["Command"] = m.command;
      return true;
    }
    case SGP_CMD_FAULT: {
      sgp_fault m;
      if (sgp_unpack_fault(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["ErrorCode"] = m.code; o["ErrorRegister"] = m.error_register;
      o["Source"] = m.source; o["Detail"] = m.detail;
      return true;
    }
    case SGP_CMD_TENDON_F0: case SGP_CMD_TENDON_F1: {
      sgp_tendon_cmd m;
      if (sgp_unpack_tendon_cmd(&f, &finger, &m) != SGP_OK) return false;
      CHECK(finger == cmd - SGP_CMD_TENDON_F0);
      o["Alive"] = m.alive; o["Mode"] = m.mode;
      if (m.mode == SGP_MODE_POSITION) o["SetpointPosition"] = m.setpoint;
      if (m.mode == SGP_MODE_VELOCITY) o["SetpointVelocity"] = m.setpoint;
      if (m.mode == SGP_MODE_TENSION) o["SetpointTension"] = m.setpoint;
      o["MaxVelocity"] = m.max_velocity_mps; o["MaxTension"] = m.max_tension_n;
      return true;
    }
    case SGP_CMD_ENCODER_F0: case SGP_CMD_ENCODER_F1: {
      sgp_encoder m;
      if (sgp_unpack_encoder(&f, &finger, &m) != SGP_OK) return false;
      CHECK(finger == cmd - SGP_CMD_ENCODER_F0);
      o["Alive"] = m.alive; o["ProximalRaw"] = m.raw[0]; o["DistalRaw"] = m.raw[1];
      const char* joint[2] = {"Proximal", "Distal"};
      for (int j = 0; j < 2; ++j) {
        o[std::string(joint[j]) + "Parity"] = (m.flags[j] & SGP_ENC_PARITY) != 0;
        o[std::string(joint[j]) + "MagnetLow"] = (m.flags[j] & SGP_ENC_MAGNET_LOW) != 0;
        o[std::string(joint[j]) + "MagnetHigh"] = (m.flags[j] & SGP_ENC_MAGNET_HIGH) != 0;
        o[std::string(joint[j]) + "Stale"] = (m.flags[j] & SGP_ENC_STALE) != 0;
      }
      o["SampleCounter"] = m.sample;
      return true;
    }
    case SGP_CMD_GRASP: {
      sgp_grasp m;
      if (sgp_unpack_grasp(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["Finger0State"] = m.state[0]; o["Finger1State"] = m.state[1];
      o["Finger0Stalled"] = m.stalled[0]; o["Finger1Stalled"] = m.stalled[1];
      return true;
    }
    case SGP_CMD_NODE_HEARTBEAT: {
      sgp_node_heartbeat m;
      if (sgp_unpack_node_heartbeat(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["State"] = m.state; o["Faults"] = m.faults; o["ModeF0"] = m.mode[0];
      o["ModeF1"] = m.mode[1]; o["Rejected"] = m.rejected; o["LastReject"] = m.last_reject;
      return true;
    }
    case SGP_CMD_HOST_HEARTBEAT: {
      sgp_host_heartbeat m;
      if (sgp_unpack_host_heartbeat(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["HostState"] = m.host_state;
      return true;
    }
    case SGP_CMD_MOTOR_F0: case SGP_CMD_MOTOR_F1: {
      sgp_motor m;
      if (sgp_unpack_motor(&f, &finger, &m) != SGP_OK) return false;
      CHECK(finger == cmd - SGP_CMD_MOTOR_F0);
      o["Position"] = m.position_m; o["Velocity"] = m.velocity_mps; o["Current"] = m.current_a;
      o["Temperature"] = m.temperature_c; o["SupplyVoltage"] = m.supply_v;
      return true;
    }
    case SGP_CMD_PARAM_WRITE: {
      sgp_param_write m;
      if (sgp_unpack_param_write(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["Index"] = m.index; o["Value"] = m.value;
      return true;
    }
    case SGP_CMD_PARAM_READ: {
      sgp_param_read m;
      if (sgp_unpack_param_read(&f, &m) != SGP_OK) return false;
      o["Alive"] = m.alive; o["Index"] = m.index;
      return true;
    }
    case SGP_CMD_PARAM_RESP: {
      sgp_param_resp m;
      if (sgp_unpack_param_resp(&f, &m) != SGP_OK) return false;
      o["Index"] = m.index; o["Status"] = m.status; o["Value"] = m.value;
      return true;
    }
    case SGP_CMD_VERSION_REQ:
      return sgp_unpack_version_req(&f) == SGP_OK;
    case SGP_CMD_VERSION: {
      sgp_version m;
      if (sgp_unpack_version(&f, &m) != SGP_OK) return false;
      o["ProtocolMajor"] = m.protocol_major; o["ProtocolMinor"] = m.protocol_minor;
      o["FirmwareMajor"] = m.firmware[0]; o["FirmwareMinor"] = m.firmware[1];
      o["FirmwarePatch"] = m.firmware[2]; o["Hardware"] = m.hardware; o["NodeId"] = m.node_id;
      o["BootReason"] = m.boot_reason;
      return true;
    }
    default:
      FAIL("unknown command " << int(cmd));
  }
  return false;
}

// Packs the codec's decoding of `f` again (the inverse of codec_fields).
sgp_frame repack(const sgp_frame& f) {
  std::uint8_t node = 0, cmd = 0, finger = 0;
  REQUIRE(sgp_split_id(f.id, &node, &cmd));
  sgp_frame g{};
  sgp_status s = SGP_ERR_ID;
  switch (cmd) {
    case SGP_CMD_STATE: { sgp_state_cmd m; sgp_unpack_state_cmd(&f, &m); s = sgp_pack_state_cmd(node, &m, &g); break; }
    case SGP_CMD_FAULT: { sgp_fault m; sgp_unpack_fault(&f, &m); s = sgp_pack_fault(node, &m, &g); break; }
    case SGP_CMD_TENDON_F0: case SGP_CMD_TENDON_F1: {
      sgp_tendon_cmd m; sgp_unpack_tendon_cmd(&f, &finger, &m); s = sgp_pack_tendon_cmd(node, finger, &m, &g); break; }
    case SGP_CMD_ENCODER_F0: case SGP_CMD_ENCODER_F1: {
      sgp_encoder m; sgp_unpack_encoder(&f, &finger, &m); s = sgp_pack_encoder(node, finger, &m, &g); break; }
    case SGP_CMD_GRASP: { sgp_grasp m; sgp_unpack_grasp(&f, &m); s = sgp_pack_grasp(node, &m, &g); break; }
    case SGP_CMD_NODE_HEARTBEAT: { sgp_node_heartbeat m; sgp_unpack_node_heartbeat(&f, &m); s = sgp_pack_node_heartbeat(node, &m, &g); break; }
    case SGP_CMD_HOST_HEARTBEAT: { sgp_host_heartbeat m; sgp_unpack_host_heartbeat(&f, &m); s = sgp_pack_host_heartbeat(node, &m, &g); break; }
    case SGP_CMD_MOTOR_F0: case SGP_CMD_MOTOR_F1: {
      sgp_motor m; sgp_unpack_motor(&f, &finger, &m); s = sgp_pack_motor(node, finger, &m, &g); break; }
    case SGP_CMD_PARAM_WRITE: { sgp_param_write m; sgp_unpack_param_write(&f, &m); s = sgp_pack_param_write(node, &m, &g); break; }
    case SGP_CMD_PARAM_READ: { sgp_param_read m; sgp_unpack_param_read(&f, &m); s = sgp_pack_param_read(node, &m, &g); break; }
    case SGP_CMD_PARAM_RESP: { sgp_param_resp m; sgp_unpack_param_resp(&f, &m); s = sgp_pack_param_resp(node, &m, &g); break; }
    case SGP_CMD_VERSION_REQ: s = sgp_pack_version_req(node, &g); break;
    case SGP_CMD_VERSION: { sgp_version m; sgp_unpack_version(&f, &m); s = sgp_pack_version(node, &m, &g); break; }
    default: break;
  }
  REQUIRE(s == SGP_OK);
  return g;
}

}  // namespace

TEST_CASE("the DBC matches the codec, signal by signal") {
  const auto msgs = parse_dbc(SLICEGRASP_SOURCE_DIR "/firmware_proto/slicegrasp.dbc");
  REQUIRE(msgs.size() == SGP_CMD_COUNT);
  std::mt19937_64 rng(sgtest::g_seed + 7);
  std::size_t signals_checked = 0;
  for (std::uint8_t cmd = 0; cmd < SGP_CMD_COUNT; ++cmd) {
    const unsigned id = sgp_make_id(1, cmd);  // the DBC describes node 1
    REQUIRE_MESSAGE(msgs.count(id) == 1, "DBC has no message " << id);
    const Message& m = msgs.at(id);
    CAPTURE(m.name);
    CHECK(m.name == sgp_cmd_name(cmd));
    CHECK(m.dlc == sgp_cmd_length(cmd));
    std::uint8_t crc_byte = 0, ctr_byte = 0;
    const bool e2e = sgp_cmd_e2e_layout(cmd, &crc_byte, &ctr_byte) != 0;
    bool has_crc = false, has_alive = false;
    for (const auto& s : m.signals) {
      CHECK(s.start + s.len <= 8 * m.dlc);
      if (s.name == "CRC") { has_crc = true; CHECK(s.start == 8 * crc_byte); CHECK(s.len == 8); }
      if (s.name == "Alive") { has_alive = true; CHECK(s.start == 8 * ctr_byte); CHECK(s.len == 4); }
    }
    CHECK(has_crc == e2e);
    CHECK(has_alive == e2e);

    int accepted = 0;
    const int trials = 400;
    for (int t = 0; t < trials; ++t) {
      sgp_frame f{};
      f.id = static_cast<std::uint16_t>(id);
      f.len = static_cast<std::uint8_t>(m.dlc);
      // the multiplexor first, then every signal that is active for its value
      for (int pass = 0; pass < 2; ++pass)
        for (const auto& s : m.signals) {
          if ((pass == 0) != s.multiplexor || s.name == "CRC") continue;
          if (pass == 1 && !active(m, s, f)) continue;
          std::uint64_t raw;
          if (s.is_float) {
            const float v = std::uniform_real_distribution<float>(-1e6f, 1e6f)(rng);
            std::uint32_t u;
            std::memcpy(&u, &v, 4);
            raw = u;
          } else {
            // a raw value whose physical value lies in the DBC's [min, max]
            const double lo = std::ceil((s.min - s.offset) / s.scale - 1e-9);
            const double hi = std::floor((s.max - s.offset) / s.scale + 1e-9);
            const auto r = std::uniform_int_distribution<long long>(static_cast<long long>(lo),
                                                                    static_cast<long long>(hi))(rng);
            raw = static_cast<std::uint64_t>(r);
          }
          dbc_encode_raw(s, raw, &f);
        }
      if (cmd == SGP_CMD_VERSION) f.data[6] = 1;  // node id byte must equal the id's node
      if (e2e) REQUIRE(sgp_e2e_protect(&f, f.data[ctr_byte] & 0x0F) == SGP_OK);
      std::map<std::string, double> fields;
      if (!codec_fields(f, &fields)) continue;  // e.g. tension above max tension: codec rule
      ++accepted;
      for (const auto& s : m.signals) {
        if (s.name == "CRC" || !active(m, s, f)) continue;
        CAPTURE(s.name);
        REQUIRE(fields.count(s.name) == 1);
        const double want = dbc_decode(s, f);
        CHECK(fields[s.name] == doctest::Approx(want).epsilon(1e-6).scale(s.scale));
        ++signals_checked;
      }
      // every field the codec reports is a DBC signal active in this frame
      std::size_t active_count = 0;
      for (const auto& s : m.signals)
        if (s.name != "CRC" && active(m, s, f)) ++active_count;
      CHECK(fields.size() == active_count);
      const sgp_frame g = repack(f);
      CHECK(g.len == f.len);
      CHECK(std::memcmp(g.data, f.data, f.len) == 0);
    }
    CHECK(accepted > trials / 4);
  }
  MESSAGE("signals checked: " << signals_checked);
  CHECK(signals_checked > 10000);
}
