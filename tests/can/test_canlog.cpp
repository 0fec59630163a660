// test_canlog.cpp — the logger's parts that need no CAN interface (host_tools/canlog).
//
// Independent answers: candump -l lines written out by hand from can-utils'
// documented format (lib.h: "123#DEADBEEF", "12345678#R5", "123##1..."; the
// HIL suite also compares with candump's own output and python-can's reader);
// sample-counter and alive-counter sequences crafted with known gaps; the
// kernel's own refusal to write (/dev/full: ENOSPC; RLIMIT_FSIZE: a short write
// at a known byte) for the line file's accounting.
#include <doctest/doctest.h>

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "candump_line.hpp"
#include "line_file.hpp"
#include "log_report.hpp"
#include "log_stats.hpp"
#include "offline.hpp"
#include "support/seed.hpp"
#include "svg_plot.hpp"

using namespace slicegrasp::canlog;

namespace {

LogFrame frame(std::uint32_t can_id, std::initializer_list<int> bytes, std::int64_t sec = 1700000000,
               std::int32_t usec = 123456) {
  LogFrame f;
  f.sec = sec;
  f.usec = usec;
  f.iface = "vcan0";
  f.can_id = can_id;
  for (int b : bytes) f.data[f.len++] = static_cast<std::uint8_t>(b);
  return f;
}

LogFrame from_sgp(const sgp_frame& s, std::int64_t usec_total) {
  LogFrame f;
  f.sec = usec_total / 1000000;
  f.usec = static_cast<std::int32_t>(usec_total % 1000000);
  f.iface = "vcan0";
  f.can_id = s.id;
  f.len = s.len;
  for (int i = 0; i < s.len; ++i) f.data[i] = s.data[i];
  return f;
}

std::string tmp_path(const char* name) {
  return std::string("/tmp/slicegrasp-canlog-test-") + std::to_string(getpid()) + "-" + name;
}

// decode() with its summary to /dev/null and its messages into *msg.
int decode_to(const DecodeOptions& o, std::string* msg) {
  char buf[2048] = {};
  std::FILE* mem = fmemopen(buf, sizeof buf - 1, "w");
  std::FILE* devnull = std::fopen("/dev/null", "w");
  const int rc = decode(o, devnull, mem);
  std::fclose(mem);
  std::fclose(devnull);
  *msg = buf;
  return rc;
}

}  // namespace

TEST_CASE("candump -l lines: the forms can-utils writes") {
  CHECK(format_line(frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF})) == "(1700000000.123456) vcan0 123#DEADBEEF\n");
  CHECK(format_line(frame(0x02E, {})) == "(1700000000.123456) vcan0 02E#\n");
  CHECK(format_line(frame(0x12345678u | kEffFlag, {0x00})) == "(1700000000.123456) vcan0 12345678#00\n");
  CHECK(format_line(frame(0x00000001u | kEffFlag, {})) == "(1700000000.123456) vcan0 00000001#\n");
  LogFrame r = frame(0x123 | kRtrFlag, {});
  CHECK(format_line(r) == "(1700000000.123456) vcan0 123#R\n");
  r.len = 5;
  CHECK(format_line(r) == "(1700000000.123456) vcan0 123#R5\n");
  CHECK(format_line(frame(kErrFlag | 0x40u, {0, 0, 0, 0, 0, 0, 0, 0})) ==
        "(1700000000.123456) vcan0 20000040#0000000000000000\n");
  LogFrame fd = frame(0x123, {0x11, 0x22, 0x33});
  fd.fd = true;
  fd.fd_flags = 1;
  CHECK(format_line(fd) == "(1700000000.123456) vcan0 123##1112233\n");
  // candump -8 (can-utils 2021.08 on): 8 bytes sent with a raw DLC of 9..15, "_X"
  LogFrame raw = frame(0x123, {0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77});
  raw.len8_dlc = 0xC;
  CHECK(format_line(raw) == "(1700000000.123456) vcan0 123#0011223344556677_C\n");
  LogFrame rr = frame(0x123 | kRtrFlag, {});
  rr.len = 8;
  rr.len8_dlc = 9;
  CHECK(format_line(rr) == "(1700000000.123456) vcan0 123#R8_9\n");
  rr.len = 7;  // no raw DLC below 8 bytes: not written
  CHECK(format_line(rr) == "(1700000000.123456) vcan0 123#R7\n");
  // small seconds are zero padded to 10 digits, microseconds to 6
  CHECK(format_line(frame(0x7FF, {0xab}, 12, 7)) == "(0000000012.000007) vcan0 7FF#AB\n");
}

