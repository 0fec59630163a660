// canlog/recorder.hpp — `slicegrasp log IFACE`: record every frame to a candump -l file.
//
// Why it exists: hours-long encoder logs that can-utils and python-can read,
// with the accounting (drops, gaps, E2E faults) in a sidecar JSON beside them.
//
// record():
//  * opens a RawCanSocket (every frame, kernel stamps, drop counter);
//  * writes each frame as a candump -l line (candump_line.hpp) to the log file
//    through a LineFile (64 KiB buffer, flushed when full and every
//    flush_interval_s); optionally the decoded CSV (log_report.hpp);
//  * rotation: with rotate_bytes > 0 (a file never exceeds it, one line at
//    least) or rotate_s > 0 (a new file when a frame's time is rotate_s past
//    the current file's first frame, or more; compared in whole microseconds,
//    as the stamps are), files are STEM_000.log, STEM_001.log...;
//    without rotation the log is exactly `log_path`;
//  * stops when `stop` becomes true (SIGINT/SIGTERM in the CLI), after
//    duration_s > 0, or on an error; on a stop it first reads every frame still
//    queued in the socket, so no received frame is lost, then flushes;
//  * a write error (disk full, I/O error) ends the run at once: the message
//    names the file and the system error and counts the frames not written
//    (received, but not whole in the file; a partial last line is cut off);
//  * writes the sidecar STEM.json: the stats_json() accounting plus interface,
//    start/stop time, socket drop counter (SO_RXQ_OVFL), files written, stop reason.
// Returns the exit status: 0 ok, 1 runtime failure (socket, write, interface
// gone), 2 bad arguments. Messages go to `err`, a one-line result to `out`.
#pragma once
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

namespace slicegrasp {
namespace canlog {

struct RecordOptions {
  std::string iface;
  std::string log_path;           ///< "" = candump-YYYY-MM-DD_HHMMSS.log (local time, as candump)
  std::string csv_path;           ///< "" = no CSV
  std::uint64_t rotate_bytes = 0; ///< 0 = no size rotation; else >= 4096
  double rotate_s = 0;            ///< 0 = no time rotation; else (0, 1e9] s, rounded to whole us (at least 1)
  double duration_s = 0;          ///< 0 = until stopped
  double flush_interval_s = 0.25; ///< longest time a received frame waits in memory
};

/// The default file name candump -l would use now.
std::string default_log_name();

int record(const RecordOptions& o, const std::atomic<bool>& stop, std::FILE* out, std::FILE* err);

}  // namespace canlog
}  // namespace slicegrasp
