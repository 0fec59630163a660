// canlog/log_stats.cpp — frame accounting and decoding through firmware_proto.
#include "log_stats.hpp"

#include <algorithm>
#include <cstdio>

#include "slicegrasp/gripper.hpp"

namespace slicegrasp {
namespace canlog {
namespace {

sgp_frame to_sgp(const LogFrame& f) noexcept {
  sgp_frame s{};
  s.id = static_cast<std::uint16_t>(f.id());
  s.len = f.len;
  for (int i = 0; i < 8 && i < f.len; ++i) s.data[i] = f.data[i];
  return s;
}

// The 8-bit sample counter's continuity of one stream (see the header).
void account(SampleStream& st, const sgp_encoder& e) noexcept {
  ++st.frames;
  if (st.have_last) {
    const std::uint8_t delta = static_cast<std::uint8_t>(e.sample - st.last);
    if (delta == 0) {
      ++st.repeated;
    } else if (delta > 1) {
      ++st.gaps;
      st.missing += static_cast<std::uint64_t>(delta - 1);
    }
  }
  st.have_last = true;
  st.last = e.sample;
  for (int j = 0; j < 2; ++j)
    if (e.flags[j] != 0) ++st.flagged[j];
}

}  // namespace

int wrap_counts(int d) noexcept {
  d %= 16384;
  if (d >= 8192) d -= 16384;
  if (d < -8192) d += 16384;
  return d;
}

LogStats::LogStats() = default;

int LogStats::bus_of(const std::string& iface) {
  // a handful of interfaces at most: a linear search beats a map here
  for (std::size_t i = 0; i < buses_.size(); ++i)
    if (buses_[i] == iface) return static_cast<int>(i);
  buses_.push_back(iface);
  return static_cast<int>(buses_.size() - 1);
}

std::string LogStats::label(int bus) const {
  const auto b = static_cast<std::size_t>(bus);
  return buses_.size() > 1 && bus >= 0 && b < buses_.size() ? buses_[b] + " " : "";
}

std::string LogStats::id_key(const LogFrame& f) {
  char b[32];
  if (f.is_error()) {
    std::snprintf(b, sizeof b, "err:0x%08X", static_cast<unsigned>(f.id()));
  } else if (f.is_extended()) {
    std::snprintf(b, sizeof b, "%s0x%08Xx", f.fd ? "fd:" : f.is_rtr() ? "rtr:" : "", static_cast<unsigned>(f.id()));
  } else {
    std::snprintf(b, sizeof b, "%s0x%03X", f.fd ? "fd:" : f.is_rtr() ? "rtr:" : "", static_cast<unsigned>(f.id()));
  }
  return b;
}

Decoded LogStats::add(const LogFrame& f) {
  Decoded d;
  const std::int64_t t = f.time_us();
  if (total_ == 0) {
    first_us_ = last_us_ = t;
  } else {
    if (t < prev_us_) ++out_of_order_;
    first_us_ = std::min(first_us_, t);
    last_us_ = std::max(last_us_, t);
  }
  prev_us_ = t;
  ++total_;
  const int bus = bus_of(f.iface);
  d.bus = bus;
  IdCount& c = by_id_[{bus, id_key(f)}];
  if (c.frames == 0) {
    c.first_us = c.last_us = t;
  } else {
    c.first_us = std::min(c.first_us, t);
    c.last_us = std::max(c.last_us, t);
  }
  ++c.frames;
  if (f.is_error()) {
    ++err_;
    return d;
  }
  if (f.fd) {
    ++fd_;
    return d;
  }
  if (f.is_rtr()) {
    ++rtr_;
    return d;
  }
  ++data_;
  if (f.is_extended()) return d;
  std::uint8_t node = 0, cmd = 0;
  if (!sgp_split_id(static_cast<std::uint16_t>(f.id()), &node, &cmd)) return d;
  NodeInfo& ni = nodes_[{bus, node}];
  const sgp_frame s = to_sgp(f);
  d.node = node;
  if (sgp_cmd_is_e2e(cmd)) {
    auto it = e2e_.find({bus, s.id});
    if (it == e2e_.end()) {
      sgp_e2e_receiver r{};
      sgp_e2e_init(&r, 3);
      it = e2e_.emplace(std::make_pair(bus, s.id), r).first;
    }
    d.e2e = sgp_e2e_check(&it->second, &s);
    if (d.e2e == SGP_E2E_NOT_PROTECTED) {  // the right id with the wrong DLC: one decode error
      ++decode_errors_;
      return d;
    }
    // The protocol's rule: a frame the E2E check refuses (wrong CRC, repeated,
    // out of sequence) is not used. It is still decoded for the CSV, which
    // marks its class, but it feeds no calibration, no counter continuity and
    // no plot.
    d.usable = sgp_e2e_accepted(d.e2e) != 0;
  }
  switch (cmd) {
    case SGP_CMD_VERSION: {
      sgp_version v{};
      if (sgp_unpack_version(&s, &v) == SGP_OK) {
        if (!d.usable) break;
        ni.have_version = true;
        ni.version = v;
      } else {
        ++decode_errors_;
      }
      break;
    }
    case SGP_CMD_PARAM_RESP: {
      sgp_param_resp r{};
      if (sgp_unpack_param_resp(&s, &r) != SGP_OK) {
        ++decode_errors_;
        break;
      }
      if (d.usable && r.status == SGP_PARAM_OK && r.index >= SGP_PARAM_ZERO_RAW_F0P && r.index <= SGP_PARAM_ZERO_RAW_F1D &&
          r.value >= 0.0f && r.value < 16384.0f) {
        const int k = r.index - SGP_PARAM_ZERO_RAW_F0P;
        ni.have_zero[k / 2][k % 2] = true;
        ni.zero[k / 2][k % 2] = static_cast<std::uint16_t>(r.value);
      }
      break;
    }
    case SGP_CMD_ENCODER_F0:
    case SGP_CMD_ENCODER_F1: {
      std::uint8_t finger = 0;
      sgp_encoder e{};
      if (sgp_unpack_encoder(&s, &finger, &e) != SGP_OK) {
        ++decode_errors_;
        break;
      }
      d.kind = Decoded::kEncoder;
      d.finger = finger;
      d.encoder = e;
      if (d.usable) {
        account(streams_[{bus, node * 2 + finger}], e);
      } else {
        ++streams_[{bus, node * 2 + finger}].refused;  // the id's finger: the payload is not trusted
      }
      d.joint_valid = ni.calibrated();
      static const GripperModel g = default_gripper();
      const double open[2] = {static_cast<double>(g.finger.open_proximal), static_cast<double>(g.finger.open_distal)};
      for (int j = 0; j < 2; ++j) {
        d.sensor_rad[j] = e.raw[j] * kRadPerCount;
        if (d.joint_valid)
          d.joint_rad[j] = open[j] + wrap_counts(int(e.raw[j]) - int(ni.zero[finger][j])) * kRadPerCount;
      }
      break;
    }
    case SGP_CMD_MOTOR_F0:
    case SGP_CMD_MOTOR_F1: {
      std::uint8_t finger = 0;
      sgp_motor m{};
      if (sgp_unpack_motor(&s, &finger, &m) != SGP_OK) {
        ++decode_errors_;
        break;
      }
      d.kind = Decoded::kMotor;
      d.finger = finger;
      d.motor = m;
      break;
    }
    default:
      break;
  }
  return d;
}

}  // namespace canlog
}  // namespace slicegrasp
