// canlog/log_report.hpp — the outputs derived from LogStats: decoded CSV rows, sidecar JSON, text summary.
//
// Why it exists: the recorder and the offline decoder write the same CSV
// columns and the same accounting, from one implementation.
//
// CSV (one row per joint per ENCODER frame, header kCsvHeader):
//   time_s      receive time, seconds since the epoch, 6 decimals (the log's stamp)
//   node        node id 1..3
//   finger      0 / 1
//   joint       0 proximal, 1 distal
//   raw_counts  14-bit encoder count 0..16383
//   angle_rad   raw_counts * 2 pi / 16384 (the sensor's angle, 0..2 pi)
//   joint_rad   joint angle from the home zeros (see log_stats.hpp); empty until
//               the node's zeros (PARAM_RESP 9..12) appear in the log
//   flags       the sensor's flags 0..15 (1 parity, 2 magnet low, 4 magnet high, 8 stale)
//   sample      the frame's 8-bit sample counter
//   e2e         the frame's E2E class (ok, some lost, wrong crc, repeated, wrong sequence)
//   interface   the frame's interface (a log of several buses keeps them apart;
//               quoted as RFC 4180 says, io/csv.hpp, when the name needs it)
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "log_stats.hpp"

namespace slicegrasp {
namespace canlog {

inline constexpr const char* kCsvHeader = "time_s,node,finger,joint,raw_counts,angle_rad,joint_rad,flags,sample,e2e,interface\n";

/// Appends the CSV rows of a decoded encoder frame (none for other frames) to `out`.
/// Returns how many rows were appended (0 or 2).
int append_csv_rows(const LogFrame& f, const Decoded& d, std::string* out);

/// One output file of a run, for the sidecar.
struct FileRecord {
  std::string path;
  std::string kind;  ///< "log" or "csv"
  std::uint64_t lines = 0, bytes = 0, not_written = 0;
};

/// The accounting as JSON: frames (total, per kind, per id with name and rate),
/// node ids, versions and calibration, sample-counter gaps per sensor stream,
/// E2E classes per id. The recorder adds its run fields around it.
nlohmann::json stats_json(const LogStats& s);

/// Human-readable summary (rates, gaps, faults per sensor), several lines.
void print_summary(const LogStats& s, std::FILE* out);

/// Writes `text` to `path` through hostio::OutputFile (io/output_file.hpp: a
/// temporary file beside it, renamed over it once complete, so a failed write
/// leaves an earlier file as it was). `what` names the output in the message.
/// False and `err` ("PATH: cannot open for writing the WHAT: REASON", ...)
/// on failure.
bool write_text_file(const std::string& path, const std::string& text, const char* what, std::string* err);

/// "2026-12-13T13:15:00.123456Z" for a time in microseconds since the epoch;
/// a time gmtime() cannot represent is written as "SECONDS.MICROSECONDS s since the epoch".
std::string iso_utc_us(std::int64_t epoch_us);
/// The same for seconds (the recorder's clock readings), rounded to microseconds.
std::string iso_utc(double epoch_s);

}  // namespace canlog
}  // namespace slicegrasp