TEST_CASE("candump -l lines: candump's padding of several interfaces and its -x direction are read") {
  // candump.c (can-utils 2020.11, Debian 12) writes a log line as
  // "(%010lu.%06lu) %*s %s%s": the name right-aligned to the longest name it
  // records, then the frame, then -x's " R" / " T". Lines made with that format:
  char line[128];
  std::snprintf(line, sizeof line, "(%010lu.%06lu) %*s %s%s", 1700000000ul, 5ul, 6, "can0", "024#AB00E803", "");
  LogFrame f;
  ParseError e;
  REQUIRE_MESSAGE(parse_line(line, &f, &e), e.message);
  CHECK(f.iface == "can0");
  CHECK(f.id() == 0x024);
  CHECK(f.len == 4);
  CHECK(f.direction == 0);
  std::snprintf(line, sizeof line, "(%010lu.%06lu) %*s %s%s", 1700000000ul, 6ul, 6, "vcan10", "123#R", " T");
  REQUIRE_MESSAGE(parse_line(line, &f, &e), e.message);
  CHECK(f.iface == "vcan10");
  CHECK(f.is_rtr());
  CHECK(f.direction == 'T');
  CHECK(format_line(f) == std::string(line) + "\n");  // the direction is kept both ways
  std::snprintf(line, sizeof line, "(%010lu.%06lu) %*s %s%s", 1700000000ul, 7ul, 5, "can1", "02E#", " R");
  REQUIRE_MESSAGE(parse_line(line, &f, &e), e.message);
  CHECK(f.len == 0);
  CHECK(f.direction == 'R');
  // still refused: other trailing text, and a name missing after the padding
  CHECK_FALSE(parse_line("(1700000000.000001) vcan0 123#00 X", &f, &e));
  CHECK(e.column == 33);
  CHECK_FALSE(parse_line("(1700000000.000001)    ", &f, &e));
  CHECK(e.message == "expected an interface name after the timestamp");
}

