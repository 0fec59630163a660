// canlog/offline.hpp — reading recorded logs back: decode (CSV, summary, SVG plots) and replay.
//
// Why it exists: `slicegrasp log decode` and `slicegrasp log replay` read the
// files `slicegrasp log` or `candump -l` wrote, with one strict reader.
//
// LogReader / for_each_frame(): reads FILE line by line; blank lines are
// skipped; candump -d's "DROPCOUNT: dropped N CAN frames on 'IFACE' socket
// (total drops M)" lines go to `on_drop` (the kernel dropped N frames before
// candump read them); any other line that parse_line() refuses is an error
// "FILE:LINE:COLUMN: message" (LogError). The callback sees each frame in file
// order.
//
// Lines are at most kMaxLogLine characters (a frame line is at most about 190:
// a longer one is an error at once, not a read into all of memory). A
// directory or a file that cannot be opened is refused when the LogReader is
// made, before anything is read, so decode creates no output for it.
//
// decode(): LogStats over every frame; CSV (log_report.hpp's columns) when
// csv_path is set; the summary to `out`; an SVG (svg_plot.hpp) when plot_path
// is set: panel 1 the four joint angles per node (rad; from the node's home
// zeros when the log has them, else the sensor angles raw * 2 pi / 16384),
// panel 2 the motor current per finger (A); frames the E2E check refuses are
// not plotted. Exit status 0, 2 for a malformed or unreadable log or for an
// output that is the log or another output (checked before anything is
// written), 1 when an output cannot be written. Memory: O(ids seen) without a
// plot; with one, every usable encoder and motor sample is kept until the end
// (16 bytes each: about 0.3 GB for an hour at the default rates).
//
// replay(): sends every data / remote / FD frame on IFACE at its original
// spacing divided by `speed` (1e-6 .. 1e9), measured from the first frame
// (frames stamped earlier than the one before are sent at once and counted in
// a warning; waits are cut to 100 ms slices so `stop` ends one at once); error
// frames are not sent (a controller makes those, not a sender) and are
// counted. Whole file parsed before the first frame is sent (a malformed line
// sends nothing: exit 2). A full transmit queue is retried for up to 1 s per
// frame, then the frame is counted as dropped. Stops early when `stop` is set.
// Exit 0 (all sent), 1 (socket error or frames dropped), 2 (bad input).
#pragma once
#include <atomic>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "candump_line.hpp"

namespace slicegrasp {
namespace canlog {

struct LogError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxLogLine = 1024;

/// One DROPCOUNT line of candump -d.
struct DropReport {
  std::uint64_t dropped = 0;  ///< frames the kernel dropped since the previous report
  std::string iface;          ///< the socket's interface ("any" for candump any)
};

/// An open log. The constructor throws LogError for a directory or a file
/// that cannot be opened.
class LogReader {
 public:
  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;
  /// Calls `fn` per frame and `on_drop` (when set) per DROPCOUNT line. Throws
  /// LogError (malformed line, read error). Returns the number of frames.
  std::uint64_t for_each_frame(const std::function<void(const LogFrame&)>& fn,
                               const std::function<void(const DropReport&)>& on_drop = {});

 private:
  std::string path_;
  std::FILE* fp_ = nullptr;
};

/// LogReader(path).for_each_frame(fn, on_drop).
std::uint64_t for_each_frame(const std::string& path, const std::function<void(const LogFrame&)>& fn,
                             const std::function<void(const DropReport&)>& on_drop = {});

struct DecodeOptions {
  std::string log_path;
  std::string csv_path;   ///< "" = none
  std::string plot_path;  ///< "" = none
  std::string json_path;  ///< "" = none: the accounting as JSON (stats_json)
};
int decode(const DecodeOptions& o, std::FILE* out, std::FILE* err);

struct ReplayOptions {
  std::string log_path;
  std::string iface;
  double speed = 1.0;
};
int replay(const ReplayOptions& o, const std::atomic<bool>& stop, std::FILE* out, std::FILE* err);

}  // namespace canlog
}  // namespace slicegrasp
