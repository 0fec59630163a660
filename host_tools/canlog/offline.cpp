// canlog/offline.cpp — decode and replay of recorded logs.
#include "offline.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sys/stat.h>
#include <map>
#include <memory>
#include <vector>

#include "line_file.hpp"
#include "log_report.hpp"
#include "log_stats.hpp"
#include "raw_socket.hpp"
#include "slicegrasp/gripper.hpp"
#include "svg_plot.hpp"

namespace slicegrasp {
namespace canlog {

namespace {

bool take(std::string_view* s, std::string_view word) {
  if (s->substr(0, word.size()) != word) return false;
  s->remove_prefix(word.size());
  return true;
}

// A run of 1..10 decimal digits (candump prints a 32-bit count).
bool take_count(std::string_view* s, std::uint64_t* v) {
  std::size_t n = 0;
  *v = 0;
  while (n < s->size() && n < 11 && (*s)[n] >= '0' && (*s)[n] <= '9') *v = *v * 10 + static_cast<unsigned>((*s)[n++] - '0');
  if (n == 0 || n > 10) return false;
  s->remove_prefix(n);
  return true;
}

// candump -d's "DROPCOUNT: dropped N CAN frame[s] on 'NAME' socket (total drops M)".
bool parse_dropcount(std::string_view s, DropReport* r) {
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  std::uint64_t total = 0;
  if (!take(&s, "DROPCOUNT: dropped ") || !take_count(&s, &r->dropped) || !take(&s, " CAN frame")) return false;
  (void)take(&s, "s");
  if (!take(&s, " on '")) return false;
  const std::size_t q = s.find("' socket (total drops ");
  if (q == 0 || q == std::string_view::npos || q > kMaxIfaceLen) return false;
  r->iface.assign(s.substr(0, q));
  s.remove_prefix(q);
  return take(&s, "' socket (total drops ") && take_count(&s, &total) && s == ")";
}

}  // namespace

LogReader::LogReader(const std::string& path) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw LogError(path + ": is a directory, not a log");
  fp_ = std::fopen(path.c_str(), "rb");
  if (fp_ == nullptr) throw LogError(path + ": cannot open: " + std::strerror(errno));
}

LogReader::~LogReader() { std::fclose(fp_); }

std::uint64_t LogReader::for_each_frame(const std::function<void(const LogFrame&)>& fn,
                                        const std::function<void(const DropReport&)>& on_drop) {
  // A valid line is at most about 190 characters: a longer one (a file with no
  // newline, /dev/zero) is an error at once, not a read into all of memory.
  std::string line;
  line.reserve(kMaxLogLine);
  std::uint64_t lineno = 0, frames = 0;
  LogFrame f;
  ParseError pe;
  DropReport drop;
  for (;;) {
    line.clear();
    int c = EOF;
    bool any = false;
    while ((c = getc_unlocked(fp_)) != EOF) {
      any = true;
      if (c == '\n') break;
      if (line.size() == kMaxLogLine) {
        throw LogError(path_ + ":" + std::to_string(lineno + 1) + ":" + std::to_string(kMaxLogLine + 1) +
                       ": line longer than " + std::to_string(kMaxLogLine) + " characters (not a candump -l log?)");
      }
      line.push_back(static_cast<char>(c));
    }
    if (!any) break;
    ++lineno;
    if (line.compare(0, 10, "DROPCOUNT:") == 0) {
      if (!parse_dropcount(line, &drop))
        throw LogError(path_ + ":" + std::to_string(lineno) +
                       ":1: expected candump -d's \"DROPCOUNT: dropped N CAN frames on 'IFACE' socket (total drops M)\"");
      if (on_drop) on_drop(drop);
    } else if (line.find_first_not_of(" \t\r") != std::string::npos) {
      if (!parse_line(line, &f, &pe))
        throw LogError(path_ + ":" + std::to_string(lineno) + ":" + std::to_string(pe.column) + ": " + pe.message);
      ++frames;
      fn(f);
    }
    if (c == EOF) break;
  }
  if (std::ferror(fp_))
    throw LogError(path_ + ": read error after line " + std::to_string(lineno) + ": " + std::strerror(errno));
  return frames;
}

std::uint64_t for_each_frame(const std::string& path, const std::function<void(const LogFrame&)>& fn,
                             const std::function<void(const DropReport&)>& on_drop) {
  LogReader r(path);
  return r.for_each_frame(fn, on_drop);
}

int decode(const DecodeOptions& o, std::FILE* out, std::FILE* err) {
  // No output may overwrite the log or another output (the CSV is created
  // before the log is read: `--csv LOG` would have emptied the log).
  const std::string clash = hostio::output_clash(
      {o.log_path}, "the log being decoded",
      {{"--csv", o.csv_path}, {"--json", o.json_path}, {"--plot", o.plot_path}}, /*dash_is_stdout=*/false);
  if (!clash.empty()) {
    std::fprintf(err, "slicegrasp log decode: error: %s\n", clash.c_str());
    return 2;
  }
  LogStats stats;
  // The log is opened first: a log that cannot be read must not cost an
  // existing CSV its contents.
  std::unique_ptr<LogReader> log;
  try {
    log = std::make_unique<LogReader>(o.log_path);
  } catch (const LogError& e) {
    std::fprintf(err, "slicegrasp log decode: error: %s\n", e.what());
    return 2;
  }
  LineFile csv;
  if (!o.csv_path.empty() && (!csv.open(o.csv_path) || !csv.append(kCsvHeader, std::strlen(kCsvHeader)))) {
    std::fprintf(err, "slicegrasp log decode: error: %s\n", csv.error().c_str());
    return 1;
  }
  struct RawPoint {
    double t;
    std::uint16_t raw;
  };
  // keyed (bus, node * 4 + finger * 2 + joint) and (bus, node * 2 + finger)
  std::map<std::pair<int, int>, std::vector<RawPoint>> angles;
  std::map<std::pair<int, int>, std::vector<std::pair<double, double>>> currents;
  std::string rows;
  const auto report_csv_failure = [&] {
    std::fprintf(err, "slicegrasp log decode: error: %s: %" PRIu64 " of the CSV's %" PRIu64
                 " lines (header included) not written\n",
                 csv.error().c_str(), csv.not_written(), csv.not_written() + csv.written_lines());
  };
  try {
    log->for_each_frame([&](const LogFrame& f) {
      const Decoded d = stats.add(f);
      // The series are kept in memory only for a plot, and only with frames the E2E check accepted.
      const bool plot = !o.plot_path.empty() && d.usable;
      if (d.kind == Decoded::kEncoder) {
        if (plot)
          for (int j = 0; j < 2; ++j)
            angles[{d.bus, d.node * 4 + d.finger * 2 + j}].push_back({f.time_s(), d.encoder.raw[j]});
        if (csv.is_open()) {  // after a failure append() still counts the rows not written
          rows.clear();
          append_csv_rows(f, d, &rows);
          (void)csv.append_lines(rows);  // a failure is kept in the LineFile (close() reports it)
        }
      } else if (d.kind == Decoded::kMotor && plot) {
        currents[{d.bus, d.node * 2 + d.finger}].push_back({f.time_s(), static_cast<double>(d.motor.current_a)});
      }
    }, [&](const DropReport& r) { stats.add_kernel_drops(r.dropped); });
  } catch (const LogError& e) {
    std::fprintf(err, "slicegrasp log decode: error: %s\n", e.what());
    if (csv.is_open()) {
      if (csv.close())
        std::fprintf(err, "slicegrasp log decode: %s holds only the %" PRIu64 " CSV rows of the frames before that line\n",
                     o.csv_path.c_str(), csv.written_lines() - 1);
      else
        report_csv_failure();
    }
    return 2;
  }
  int rc = 0;
  if (csv.is_open() && !csv.close()) {
    report_csv_failure();
    rc = 1;
  }
  std::fprintf(out, "log %s\n", o.log_path.c_str());
  print_summary(stats, out);
  if (!o.json_path.empty()) {
    std::string e;
    nlohmann::json j = stats_json(stats);
    j["format"] = "slicegrasp-canlog-decode 1";
    j["frames"]["dropped_by_kernel"] = stats.kernel_drops();  // candump -d's DROPCOUNT lines
    j["log"] = o.log_path;
    if (!write_text_file(o.json_path, j.dump(2) + "\n", "decoded statistics (--json)", &e)) {
      std::fprintf(err, "slicegrasp log decode: error: %s\n", e.c_str());
      rc = 1;
    }
  }
  if (!o.plot_path.empty()) {
    const GripperModel g = default_gripper();
    const double open[2] = {static_cast<double>(g.finger.open_proximal), static_cast<double>(g.finger.open_distal)};
    const double t0 = stats.first_s();
    Figure fig;
    fig.title = "slicegrasp log: " + o.log_path;
    Panel pa, pc;
    bool all_joint = true;
    for (const auto& [bkey, pts] : angles) {
      const auto& [bus, key] = bkey;
      const int node = key / 4, finger = (key / 2) % 2, joint = key % 2;
      const auto it = stats.nodes().find({bus, node});
      const bool cal = it != stats.nodes().end() && it->second.calibrated();
      all_joint = all_joint && cal;
      Series s;
      s.name = stats.label(bus) + "node " + std::to_string(node) + " finger " + std::to_string(finger) +
               (joint == 0 ? " proximal" : " distal") + (cal ? "" : " (sensor)");
      s.points.reserve(pts.size());
      for (const RawPoint& p : pts) {
        const double y = cal ? open[joint] + wrap_counts(int(p.raw) - int(it->second.zero[finger][joint])) * kRadPerCount
                             : p.raw * kRadPerCount;
        s.points.push_back({p.t - t0, y});
      }
      pa.series.push_back(std::move(s));
    }
    pa.y_label = all_joint ? "joint angle, rad" : "angle, rad (sensor angle where no home zeros were logged)";
    for (const auto& [bkey, pts] : currents) {
      const auto& [bus, key] = bkey;
      Series s;
      s.name = stats.label(bus) + "node " + std::to_string(key / 2) + " finger " + std::to_string(key % 2) + " motor";
      for (const auto& [t, a] : pts) s.points.push_back({t - t0, a});
      pc.series.push_back(std::move(s));
    }
    pc.y_label = "motor current, A";
    fig.panels.push_back(std::move(pa));
    fig.panels.push_back(std::move(pc));
    std::string e;
    if (!write_text_file(o.plot_path, render_svg(fig), "plot (--plot)", &e)) {
      std::fprintf(err, "slicegrasp log decode: error: %s\n", e.c_str());
      rc = 1;
    } else {
      std::fprintf(out, "plot %s: %zu angle series, %zu current series\n", o.plot_path.c_str(), angles.size(),
                   currents.size());
    }
  }
  return rc;
}

namespace {

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Sleeps until t, in slices of at most 100 ms, and returns false as soon as
// `stop` is set (a signal also cuts the slice short): a gap of hours in a log
// must not outlast Ctrl-C.
bool sleep_until_or_stop(std::int64_t t, const std::atomic<bool>& stop) {
  for (;;) {
    if (stop.load()) return false;
    const std::int64_t now = mono_ns();
    if (now >= t) return true;
    const std::int64_t slice_end = t - now > 100000000 ? now + 100000000 : t;
    timespec ts{static_cast<time_t>(slice_end / 1000000000), static_cast<long>(slice_end % 1000000000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
}

}  // namespace

int replay(const ReplayOptions& o, const std::atomic<bool>& stop, std::FILE* out, std::FILE* err) {
  if (!(o.speed >= 1e-6 && o.speed <= 1e9)) {
    std::fprintf(err, "slicegrasp log replay: error: --speed must lie in [1e-06, 1e+09]\n");
    return 2;
  }
  std::vector<LogFrame> frames;
  try {
    for_each_frame(o.log_path, [&](const LogFrame& f) { frames.push_back(f); });
  } catch (const LogError& e) {
    std::fprintf(err, "slicegrasp log replay: error: %s\n", e.what());
    return 2;
  }
  RawCanSocket sock;
  if (!sock.open(o.iface)) {
    std::fprintf(err, "slicegrasp log replay: error: %s\n", sock.error().c_str());
    return 1;
  }
  std::uint64_t sent = 0, skipped_error = 0, dropped = 0, early = 0;
  int rc = 0;
  const std::int64_t start = mono_ns();
  const std::int64_t first_us = frames.empty() ? 0 : frames[0].time_us();
  std::int64_t prev_us = first_us;
  // Stamps are below 10^18 us (12-digit seconds), so differences fit an
  // int64; the wait is clamped to 10^17 ns (3 years) before it becomes one.
  for (const LogFrame& f : frames) {
    if (stop.load()) break;
    if (f.is_error()) {
      ++skipped_error;
      continue;
    }
    if (f.time_us() < prev_us) ++early;  // sent at once, counted
    prev_us = f.time_us();
    const double wait_ns = static_cast<double>(f.time_us() - first_us) * 1000.0 / o.speed;
    const std::int64_t at = start + static_cast<std::int64_t>(std::min(std::max(wait_ns, 0.0), 1e17));
    if (!sleep_until_or_stop(at, stop)) break;
    const std::int64_t deadline = mono_ns() + 1000000000;
    RawCanSocket::Result r;
    while ((r = sock.send(f)) == RawCanSocket::Result::kTxFull || r == RawCanSocket::Result::kInterrupted) {
      if (mono_ns() > deadline) break;
      const std::int64_t t = mono_ns() + 100000;
      sleep_until_ns(t);
    }
    if (r == RawCanSocket::Result::kOk) {
      ++sent;
    } else if (r == RawCanSocket::Result::kTxFull || r == RawCanSocket::Result::kNetworkDown) {
      ++dropped;
    } else {
      std::fprintf(err, "slicegrasp log replay: error: %s: %s\n", o.iface.c_str(),
                   sock.error().empty() ? "send failed" : sock.error().c_str());
      rc = 1;
      break;
    }
  }
  const double secs = static_cast<double>(mono_ns() - start) * 1e-9;
  std::fprintf(out,
               "slicegrasp log replay: %s -> %s: %" PRIu64 " of %zu frames sent in %.3f s (speed %g), %" PRIu64
               " error frames not sent, %" PRIu64 " dropped (transmit queue full or interface down)%s\n",
               o.log_path.c_str(), o.iface.c_str(), sent, frames.size(), secs, o.speed, skipped_error, dropped,
               stop.load() ? ", stopped" : "");
  if (early > 0)
    std::fprintf(err, "slicegrasp log replay: warning: %" PRIu64 " frames were stamped earlier than the frame before "
                 "them and were sent at once\n", early);
  if (dropped > 0) rc = 1;
  return rc;
}

}  // namespace canlog
}  // namespace slicegrasp