TEST_CASE("candump -l lines: parse what the formatter writes, randomized round trip") {
  std::mt19937_64 rng(sgtest::g_seed);
  const int fd_lens[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int n = 0; n < 5000; ++n) {
    LogFrame f;
    f.sec = static_cast<std::int64_t>(rng() % 5000000000ull);
    f.usec = static_cast<std::int32_t>(rng() % 1000000);
    f.iface = (rng() & 1) ? "vcan0" : "can_long_name12";
    const int kind = static_cast<int>(rng() % 5);
    if (kind == 0) f.can_id = static_cast<std::uint32_t>(rng() & kSffMask);
    if (kind == 1) f.can_id = static_cast<std::uint32_t>(rng() & kEffMask) | kEffFlag;
    if (kind == 2) f.can_id = static_cast<std::uint32_t>(rng() & kSffMask) | kRtrFlag;
    if (kind == 3) f.can_id = static_cast<std::uint32_t>(rng() & 0x1FFFu) | kErrFlag;
    if (kind == 4) {
      f.can_id = static_cast<std::uint32_t>(rng() & kSffMask);
      f.fd = true;
      f.fd_flags = static_cast<std::uint8_t>(rng() & 3);
    }
    const unsigned long pick = kind == 4 ? static_cast<unsigned long>(fd_lens[rng() % 11]) : kind == 3 ? 8ul : rng() % 9;
    f.len = static_cast<std::uint8_t>(pick);
    if (kind != 2)
      for (int i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
    if (kind <= 2 && f.len == 8 && (rng() & 1)) f.len8_dlc = static_cast<std::uint8_t>(9 + rng() % 7);
    const std::string line = format_line(f);
    REQUIRE(line.back() == '\n');
    LogFrame g;
    ParseError e;
    REQUIRE_MESSAGE(parse_line(std::string_view(line).substr(0, line.size() - 1), &g, &e), line << e.message);
    CHECK(g.sec == f.sec);
    CHECK(g.usec == f.usec);
    CHECK(g.iface == f.iface);
    CHECK(g.can_id == f.can_id);
    CHECK(g.fd == f.fd);
    CHECK(g.len == f.len);
    CHECK(g.len8_dlc == f.len8_dlc);
    CHECK(format_line(g) == line);
  }
  // lower-case hex and a trailing CR (a file written on Windows) are read too
  LogFrame g;
  ParseError e;
  REQUIRE(parse_line("(1700000000.000001) can0 1ab#deadbeef\r", &g, &e));
  CHECK(g.can_id == 0x1AB);
  CHECK(g.len == 4);
  CHECK(g.data[3] == 0xEF);
}

TEST_CASE("candump -l lines: bad input is refused with the column and the reason") {
  struct Bad {
    const char* line;
    std::size_t column;
    const char* says;
  };
  const Bad bad[] = {
      {"", 1, "empty line"},
      {"1700000000.000001 vcan0 123#00", 1, "expected '('"},
      {"(1700000000) vcan0 123#00", 12, "expected '.'"},
      {"(1700000000.12345) vcan0 123#00", 18, "6 digits"},
      {"(1700000000.1234567) vcan0 123#00", 19, "expected ')'"},
      {"(1700000000.123456)vcan0 123#00", 20, "a space after the timestamp"},
      {"(1700000000.123456) vcan0", 26, "one space and a frame"},
      {"(1700000000.123456) averyveryverylongname 123#00", 21, "longer than 15"},
      {"(1700000000.123456) vcan0 12#00", 27, "3 (standard) or 8 (extended)"},
      {"(1700000000.123456) vcan0 800#00", 27, "above 7FF"},
      {"(1700000000.123456) vcan0 123:00", 30, "expected '#'"},
      {"(1700000000.123456) vcan0 123#0", 32, "odd number"},
      {"(1700000000.123456) vcan0 123#0G", 32, "expected a hex digit"},
      {"(1700000000.123456) vcan0 123#000102030405060708", 47, "more than 8 bytes"},
      {"(1700000000.123456) vcan0 123#R9", 32, "DLC digit 0..8"},
      {"(1700000000.123456) vcan0 123#R1 X", 33, "after the DLC"},  // " R" / " T" are candump -x's
      {"(1700000000.123456) vcan0 123##", 32, "one hex digit of flags"},
      {"(1700000000.123456) vcan0 123##0112233445566778899", 51, "not a CAN FD length"},
      {"(1700000000.123456) vcan0 123#00 # comment", 33, "expected a hex digit"},
      {"(1700000000.123456) vcan0 C0000000#00", 27, "above 1FFFFFFF"},
      {"(1700000000.123456) vcan0 E0000000#00", 27, "EFF/RTR"},
      {"(1000000000000.000000) vcan0 123#00", 14, "more than 12 digits"},
      {"(1700000000.123456) vcan0 123#0011_9", 35, "only a frame of 8 data bytes has one (this has 2)"},
      {"(1700000000.123456) vcan0 123#0011223344556677_8", 48, "one hex digit 9..F after '_'"},
      {"(1700000000.123456) vcan0 123#0011223344556677_", 48, "one hex digit 9..F after '_'"},
      {"(1700000000.123456) vcan0 123#0011223344556677_9A", 49, "after the raw DLC"},
      {"(1700000000.123456) vcan0 123#R7_9", 33, "only a frame of 8 data bytes"},
      {"(1700000000.123456) vcan0 20000040#0000000000000000_9", 52, "an error frame has no raw DLC"},
      {"(1700000000.123456) vcan0 123##10011223344556677_9", 49, "expected a hex digit"},
  };
  for (const Bad& b : bad) {
    LogFrame f;
    ParseError e;
    CAPTURE(b.line);
    CHECK_FALSE(parse_line(b.line, &f, &e));
    CHECK(e.column == b.column);
    CHECK_MESSAGE(e.message.find(b.says) != std::string::npos, e.message);
  }
}

TEST_CASE("LogStats: sample-counter gaps and repeats per finger, E2E classes per id") {
  LogStats s;
  // finger 0 samples 254, 255, 0, 3 (gap of 2), 3 (repeat), 4; alive follows the sample's low nibble
  const int samples[] = {254, 255, 0, 3, 3, 4};
  std::int64_t t = 1700000000000000;
  int alive = 0;
  for (int smp : samples) {
    sgp_encoder e{};
    e.alive = static_cast<std::uint8_t>(alive++ & 15);
    e.raw[0] = 4096;
    e.raw[1] = 100;
    e.sample = static_cast<std::uint8_t>(smp);
    sgp_frame f{};
    REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
    const Decoded d = s.add(from_sgp(f, t += 1000));
    CHECK(d.kind == Decoded::kEncoder);
    CHECK(d.sensor_rad[0] == doctest::Approx(1.5707963).epsilon(1e-7));
  }
  // finger 1: alive 0, 1, then a corrupted CRC (alive 2), then 4 (2 and 3 lost), then 4 again (repeated)
  const int alives[] = {0, 1, 2, 4, 4};
  for (int k = 0; k < 5; ++k) {
    sgp_encoder e{};
    e.alive = static_cast<std::uint8_t>(alives[k]);
    e.sample = static_cast<std::uint8_t>(k);
    sgp_frame f{};
    REQUIRE(sgp_pack_encoder(1, 1, &e, &f) == SGP_OK);
    if (k == 2) f.data[0] ^= 0x5A;
    const Decoded d = s.add(from_sgp(f, t += 1000));
    CHECK(d.kind == Decoded::kEncoder);  // decoded for the CSV either way
    CHECK(d.usable == (k != 2 && k != 4));
  }
  const SampleStream& f0 = s.streams().at({0, 1 * 2 + 0});
  CHECK(f0.frames == 6);
  CHECK(f0.gaps == 1);
  CHECK(f0.missing == 2);
  CHECK(f0.repeated == 1);
  // finger 1's frames the E2E check refuses (sample 2: wrong CRC; sample 4: a
  // repeated alive counter) are not used: samples 0, 1, 3 remain, one missing
  const SampleStream& f1 = s.streams().at({0, 1 * 2 + 1});
  CHECK(f1.frames == 3);
  CHECK(f1.gaps == 1);
  CHECK(f1.missing == 1);
  CHECK(f1.repeated == 0);
  CHECK(f1.refused == 2);  // both arrived: the gap's sample 2 and the repeat's 4
  CHECK(f0.refused == 0);
  {
    char buf[4096] = {};
    std::FILE* mem = fmemopen(buf, sizeof buf - 1, "w");
    print_summary(s, mem);
    std::fclose(mem);
    const std::string text = buf;
    CHECK_MESSAGE(text.find("encoder node 1 finger 1: 3 frames, 1 gaps (1 samples missing), 0 repeated, "
                            "2 refused by E2E (arrived, unusable)") != std::string::npos, text);
    CHECK(stats_json(s)["sample_counter"]["node1.finger1"]["refused_e2e"] == 2);
  }
  const sgp_e2e_receiver& r0 = s.e2e().at({0, 0x024});
  CHECK(r0.ok == 6);  // the repeated sample counter still had a new alive counter
  const sgp_e2e_receiver& r1 = s.e2e().at({0, 0x025});
  CHECK(r1.ok == 2);
  CHECK(r1.wrong_crc == 1);
  CHECK(r1.some_lost == 1);
  CHECK(r1.lost == 2);  // alive 1 -> 4: the corrupted 2 (a wrong CRC leaves the state) and 3
  CHECK(r1.wrong_sequence == 0);
  CHECK(r1.repeated == 1);
  CHECK(s.total() == 11);
  CHECK(s.by_id().at({0, "0x024"}).frames == 6);
  CHECK(s.nodes().count({0, 1}) == 1);
  // a foreign id, an error frame, a remote frame and a wrong-length protocol frame
  s.add(frame(0x123, {1, 2}));
  s.add(frame(kErrFlag | 0x4u, {0, 0, 0, 0, 0, 0, 0, 0}));
  s.add(frame(0x024 | kRtrFlag, {}));
  const Decoded short_frame = s.add(frame(0x024, {1, 2, 3}));
  CHECK(short_frame.kind == Decoded::kNone);
  CHECK(s.error_frames() == 1);
  CHECK(s.rtr_frames() == 1);
  CHECK(s.decode_errors() == 1);  // the wrong-length frame, counted once
  CHECK(s.e2e().at({0, 0x024}).not_protected == 1);
  CHECK(s.streams().at({0, 1 * 2 + 0}).frames == 6);
  CHECK(s.by_id().count({0, "err:0x00000004"}) == 1);
  CHECK(s.by_id().count({0, "rtr:0x024"}) == 1);
}

TEST_CASE("LogStats: a log of two buses (candump -l any) keeps each bus's streams, E2E and nodes apart") {
  // node 1 on can0 and node 1 on can1, each a perfect encoder stream, interleaved
  LogStats s;
  for (int k = 0; k < 20; ++k) {
    for (const char* bus : {"can0", "can1"}) {
      sgp_encoder e{};
      e.alive = static_cast<std::uint8_t>(k & 15);
      e.sample = static_cast<std::uint8_t>(k);
      sgp_frame sf;
      REQUIRE(sgp_pack_encoder(1, 0, &e, &sf) == SGP_OK);
      LogFrame f = from_sgp(sf, 1700000000000000 + 1000 * k);
      f.iface = bus;
      CHECK(s.add(f).usable);
    }
  }
  REQUIRE(s.buses().size() == 2);
  CHECK(s.label(1) == "can1 ");
  for (int bus = 0; bus < 2; ++bus) {
    CAPTURE(bus);
    CHECK(s.e2e().at({bus, 0x024}).ok == 20);
    CHECK(s.e2e().at({bus, 0x024}).wrong_sequence == 0);
    CHECK(s.streams().at({bus, 1 * 2 + 0}).frames == 20);
    CHECK(s.streams().at({bus, 1 * 2 + 0}).gaps == 0);
    CHECK(s.by_id().at({bus, "0x024"}).frames == 20);
  }
  const nlohmann::json j = stats_json(s);
  CHECK(j["interfaces"] == nlohmann::json::array({"can0", "can1"}));
  CHECK(j["e2e"]["can1 0x024"]["ok"] == 20);
  CHECK(j["sample_counter"]["can0 node1.finger0"]["frames"] == 20);
  CHECK(j["node_ids_seen"] == nlohmann::json::array({"can0 1", "can1 1"}));
  char buf[4096] = {};
  std::FILE* mem = fmemopen(buf, sizeof buf - 1, "w");
  print_summary(s, mem);
  std::fclose(mem);
  const std::string text = buf;
  CHECK_MESSAGE(text.find("can1 e2e 0x024: ok 20,") != std::string::npos, text);
  CHECK_MESSAGE(text.find("can0 encoder node 1 finger 0: 20 frames, 0 gaps") != std::string::npos, text);
  // one bus: no labels, numeric node ids, the keys as before
  LogStats one;
  sgp_frame sf;
  sgp_encoder e{};
  REQUIRE(sgp_pack_encoder(1, 0, &e, &sf) == SGP_OK);
  one.add(from_sgp(sf, 1700000000000000));
  CHECK(one.label(0).empty());
  const nlohmann::json j1 = stats_json(one);
  CHECK(j1["node_ids_seen"] == nlohmann::json::array({1}));
  CHECK(j1["e2e"].contains("0x024"));
}

TEST_CASE("LogStats: spans and rates in whole microseconds; stamps out of order are counted, not trusted") {
  // 1 us apart at today's epoch: a double of the seconds would give 1048576 Hz
  LogStats a;
  a.add(frame(0x123, {}, 1700000000, 0));
  a.add(frame(0x123, {}, 1700000000, 1));
  CHECK(a.by_id().at({0, "0x123"}).last_us - a.by_id().at({0, "0x123"}).first_us == 1);
  CHECK(stats_json(a)["frames"]["by_id"]["0x123"]["rate_hz"].get<double>() == 1e6);
  CHECK(a.out_of_order() == 0);
  // 12-digit seconds keep their microseconds
  LogStats b;
  b.add(frame(0x123, {}, 999999999998, 999999));
  b.add(frame(0x123, {}, 999999999999, 0));
  CHECK(b.last_us() - b.first_us() == 1);
  // a stamp that steps back: the span runs from the earliest to the latest
  LogStats c;
  c.add(frame(0x123, {}, 1700000000, 100));
  c.add(frame(0x123, {}, 1600000000, 0));
  c.add(frame(0x123, {}, 1700000000, 200));
  CHECK(c.out_of_order() == 1);
  CHECK(c.first_us() == 1600000000000000);
  CHECK(c.last_us() == 1700000000000200);
  CHECK(stats_json(c)["frames"]["out_of_order"].get<std::uint64_t>() == 1);
  char buf[4096] = {};
  std::FILE* mem = fmemopen(buf, sizeof buf - 1, "w");
  REQUIRE(mem != nullptr);
  print_summary(c, mem);
  std::fclose(mem);
  const std::string text = buf;
  CHECK_MESSAGE(text.find("span 100000000.000 s") != std::string::npos, text);
  CHECK_MESSAGE(text.find("from 2020-09-13T12:26:40.000000Z to 2023-11-14T22:13:20.000200Z") != std::string::npos, text);
  CHECK_MESSAGE(text.find("warning: 1 frames are stamped earlier") != std::string::npos, text);
  // times gmtime() cannot give a four-digit year for are written as seconds
  CHECK(iso_utc_us(999999999999000001) == "999999999999.000001 s since the epoch");
  CHECK(iso_utc_us(0) == "1970-01-01T00:00:00.000000Z");
  CHECK(iso_utc(1.5) == "1970-01-01T00:00:01.500000Z");
}

TEST_CASE("LogStats: home zeros from PARAM_RESP give joint angles; CSV rows carry them") {
  LogStats s;
  std::int64_t t = 1700000000000000;
  const std::uint16_t zeros[4] = {100, 16300, 8000, 0};
  for (int k = 0; k < 4; ++k) {
    sgp_param_resp r{};
    r.index = static_cast<std::uint16_t>(SGP_PARAM_ZERO_RAW_F0P + k);
    r.status = SGP_PARAM_OK;
    r.value = zeros[k];
    sgp_frame f{};
    REQUIRE(sgp_pack_param_resp(1, &r, &f) == SGP_OK);
    s.add(from_sgp(f, t += 1000));
  }
  REQUIRE(s.nodes().at({0, 1}).calibrated());
  sgp_encoder e{};
  e.raw[0] = 100 + 1000;  // 1000 counts past the zero
  e.raw[1] = 50;          // 134 counts past 16300, across the wrap
  sgp_frame f{};
  REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
  const LogFrame lf = from_sgp(f, t += 1000);
  const Decoded d = s.add(lf);
  REQUIRE(d.joint_valid);
  const double open1 = -20.0 * 3.14159265358979 / 180, open2 = 0;
  CHECK(d.joint_rad[0] == doctest::Approx(open1 + 1000 * 2 * 3.14159265358979 / 16384).epsilon(1e-9));
  CHECK(d.joint_rad[1] == doctest::Approx(open2 + 134 * 2 * 3.14159265358979 / 16384).epsilon(1e-9));
  std::string rows;
  REQUIRE(append_csv_rows(lf, d, &rows) == 2);
  CHECK_MESSAGE(rows.rfind("1700000000.005000,1,0,0,1100,0.421845,0.034429,0,0,ok,vcan0\n", 0) == 0, rows);
  // an interface name with a comma or a quote is one quoted field (RFC 4180)
  LogFrame odd = lf;
  odd.iface = "can\"a,b";
  rows.clear();
  REQUIRE(append_csv_rows(odd, d, &rows) == 2);
  CHECK_MESSAGE(rows.find(",ok,\"can\"\"a,b\"\n") != std::string::npos, rows);
}

TEST_CASE("LineFile: /dev/full reports ENOSPC and counts every line as not written") {
  LineFile lf;
  REQUIRE(lf.open("/dev/full"));
  for (int i = 0; i < 10; ++i) REQUIRE(lf.append("(1700000000.000000) vcan0 123#00\n", 33));
  CHECK_FALSE(lf.flush());
  CHECK(lf.failed());
  CHECK(lf.not_written() == 10);
  CHECK(lf.written_lines() == 0);
  CHECK(lf.error().find("No space left on device") != std::string::npos);
  CHECK(lf.error().find("/dev/full") != std::string::npos);
  CHECK_FALSE(lf.append("x\n", 2));  // after the failure every line is counted
  CHECK(lf.not_written() == 11);
  CHECK_FALSE(lf.close());
}

TEST_CASE("LineFile: a short write keeps the whole lines, cuts the partial one, counts the rest") {
  const std::string path = tmp_path("fsize.log");
  rlimit old{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &old) == 0);
  auto prev = std::signal(SIGXFSZ, SIG_IGN);
  rlimit lim = old;
  lim.rlim_cur = 1000;  // bytes: write(2) stops there (short write, then EFBIG)
  REQUIRE(setrlimit(RLIMIT_FSIZE, &lim) == 0);
  LineFile lf;
  bool opened = lf.open(path);
  const std::string line = "(1700000000.000000) vcan0 1#0\n";  // 30 bytes: 33 whole lines fit in 1000
  bool flushed = true;
  if (opened) {
    for (int i = 0; i < 100; ++i) lf.append(line);
    flushed = lf.flush();
  }
  lf.close();
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, prev);
  REQUIRE(opened);
  CHECK_FALSE(flushed);
  CHECK(lf.written_lines() == 33);
  CHECK(lf.not_written() == 67);
  CHECK(lf.error().find("File too large") != std::string::npos);
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  CHECK(st.st_size == 990);  // the 10 bytes of the 34th line were cut off
  unlink(path.c_str());
}

