// canlog/line_file.hpp — a buffered line file that knows which lines reached the disk.
//
// Why it exists: a logger that says "disk full" must also say how many frames
// are not in the file. stdio's FILE buffers hide that; this class keeps its
// own buffer of whole lines, writes it with write(2) and, on a failed or short
// write, knows exactly how many whole lines made it: it cuts the file back to
// the last whole line (ftruncate), so the file stays a valid log, and counts
// every later line as not written.
//
// Usage: open() -> append() per line (item = one frame or CSV row) -> flush()
// when due -> close(). After the first error every call fails fast; error()
// names the file and the system error; not_written() counts the items given
// to append() that are not in the file. close() flushes and checks close(2).
// Limits: one line <= buffer capacity (64 KiB); the flush policy is the
// caller's (flush() when needed() or on a timer). Not thread-safe.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/same_file.hpp"

namespace slicegrasp {
namespace canlog {

/// io/same_file.hpp's check, used so no output overwrites the log or another output.
using hostio::same_file;

class LineFile {
 public:
  static constexpr std::size_t kCapacity = 64 * 1024;
  LineFile() = default;
  ~LineFile();  ///< closes without reporting (call close() to see errors)
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  /// Creates / truncates `path` (mode 0644). false and error() on failure.
  bool open(const std::string& path);
  /// Buffers one whole line (must end with '\n'); flushes first when the buffer
  /// would overflow. false once the file has failed (the line is counted in not_written()).
  bool append(const char* line, std::size_t n);
  bool append(const std::string& s) { return append(s.data(), s.size()); }
  /// Appends each '\n'-ended line of `text` as one line (so each is counted in
  /// not_written() when it is not written, also after the first failure);
  /// false when any was not accepted.
  bool append_lines(const std::string& text);
  /// Writes the buffer out. false on error (see error(), not_written()).
  bool flush();
  /// flush() + close(2). false on any error.
  bool close();

  bool is_open() const noexcept { return fd_ >= 0; }
  bool failed() const noexcept { return failed_; }
  const std::string& error() const noexcept { return error_; }
  const std::string& path() const noexcept { return path_; }
  std::uint64_t written_lines() const noexcept { return written_lines_; }
  std::uint64_t written_bytes() const noexcept { return written_bytes_; }
  /// Lines appended since open() that are not (and will not be) in the file.
  std::uint64_t not_written() const noexcept { return not_written_; }
  /// Bytes buffered, not yet written.
  std::size_t pending_bytes() const noexcept { return buf_.size(); }

 private:
  void set_error(const char* what, int err);

  int fd_ = -1;
  std::string path_;
  std::string buf_;
  std::vector<std::size_t> ends_;  // end offset of each buffered line
  bool failed_ = false;
  std::string error_;
  std::uint64_t written_lines_ = 0, written_bytes_ = 0, not_written_ = 0;
};

}  // namespace canlog
}  // namespace slicegrasp
