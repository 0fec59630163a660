// canlog/log_report.cpp — CSV rows, sidecar JSON and the text summary.
#include "log_report.hpp"

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "io/csv.hpp"
#include "io/output_file.hpp"

namespace slicegrasp {
namespace canlog {

int append_csv_rows(const LogFrame& f, const Decoded& d, std::string* out) {
  if (d.kind != Decoded::kEncoder) return 0;
  const std::string iface = hostio::csv_field(f.iface);
  char b[192];
  for (int j = 0; j < 2; ++j) {
    char joint[32] = "";
    if (d.joint_valid) std::snprintf(joint, sizeof joint, "%.6f", d.joint_rad[j]);
    const int n = std::snprintf(b, sizeof b, "%" PRId64 ".%06" PRId32 ",%u,%u,%d,%u,%.6f,%s,%u,%u,%s,", f.sec, f.usec,
                                static_cast<unsigned>(d.node), static_cast<unsigned>(d.finger), j,
                                static_cast<unsigned>(d.encoder.raw[j]), d.sensor_rad[j], joint,
                                static_cast<unsigned>(d.encoder.flags[j]), static_cast<unsigned>(d.encoder.sample),
                                sgp_e2e_class_name(d.e2e));
    out->append(b, static_cast<std::size_t>(n));
    out->append(iface);
    out->push_back('\n');
  }
  return 2;
}

std::string iso_utc_us(std::int64_t epoch_us) {
  std::int64_t s = epoch_us / 1000000, us = epoch_us % 1000000;
  if (us < 0) {
    us += 1000000;
    --s;
  }
  const auto sec = static_cast<std::time_t>(s);
  std::tm tm{};
  char b[80];
  if (gmtime_r(&sec, &tm) == nullptr || tm.tm_year > 9999 - 1900 || tm.tm_year < -1900) {
    std::snprintf(b, sizeof b, "%" PRId64 ".%06" PRId64 " s since the epoch", s, us);
  } else {
    std::snprintf(b, sizeof b, "%04d-%02d-%02dT%02d:%02d:%02d.%06" PRId64 "Z", tm.tm_year + 1900, tm.tm_mon + 1,
                  tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, us);
  }
  return b;
}

std::string iso_utc(double epoch_s) {
  return iso_utc_us(std::isfinite(epoch_s) && std::abs(epoch_s) < 9e12 ? std::llround(epoch_s * 1e6) : 0);
}

namespace {

double rate(const IdCount& c) {
  const std::int64_t span_us = c.last_us - c.first_us;
  return c.frames > 1 && span_us > 0 ? static_cast<double>(c.frames - 1) / (static_cast<double>(span_us) * 1e-6) : 0.0;
}

std::string id_name(const std::string& key) {
  if (key.size() != 5 || key[0] != '0') return "";
  const unsigned long id = std::strtoul(key.c_str(), nullptr, 16);
  std::uint8_t node = 0, cmd = 0;
  if (!sgp_split_id(static_cast<std::uint16_t>(id), &node, &cmd)) return "";
  return std::string(sgp_cmd_name(cmd)) + " node " + std::to_string(node);
}

std::string hex3(std::uint16_t id) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%03X", static_cast<unsigned>(id));
  return b;
}

}  // namespace

nlohmann::json stats_json(const LogStats& s) {
  using nlohmann::json;
  json j;
  json by_id = json::object();
  for (const auto& [bk, c] : s.by_id()) {
    const auto& [bus, k] = bk;
    json e = {{"frames", c.frames}, {"rate_hz", std::round(rate(c) * 1000) / 1000}};
    const std::string n = id_name(k);
    if (!n.empty()) e["name"] = n;
    by_id[s.label(bus) + k] = e;
  }
  j["frames"] = {{"total", s.total()},     {"data", s.data_frames()}, {"remote", s.rtr_frames()},
                 {"error", s.error_frames()}, {"fd", s.fd_frames()},   {"decode_errors", s.decode_errors()},
                 {"out_of_order", s.out_of_order()}, {"by_id", by_id}};
  json nodes = json::array(), versions = json::object(), zeros = json::object();
  const bool several = s.buses().size() > 1;
  for (const auto& [bn, n] : s.nodes()) {
    const auto& [bus, id] = bn;
    const std::string key = s.label(bus) + std::to_string(id);
    if (several) nodes.push_back(key);  // "can1 1"
    else nodes.push_back(id);
    if (n.have_version) {
      const sgp_version& v = n.version;
      versions[key] = {
          {"protocol", std::to_string(v.protocol_major) + "." + std::to_string(v.protocol_minor)},
          {"firmware", std::to_string(v.firmware[0]) + "." + std::to_string(v.firmware[1]) + "." +
                           std::to_string(v.firmware[2])},
          {"hardware", v.hardware}};
    }
    if (n.calibrated()) zeros[key] = {{n.zero[0][0], n.zero[0][1]}, {n.zero[1][0], n.zero[1][1]}};
  }
  j["interfaces"] = s.buses();
  j["node_ids_seen"] = nodes;
  j["protocol"] = {{"host", std::to_string(SGP_PROTOCOL_MAJOR) + "." + std::to_string(SGP_PROTOCOL_MINOR)},
                   {"nodes", versions}};
  j["encoder_calibration"] = {{"counts_per_rev", SGP_ENCODER_COUNTS},
                              {"rad_per_count", kRadPerCount},
                              {"zero_raw_by_node", zeros},
                              {"note", "zero_raw[finger][joint] from PARAM_RESP 9..12 (HOME); joint angle = open "
                                       "angle + wrap(raw - zero) * rad_per_count"}};
  json streams = json::object();
  for (const auto& [bk, st] : s.streams()) {
    const auto& [bus, k] = bk;
    streams[s.label(bus) + "node" + std::to_string(k / 2) + ".finger" + std::to_string(k % 2)] = {
        {"frames", st.frames},          {"gaps", st.gaps},
        {"missing_samples", st.missing}, {"repeated", st.repeated}, {"refused_e2e", st.refused},
        {"flagged_proximal", st.flagged[0]}, {"flagged_distal", st.flagged[1]},
        {"contiguous", st.gaps == 0 && st.repeated == 0}};
  }
  j["sample_counter"] = streams;
  json e2e = json::object();
  for (const auto& [bid, r] : s.e2e()) {
    e2e[s.label(bid.first) + hex3(bid.second)] = {{"ok", r.ok},
                     {"some_lost", r.some_lost},
                     {"lost", r.lost},
                     {"wrong_crc", r.wrong_crc},
                     {"repeated", r.repeated},
                     {"wrong_sequence", r.wrong_sequence},
                     {"wrong_length", r.not_protected}};
  }
  j["e2e"] = e2e;
  return j;
}

void print_summary(const LogStats& s, std::FILE* out) {
  const double span = static_cast<double>(s.last_us() - s.first_us()) * 1e-6;
  std::fprintf(out, "frames %" PRIu64 " (data %" PRIu64 ", remote %" PRIu64 ", error %" PRIu64 ", fd %" PRIu64
               "), decode errors %" PRIu64 ", span %.3f s\n",
               s.total(), s.data_frames(), s.rtr_frames(), s.error_frames(), s.fd_frames(), s.decode_errors(), span);
  if (s.total() > 0)
    std::fprintf(out, "from %s to %s\n", iso_utc_us(s.first_us()).c_str(), iso_utc_us(s.last_us()).c_str());
  if (s.out_of_order() > 0)
    std::fprintf(out,
                 "warning: %" PRIu64 " frames are stamped earlier than the frame before them (the span and the rates "
                 "run from the earliest stamp to the latest)\n",
                 s.out_of_order());
  if (s.drop_reports() > 0)
    std::fprintf(out,
                 "warning: the kernel dropped %" PRIu64 " frames before candump read them (%" PRIu64
                 " DROPCOUNT lines): the log misses them\n",
                 s.kernel_drops(), s.drop_reports());
  // with several interfaces every line starts with its interface's name
  for (const auto& [bk, c] : s.by_id()) {
    const auto& [bus, k] = bk;
    const std::string n = id_name(k);
    std::fprintf(out, "%sid %-14s %-24s %10" PRIu64 " frames %9.1f Hz\n", s.label(bus).c_str(), k.c_str(), n.c_str(),
                 c.frames, rate(c));
  }
  for (const auto& [bk, st] : s.streams()) {
    const auto& [bus, k] = bk;
    std::fprintf(out,
                 "%sencoder node %d finger %d: %" PRIu64 " frames, %" PRIu64 " gaps (%" PRIu64
                 " samples missing), %" PRIu64 " repeated, %" PRIu64
                 " refused by E2E (arrived, unusable), flagged proximal %" PRIu64 " distal %" PRIu64 "\n",
                 s.label(bus).c_str(), k / 2, k % 2, st.frames, st.gaps, st.missing, st.repeated, st.refused,
                 st.flagged[0], st.flagged[1]);
  }
  for (const auto& [bid, r] : s.e2e())
    std::fprintf(out,
                 "%se2e %s: ok %u, some lost %u (lost %u), wrong crc %u, repeated %u, wrong sequence %u, wrong length %u\n",
                 s.label(bid.first).c_str(), hex3(bid.second).c_str(), r.ok, r.some_lost, r.lost, r.wrong_crc,
                 r.repeated, r.wrong_sequence, r.not_protected);
}

bool write_text_file(const std::string& path, const std::string& text, const char* what, std::string* err) {
  try {
    hostio::OutputFile f;
    f.open(path, what);
    f.stream() << text;
    f.commit();
    return true;
  } catch (const std::runtime_error& e) {
    *err = e.what();
    return false;
  }
}

}  // namespace canlog
}  // namespace slicegrasp