TEST_CASE("LineFile: an unwritable path fails at open with the path and the reason") {
  LineFile lf;
  CHECK_FALSE(lf.open("/nonexistent-dir/x.log"));
  CHECK(lf.error().find("/nonexistent-dir/x.log") != std::string::npos);
  CHECK(lf.error().find("No such file or directory") != std::string::npos);
}

TEST_CASE("decode: a malformed line names the file, the line and the column") {
  const std::string path = tmp_path("bad.log");
  {
    std::ofstream o(path);
    o << "(1700000000.000001) vcan0 024#00\n\n(1700000000.000002) vcan0 024#0\n";
  }
  std::uint64_t n = 0;
  try {
    for_each_frame(path, [&](const LogFrame&) { ++n; });
    FAIL("no error");
  } catch (const LogError& e) {
    CHECK(std::string(e.what()) == path + ":3:32: data: odd number of hex digits (half a byte)");
  }
  CHECK(n == 1);
  DecodeOptions o;
  o.log_path = path;
  std::FILE* devnull = std::fopen("/dev/null", "w");
  CHECK(decode(o, devnull, devnull) == 2);
  o.log_path = tmp_path("missing.log");
  CHECK(decode(o, devnull, devnull) == 2);
  std::fclose(devnull);
  // a line far longer than any frame's (a file with no newline, /dev/zero) is
  // refused at once instead of being read into memory whole
  {
    std::ofstream l(path);
    l << "(1700000000.000001) vcan0 024#00\n" << std::string(5000, '0');
  }
  try {
    for_each_frame(path, [](const LogFrame&) {});
    FAIL("no error");
  } catch (const LogError& e) {
    CHECK(std::string(e.what()) == path + ":2:1025: line longer than 1024 characters (not a candump -l log?)");
  }
  try {
    for_each_frame("/tmp", [](const LogFrame&) {});
    FAIL("no error");
  } catch (const LogError& e) {
    CHECK(std::string(e.what()) == "/tmp: is a directory, not a log");
  }
  // the last line may lack its newline; a NUL byte inside a line is refused, not a line end
  {
    std::ofstream l(path, std::ios::binary);
    l << "(1700000000.000001) vcan0 024#00\r\n\n(1700000000.000002) vcan0 024#01";
  }
  n = 0;
  CHECK(for_each_frame(path, [&](const LogFrame& f) { n += f.data[0] + 1u; }) == 2);
  CHECK(n == 3);
  {
    std::ofstream l(path, std::ios::binary);
    l << "(1700000000.000001) vcan0 024#00" << '\0' << "\n";
  }
  CHECK_THROWS_AS(for_each_frame(path, [](const LogFrame&) {}), LogError);
  unlink(path.c_str());
}

