// test_recorder.cpp — `slicegrasp log IFACE`'s accounting and rotation, without a CAN interface.
//
// The recorder (host_tools/canlog/recorder.cpp) is linked against the fake
// RawCanSocket below instead of raw_socket.cpp: it hands out a list of frames
// made here, then asks the run to stop. Write failures come from the kernel
// (RLIMIT_FSIZE: writes past a byte limit fail with EFBIG), so the
// independent answers are counts: every frame handed out is either a line in
// a log file or counted as not written, and time rotation cuts exactly at
// whole multiples of the interval of frames stamped 1 ms apart.
#include <doctest/doctest.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "raw_socket.hpp"
#include "slicegrasp_proto/protocol.h"
#include "recorder.hpp"

namespace slicegrasp {
namespace canlog {
namespace {
std::vector<LogFrame> g_frames;
std::size_t g_next = 0;
std::atomic<bool> g_stop{false};
}  // namespace

// The fake socket: every frame of g_frames once, then the run is asked to stop.
RawCanSocket::~RawCanSocket() = default;
void RawCanSocket::close() { fd_ = -1; }
bool RawCanSocket::open(const std::string& iface, int) {
  iface_ = iface;
  fd_ = 1000;
  return true;
}
bool RawCanSocket::wait_readable(int) noexcept { return g_next < g_frames.size(); }
RawCanSocket::Result RawCanSocket::receive(LogFrame* out) noexcept {
  if (g_next >= g_frames.size()) {
    g_stop = true;
    return Result::kAgain;
  }
  *out = g_frames[g_next++];
  out->iface = iface_;
  return Result::kOk;
}
RawCanSocket::Result RawCanSocket::send(const LogFrame&) noexcept { return Result::kError; }

}  // namespace canlog
}  // namespace slicegrasp

using namespace slicegrasp::canlog;
namespace fs = std::filesystem;

namespace {

// Frame k's time stamp: 1 ms apart from a whole second.
LogFrame frame_at(int k) {
  LogFrame f;
  const std::int64_t us = 1797168344000000 + 1000 * static_cast<std::int64_t>(k);
  f.sec = us / 1000000;
  f.usec = static_cast<std::int32_t>(us % 1000000);
  return f;
}

// Empties g_frames and rewinds the fake socket.
void reset_frames() {
  g_frames.clear();
  g_next = 0;
  g_stop = false;
}

// n frames 1 ms apart from a whole second, 8 data bytes each (a 48-byte line).
void make_frames(int n) {
  reset_frames();
  for (int k = 0; k < n; ++k) {
    LogFrame f = frame_at(k);
    f.can_id = 0x123;
    f.len = 8;
    for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(k >> (i % 4));
    g_frames.push_back(f);
  }
}

std::uint64_t lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  std::uint64_t n = 0;
  while (std::getline(in, l)) ++n;
  return n;
}

