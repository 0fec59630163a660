// canlog/recorder.cpp — the recording loop.
#include "recorder.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <vector>

#include "line_file.hpp"
#include "log_report.hpp"
#include "log_stats.hpp"
#include "raw_socket.hpp"

namespace slicegrasp {
namespace canlog {
namespace {

double now_realtime() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
double now_mono() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Paths {
  std::string stem, ext;
};
Paths split(const std::string& p) {
  const std::string e = ".log";
  if (p.size() > e.size() && p.compare(p.size() - e.size(), e.size(), e) == 0)
    return {p.substr(0, p.size() - e.size()), e};
  return {p, ""};
}

class Run {
 public:
  Run(const RecordOptions& o, std::FILE* err) : o_(o), err_(err) {}

  int go(const std::atomic<bool>& stop, std::FILE* out);

 private:
  bool csv_collides() const;
  bool open_next_log();
  bool close_log();
  bool handle(const LogFrame& f);
  bool flush_all();
  void report_write_error(const LineFile& lf);
  int finish(int rc, const char* reason, std::FILE* out);

  RecordOptions o_;
  std::FILE* err_;
  Paths paths_;
  bool rotating_ = false;
  int index_ = 0;
  LineFile log_, csv_;
  std::vector<FileRecord> files_;
  LogStats stats_;
  RawCanSocket sock_;
  std::int64_t file_first_us_ = -1;  // receive time of the current file's first frame (us)
  std::int64_t rotate_us_ = 0;       // --rotate-time in whole microseconds
  std::uint64_t received_ = 0;
  std::uint64_t lost_after_error_ = 0;  // frames received after the log failed
  bool write_failed_ = false;
  double start_s_ = 0;
  std::string csv_rows_;
  char line_[kMaxLineChars];
};

bool Run::open_next_log() {
  std::string path = o_.log_path;
  if (rotating_) {
    char b[16];
    std::snprintf(b, sizeof b, "_%03d", index_++);
    path = paths_.stem + b + paths_.ext;
  }
  file_first_us_ = -1;
  if (!log_.open(path)) {
    std::fprintf(err_, "slicegrasp log: error: %s\n", log_.error().c_str());
    return false;
  }
  return true;
}

bool Run::close_log() {
  const bool ok = log_.close();
  files_.push_back({log_.path(), "log", log_.written_lines(), log_.written_bytes(), log_.not_written()});
  return ok;
}

void Run::report_write_error(const LineFile& lf) {
  write_failed_ = true;
  std::fprintf(err_, "slicegrasp log: error: %s: %" PRIu64 " %s not written\n", lf.error().c_str(), lf.not_written(),
               &lf == &log_ ? "frames" : "CSV rows");
  std::fflush(err_);
}

bool Run::handle(const LogFrame& f) {
  ++received_;
  const std::size_t n = format_line(f, line_);
  if (rotating_ && log_.written_bytes() + log_.pending_bytes() > 0) {
    const bool by_size = o_.rotate_bytes > 0 && log_.written_bytes() + log_.pending_bytes() + n > o_.rotate_bytes;
    // in whole microseconds, as the stamps are: a frame exactly S past the first opens the next file
    const bool by_time = rotate_us_ > 0 && file_first_us_ >= 0 && f.time_us() - file_first_us_ >= rotate_us_;
    if (by_size || by_time) {
      if (!close_log()) {
        ++lost_after_error_;  // this frame was never appended
        report_write_error(log_);
        return false;
      }
      if (!open_next_log()) {
        write_failed_ = true;
        ++lost_after_error_;
        return false;
      }
    }
  }
  if (file_first_us_ < 0) file_first_us_ = f.time_us();
  const Decoded d = stats_.add(f);
  if (!log_.append(line_, n)) {
    report_write_error(log_);
    return false;
  }
  if (csv_.is_open() && d.kind == Decoded::kEncoder) {
    csv_rows_.clear();
    append_csv_rows(f, d, &csv_rows_);
    if (!csv_.append_lines(csv_rows_)) {  // both rows offered: a failed one is counted
      report_write_error(csv_);
      return false;
    }
  }
  return true;
}

bool Run::flush_all() {
  if (!log_.flush()) {
    report_write_error(log_);
    return false;
  }
  if (csv_.is_open() && !csv_.flush()) {
    report_write_error(csv_);
    return false;
  }
  return true;
}

int Run::finish(int rc, const char* reason, std::FILE* out) {
  const double stop_s = now_realtime();
  if (log_.is_open() && !close_log() && !write_failed_) {
    report_write_error(log_);
    rc = 1;
  } else if (!log_.is_open() && log_.failed() && (files_.empty() || files_.back().path != log_.path())) {
    files_.push_back({log_.path(), "log", log_.written_lines(), log_.written_bytes(), log_.not_written()});
  }
  if (!o_.csv_path.empty()) {
    if (csv_.is_open() && !csv_.close() && !write_failed_) {
      report_write_error(csv_);
      rc = 1;
    }
    files_.push_back({csv_.path(), "csv", csv_.written_lines(), csv_.written_bytes(), csv_.not_written()});
  }
  std::uint64_t not_written = lost_after_error_, written = 0;
  for (const FileRecord& fr : files_) {
    if (fr.kind != "log") continue;
    not_written += fr.not_written;
    written += fr.lines;
  }
  nlohmann::json j = stats_json(stats_);
  j["format"] = "slicegrasp-canlog-sidecar 1";
  j["tool"] = "slicegrasp log";
  j["interface"] = o_.iface;
  j["start_time"] = iso_utc(start_s_);
  j["stop_time"] = iso_utc(stop_s);
  j["start_time_s"] = start_s_;
  j["stop_time_s"] = stop_s;
  j["stop_reason"] = reason;
  j["frames_received"] = received_;
  j["frames_not_written"] = not_written;
  j["socket_drops"] = sock_.drops();
  nlohmann::json files = nlohmann::json::array();
  for (const FileRecord& fr : files_)
    files.push_back({{"path", fr.path}, {"kind", fr.kind}, {"lines", fr.lines}, {"bytes", fr.bytes},
                     {"not_written", fr.not_written}});
  j["files"] = files;
  const std::string side = paths_.stem + ".json";
  std::string e;
  if (!write_text_file(side, j.dump(2) + "\n", "sidecar", &e)) {
    std::fprintf(err_, "slicegrasp log: error: %s\n", e.c_str());
    rc = 1;
  }
  std::fprintf(out, "slicegrasp log: %s: %" PRIu64 " frames received, %" PRIu64 " written to %zu file(s), %" PRIu64
               " not written, socket drops %u, stop: %s, sidecar %s\n",
               o_.iface.c_str(), received_, written, files_.size() - (o_.csv_path.empty() ? 0 : 1),
               not_written, sock_.drops(), reason, side.c_str());
  std::fflush(out);
  return rc;
}

bool Run::csv_collides() const {
  const std::string side = paths_.stem + ".json";
  const char* what = nullptr;
  if (same_file(o_.csv_path, side)) {
    what = "the sidecar";
  } else if (!rotating_ && same_file(o_.csv_path, o_.log_path)) {
    what = "the log";
  } else if (rotating_) {
    // a rotated log's name: STEM_ + digits + the log's extension
    namespace fs = std::filesystem;
    const std::string c = fs::absolute(o_.csv_path).lexically_normal().string();
    const std::string s = fs::absolute(paths_.stem).lexically_normal().string() + "_";
    const std::string& e = paths_.ext;
    if (c.size() > s.size() + e.size() && c.compare(0, s.size(), s) == 0 &&
        c.compare(c.size() - e.size(), e.size(), e) == 0 &&
        c.find_first_not_of("0123456789", s.size()) == c.size() - e.size()) {
      what = "one of the rotated logs";
    }
  }
  if (what == nullptr) return false;
  std::fprintf(err_, "slicegrasp log: error: --csv %s is %s\n", o_.csv_path.c_str(), what);
  return true;
}

int Run::go(const std::atomic<bool>& stop, std::FILE* out) {
  if (o_.log_path.empty()) o_.log_path = default_log_name();
  paths_ = split(o_.log_path);
  rotating_ = o_.rotate_bytes > 0 || o_.rotate_s > 0;
  if (o_.rotate_s > 0) rotate_us_ = std::max<std::int64_t>(1, std::llround(o_.rotate_s * 1e6));
  if (!o_.csv_path.empty() && csv_collides()) return 2;
  if (!sock_.open(o_.iface)) {
    std::fprintf(err_, "slicegrasp log: error: %s\n", sock_.error().c_str());
    return 1;
  }
  start_s_ = now_realtime();
  // The CSV first: a CSV that cannot be created must not cost an existing log its contents.
  if (!o_.csv_path.empty()) {
    if (!csv_.open(o_.csv_path) || !csv_.append(kCsvHeader, std::char_traits<char>::length(kCsvHeader))) {
      std::fprintf(err_, "slicegrasp log: error: %s\n", csv_.error().c_str());
      return 1;
    }
  }
  if (!open_next_log()) return 1;
  std::fprintf(out, "slicegrasp log: recording %s to %s%s%s (SIGINT / SIGTERM stops)\n", o_.iface.c_str(),
               log_.path().c_str(), o_.csv_path.empty() ? "" : " and ", o_.csv_path.c_str());
  std::fflush(out);
  const double t0 = now_mono();
  double next_flush = t0 + o_.flush_interval_s;
  LogFrame f;
  const char* reason = "signal";
  int rc = 0;
  bool failed = false;
  auto drain = [&]() -> bool {  // reads everything queued; false on a fatal error
    for (;;) {
      const RawCanSocket::Result r = sock_.receive(&f);
      if (r == RawCanSocket::Result::kOk) {
        if (failed) {  // received, never written
          ++received_;
          ++lost_after_error_;
          continue;
        }
        if (!handle(f)) {
          failed = true;
          return false;
        }
        continue;
      }
      if (r == RawCanSocket::Result::kAgain || r == RawCanSocket::Result::kInterrupted) return true;
      if (r == RawCanSocket::Result::kNetworkDown) {
        std::fprintf(err_, "slicegrasp log: warning: %s is down; still listening\n", o_.iface.c_str());
        return true;
      }
      if (r == RawCanSocket::Result::kGone) {
        std::fprintf(err_, "slicegrasp log: error: interface %s disappeared\n", o_.iface.c_str());
        return false;
      }
      std::fprintf(err_, "slicegrasp log: error: %s\n", sock_.error().c_str());
      return false;
    }
  };
  for (;;) {
    if (stop.load()) break;
    const double now = now_mono();
    if (o_.duration_s > 0 && now - t0 >= o_.duration_s) {
      reason = "duration";
      break;
    }
    const int wait_ms = 100;
    sock_.wait_readable(wait_ms);
    if (!drain()) {
      rc = 1;
      reason = write_failed_ ? "write error" : "socket error";
      break;
    }
    if (now_mono() >= next_flush) {
      if (!flush_all()) {
        rc = 1;
        reason = "write error";
        failed = true;
        break;
      }
      next_flush = now_mono() + o_.flush_interval_s;
    }
  }
  if (!failed) {
    // Stop: every frame the kernel has queued for us is still ours to write.
    if (!drain()) {
      rc = 1;
      reason = write_failed_ ? "write error" : "socket error";
    } else if (!flush_all()) {
      rc = 1;
      reason = "write error";
    }
  } else {
    drain();  // counts what arrived after the failure as not written
  }
  return finish(rc, reason, out);
}

}  // namespace

std::string default_log_name() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "candump-%Y-%m-%d_%H%M%S.log", &tm);
  return b;
}

int record(const RecordOptions& o, const std::atomic<bool>& stop, std::FILE* out, std::FILE* err) {
  if (o.iface.empty()) {
    std::fprintf(err, "slicegrasp log: error: no interface given\n");
    return 2;
  }
  if (!(o.rotate_s >= 0 && o.rotate_s <= 1e9)) {
    std::fprintf(err, "slicegrasp log: error: --rotate-time must lie in [0, 1e9] s\n");
    return 2;
  }
  if (o.rotate_bytes > 0 && o.rotate_s > 0) {
    std::fprintf(err, "slicegrasp log: error: --rotate-size and --rotate-time exclude each other\n");
    return 2;
  }
  if (o.rotate_bytes > 0 && o.rotate_bytes < 4096) {
    std::fprintf(err, "slicegrasp log: error: --rotate-size must be at least 4096 bytes\n");
    return 2;
  }
  Run r(o, err);
  return r.go(stop, out);
}

}  // namespace canlog
}  // namespace slicegrasp