TEST_CASE("decode: candump -d's DROPCOUNT lines are counted as the kernel's drops, not refused") {
  const std::string log = tmp_path("drops.log"), json = tmp_path("drops.json");
  {
    std::ofstream o(log);
    o << "(1700000000.000001) vcan0 123#00\n"
      << "DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)\n"
      << "(1700000000.000002) vcan0 123#01\n"
      << "DROPCOUNT: dropped 1 CAN frame on 'vcan0' socket (total drops 4)\n";
  }
  std::uint64_t frames = 0, dropped = 0, reports = 0;
  CHECK(for_each_frame(log, [&](const LogFrame&) { ++frames; },
                       [&](const DropReport& r) {
                         dropped += r.dropped;
                         ++reports;
                         CHECK(r.iface == "vcan0");
                       }) == 2);
  CHECK(frames == 2);
  CHECK(dropped == 4);
  CHECK(reports == 2);
  DecodeOptions o;
  o.log_path = log;
  o.json_path = json;
  std::string msg;
  REQUIRE_MESSAGE(decode_to(o, &msg) == 0, msg);
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["frames"]["total"] == 2);
  CHECK(j["frames"]["dropped_by_kernel"] == 4);
  // a DROPCOUNT line in another form is an error naming the line
  std::ofstream(log) << "(1700000000.000001) vcan0 123#00\nDROPCOUNT: dropped many CAN frames\n";
  try {
    for_each_frame(log, [](const LogFrame&) {});
    FAIL("no error");
  } catch (const LogError& e) {
    CHECK(std::string(e.what()).rfind(log + ":2:1: expected candump -d's", 0) == 0);
  }
  unlink(log.c_str());
  unlink(json.c_str());
}