// record() with writes past `fsize` bytes refused by the kernel (0: no limit).
int record_limited(const RecordOptions& o, rlim_t fsize, std::string* out_text) {
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  if (fsize > 0) {
    rlimit r = old;
    r.rlim_cur = fsize;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  char buf[4096] = {};
  std::FILE* mem = fmemopen(buf, sizeof buf - 1, "w");
  const int rc = record(o, g_stop, mem, mem);
  std::fclose(mem);
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  *out_text = buf;
  return rc;
}

struct TempDir {
  fs::path p;
  TempDir() {
    char t[] = "/tmp/slicegrasp-recorder-XXXXXX";
    p = mkdtemp(t);
  }
  ~TempDir() { fs::remove_all(p); }
};

// Options recording fake0 into DIR/run.log.
RecordOptions options(const TempDir& d) {
  RecordOptions o;
  o.iface = "fake0";
  o.log_path = (d.p / "run.log").string();
  return o;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("recorder: after a write error every received frame is a line in the log or counted as not written") {
  TempDir d;
  make_frames(5000);
  RecordOptions o = options(d);
  std::string text;
  CHECK(record_limited(o, 100000, &text) == 1);
  const std::uint64_t lines = lines_of(d.p / "run.log");
  CHECK(lines > 0);
  CHECK(lines < 5000);
  const nlohmann::json j = read_json(d.p / "run.json");
  CHECK(j["frames_received"] == 5000);
  CHECK(j["frames_not_written"] == 5000 - lines);
  CHECK(j["stop_reason"] == "write error");
  const std::string says = "5000 frames received, " + std::to_string(lines) + " written to 1 file(s), " +
                           std::to_string(5000 - lines) + " not written";
  CHECK_MESSAGE(text.find(says) != std::string::npos, text);
}

TEST_CASE("recorder: after a CSV write error both rows of every logged encoder frame are counted") {
  // Each encoder frame makes two CSV rows. The CSV is /dev/full: its first
  // write fails, the run stops, and the sidecar's CSV record must account for
  // the header and both rows of every frame in the log (the second row of the
  // frame whose first row failed was not offered, so not counted).
  // The raw counts' step varies the rows' lengths, so the write that fails
  // falls on a frame's first row for some steps and on its second for others.
  const int frames = 2000;
  for (int shift = 0; shift < 12; ++shift) {
    CAPTURE(shift);
    TempDir d;
    reset_frames();
    for (int k = 0; k < frames; ++k) {
      sgp_encoder e{};
      e.sample = static_cast<std::uint8_t>(k);
      e.alive = static_cast<std::uint8_t>(k & 0xF);
      e.raw[0] = static_cast<std::uint16_t>((k * (shift + 1)) % 16384);
      sgp_frame sf;
      REQUIRE(sgp_pack_encoder(1, 0, &e, &sf) == SGP_OK);
      LogFrame f = frame_at(k);
      f.can_id = sf.id;
      f.len = sf.len;
      for (int i = 0; i < sf.len; ++i) f.data[i] = sf.data[i];
      g_frames.push_back(f);
    }
    RecordOptions o = options(d);
    o.csv_path = "/dev/full";
    std::string text;
    CHECK(record_limited(o, 0, &text) == 1);
    const std::uint64_t logged = lines_of(d.p / "run.log");
    REQUIRE(logged > 0);
    const nlohmann::json j = read_json(d.p / "run.json");
    CHECK(j["stop_reason"] == "write error");
    bool found = false;
    for (const auto& fr : j["files"]) {
      if (fr["kind"] != "csv") continue;
      found = true;
      CHECK(fr["lines"].get<std::uint64_t>() + fr["not_written"].get<std::uint64_t>() == 1 + 2 * logged);
    }
    CHECK(found);
  }
}

TEST_CASE("recorder: a write error while rotating loses no frame from the count") {
  TempDir d;
  make_frames(5000);
  RecordOptions o = options(d);
  o.rotate_bytes = 4096;
  std::string text;
  CHECK(record_limited(o, 3000, &text) == 1);
  std::uint64_t lines = 0;
  for (const auto& e : fs::directory_iterator(d.p))
    if (e.path().extension() == ".log") lines += lines_of(e.path());
  CHECK(lines > 0);
  const nlohmann::json j = read_json(d.p / "run.json");
  CHECK(j["frames_received"] == 5000);
  CHECK(j["frames_not_written"] == 5000 - lines);
  CHECK_MESSAGE(text.find(" written to ") != std::string::npos, text);
  CHECK_MESSAGE(text.find("5000 frames received, " + std::to_string(lines) + " written") != std::string::npos, text);
}

TEST_CASE("recorder: --rotate-time cuts where a frame is exactly S past the file's first, in whole microseconds") {
  TempDir d;
  make_frames(5000);  // 5 s of frames 1 ms apart
  RecordOptions o = options(d);
  o.rotate_s = 0.1;
  std::string text;
  REQUIRE_MESSAGE(record_limited(o, 0, &text) == 0, text);
  int files = 0;
  for (int k = 0; k < 60; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "run_%03d.log", k);
    if (!fs::exists(d.p / name)) break;
    ++files;
    CHECK_MESSAGE(lines_of(d.p / name) == 100, name);  // frames k*100 .. k*100 + 99
    std::ifstream in(d.p / name);
    std::string first;
    std::getline(in, first);
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "(1797168%03d.%06d)", 344 + k / 10, (k % 10) * 100000);
    CHECK_MESSAGE(first.rfind(stamp, 0) == 0, first);
  }
  CHECK(files == 50);
  const nlohmann::json j = read_json(d.p / "run.json");
  CHECK(j["frames_received"] == 5000);
  CHECK(j["frames_not_written"] == 0);
}
