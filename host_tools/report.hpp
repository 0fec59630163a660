// host_tools/report.hpp — the paper's Table 1 for many objects (`slicegrasp
// report`), batch sharding (`--shard I/N`) and a terminal progress bar.
//
// Why it exists: the paper reports, per object, the grasps tested, the grasps
// found, the total planning time and the time per found grasp (Table 1);
// `report` reproduces that table for any set of files, and `--shard` splits a
// dataset of thousands of objects across machines deterministically.
//
// Units: seconds in Row; the tables print milliseconds (total) and
// microseconds (per found grasp), as the column headers say.
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace slicegrasp {
namespace hostio {

/// One object's line of Table 1.
struct ReportRow {
  std::string file;
  bool ok = false;            ///< planned; false: `error` says why
  std::string error;
  std::size_t points = 0;     ///< points the planner saw
  std::string cls;            ///< PCA class ("1-D", "3-D large", ...)
  std::size_t tested = 0;     ///< grasps tested (pool candidates run)
  std::size_t found = 0;      ///< found grasps (force closure, epsilon >= threshold)
  double plan_s = 0;          ///< plan() time, s (the paper's "total time")
  double load_s = 0;          ///< loading and preparation, s (not in the paper's total)
};

/// Time per found grasp, s; negative when nothing was found.
double per_found_s(const ReportRow& r);

/// Table 1 as Markdown (a header, one line per row, failures with their error).
void write_markdown(std::ostream& o, const std::vector<ReportRow>& rows);

/// Table 1 as CSV (RFC 4180 quoting): file,ok,points,class,tested,found,
/// total_ms,per_found_us,load_ms,error.
void write_csv(std::ostream& o, const std::vector<ReportRow>& rows);

/// A shard I of N (1 <= I <= N).
struct Shard {
  std::size_t index = 1;
  std::size_t count = 1;
};

/// Parses "I/N"; throws std::invalid_argument naming the limit otherwise.
Shard parse_shard(const std::string& text);

/// The files of shard `s`: the k-th file (0-based, in the order given) goes
/// to shard (k mod N) + 1. Deterministic; the N shards partition the list.
std::vector<std::string> select_shard(const std::vector<std::string>& files, const Shard& s);

/// Draws "[=====     ] done/total name" on `o` with a carriage return when
/// `enabled` (the caller passes isatty(2)); a newline when done == total.
void progress(std::ostream& o, bool enabled, std::size_t done, std::size_t total,
              const std::string& name);

}  // namespace hostio
}  // namespace slicegrasp