TEST_CASE("decode: a log that cannot be read leaves an existing CSV alone; a CSV that cannot be written counts every line") {
  const std::string csv = tmp_path("keep.csv"), log = tmp_path("rows.log");
  std::ofstream(csv) << "earlier rows\n";
  std::string msg;
  DecodeOptions o;
  o.log_path = tmp_path("missing.log");
  o.csv_path = csv;
  CHECK(decode_to(o, &msg) == 2);
  o.log_path = "/tmp";
  CHECK(decode_to(o, &msg) == 2);
  std::ifstream in(csv);
  std::string first;
  std::getline(in, first);
  CHECK(first == "earlier rows");
  // 2,000 encoder frames are 4,000 rows and the header: every one of the 4,001
  // lines is counted when the CSV is /dev/full, not only the first buffer's
  {
    std::ofstream l(log);
    for (int k = 0; k < 2000; ++k) {
      sgp_encoder e{};
      e.sample = static_cast<std::uint8_t>(k);
      e.alive = static_cast<std::uint8_t>(k & 0xF);
      sgp_frame s;
      REQUIRE(sgp_pack_encoder(1, 0, &e, &s) == SGP_OK);
      l << format_line(from_sgp(s, 1700000000000000 + 500 * k));
    }
  }
  o.log_path = log;
  o.csv_path = "/dev/full";
  CHECK(decode_to(o, &msg) == 1);
  CHECK_MESSAGE(msg.find(": 4001 of the CSV's 4001 lines (header included) not written") != std::string::npos, msg);
  unlink(csv.c_str());
  unlink(log.c_str());
}

TEST_CASE("decode: --json and --plot replace their files only when complete, and name them on failure") {
  char dir_name[] = "/tmp/slicegrasp-canlog-out-XXXXXX";
  REQUIRE(mkdtemp(dir_name) != nullptr);
  const std::string dir = dir_name, log = dir + "/in.log", json = dir + "/dec.json", plot = dir + "/plot.svg";
  {
    std::ofstream(log) << "(1700000000.000001) vcan0 123#00\n(1700000000.000002) vcan0 123#01\n";
    std::ofstream(json) << "earlier\n";
  }
  std::string msg;
  DecodeOptions o;
  o.log_path = log;
  o.json_path = json;
  o.plot_path = "/dev/full";  // a device: written directly, and the write fails
  CHECK(decode_to(o, &msg) == 1);
  CHECK_MESSAGE(msg.find("/dev/full: error while writing the plot (--plot)") != std::string::npos, msg);
  std::ifstream in(json);
  std::stringstream written;
  written << in.rdbuf();
  CHECK(nlohmann::json::parse(written.str())["format"] == "slicegrasp-canlog-decode 1");  // replaced whole
  o.json_path = dir + "/missing/dec.json";
  o.plot_path = plot;
  CHECK(decode_to(o, &msg) == 1);
  CHECK_MESSAGE(msg.find(dir + "/missing/dec.json: cannot open for writing the decoded statistics (--json)") !=
                    std::string::npos,
                msg);
  struct stat st {};
  CHECK(stat(plot.c_str(), &st) == 0);  // the plot is still written
  // no temporary file left beside the outputs: in.log, dec.json, plot.svg
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    CHECK_MESSAGE(e.path().filename().string()[0] != '.', e.path().string());
    ++entries;
  }
  CHECK(entries == 3);
  std::filesystem::remove_all(dir);
}

TEST_CASE("decode: no output overwrites the log or another output") {
  const std::string log = tmp_path("in.log"), link = tmp_path("in-link.log"), csv = tmp_path("out.csv");
  const std::string text = "(1700000000.000001) vcan0 123#00\n(1700000000.000002) vcan0 123#01\n";
  {
    std::ofstream o(log);
    o << text;
  }
  REQUIRE(symlink(log.c_str(), link.c_str()) == 0);
  CHECK(same_file(log, log));
  CHECK(same_file(log, link));
  CHECK(same_file(csv, "/tmp/../tmp/" + csv.substr(5)));  // neither exists yet: the same name
  CHECK_FALSE(same_file(log, csv));
  CHECK_FALSE(same_file("/dev/null", "/dev/null"));  // a device is written twice without loss
  std::string msg;
  DecodeOptions o;
  o.log_path = log;
  for (const std::string& target : {log, link}) {
    o.csv_path = target;
    CHECK(decode_to(o, &msg) == 2);
    CHECK_MESSAGE(msg.find("--csv " + target + " is the log being decoded") != std::string::npos, msg);
    o.csv_path.clear();
    o.plot_path = target;
    CHECK(decode_to(o, &msg) == 2);
    CHECK_MESSAGE(msg.find("--plot " + target + " is the log being decoded") != std::string::npos, msg);
    o.plot_path.clear();
  }
  o.csv_path = csv;
  o.json_path = csv;
  CHECK(decode_to(o, &msg) == 2);
  CHECK_MESSAGE(msg.find("--csv and --json name the same file") != std::string::npos, msg);
  char back[256] = {};
  std::FILE* in = std::fopen(log.c_str(), "r");
  REQUIRE(in != nullptr);
  const std::size_t got = std::fread(back, 1, sizeof back - 1, in);
  std::fclose(in);
  CHECK(std::string(back, got) == text);  // the log is untouched
  // a malformed line after three encoder frames (two CSV rows each): the CSV says how far it got
  {
    std::ofstream b(log);
    for (int k = 0; k < 3; ++k) {
      sgp_encoder e{};
      e.alive = static_cast<std::uint8_t>(k);
      e.sample = static_cast<std::uint8_t>(k);
      sgp_frame f{};
      REQUIRE(sgp_pack_encoder(1, 0, &e, &f) == SGP_OK);
      b << format_line(from_sgp(f, 1700000000000000 + 1000 * k));
    }
    b << "(1700000000.005000) vcan0 123#0\n";
  }
  o.json_path.clear();
  CHECK(decode_to(o, &msg) == 2);
  CHECK_MESSAGE(msg.find(":4:32: data: odd number") != std::string::npos, msg);
  CHECK_MESSAGE(msg.find(csv + " holds only the 6 CSV rows of the frames before that line") != std::string::npos, msg);
  unlink(link.c_str());
  unlink(log.c_str());
  unlink(csv.c_str());
}

TEST_CASE("SVG plot: axes, ticks, legend, one polyline per series, envelope reduction") {
  CHECK(nice_ticks(0, 10, 5) == std::vector<double>{0, 2, 4, 6, 8, 10});
  CHECK(nice_ticks(-0.3, 0.3, 6).front() == doctest::Approx(-0.3));
  Figure fig;
  fig.title = "test <1>";
  Panel p;
  p.y_label = "joint angle, rad";
  Series a{"finger 0 proximal", {}}, b{"empty", {}};
  for (int i = 0; i < 100000; ++i) a.points.push_back({i * 1e-3, std::sin(i * 1e-3)});
  p.series = {a, b};
  fig.panels.push_back(p);
  const std::string svg = render_svg(fig);
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("test &lt;1&gt;") != std::string::npos);
  CHECK(svg.find("joint angle, rad") != std::string::npos);
  CHECK(svg.find("finger 0 proximal") != std::string::npos);
  CHECK(svg.find("empty (no data)") != std::string::npos);
  CHECK(svg.find("<polyline") != std::string::npos);
  CHECK(svg.size() < 100000);  // 100,000 points reduced to about two per pixel column
}
