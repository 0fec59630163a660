// canlog/line_file.cpp — write(2)-based line buffering with exact accounting.
#include "line_file.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace slicegrasp {
namespace canlog {


LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

void LineFile::set_error(const char* what, int err) {
  failed_ = true;
  error_ = std::string(what) + " " + path_ + ": " + std::strerror(err);
}

bool LineFile::open(const std::string& path) {
  path_ = path;
  buf_.clear();
  buf_.reserve(kCapacity);
  ends_.clear();
  failed_ = false;
  error_.clear();
  written_lines_ = written_bytes_ = not_written_ = 0;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    set_error("cannot create", errno);
    return false;
  }
  return true;
}

bool LineFile::append(const char* line, std::size_t n) {
  if (failed_ || fd_ < 0) {
    ++not_written_;
    if (!failed_) {
      failed_ = true;
      error_ = "write to " + path_ + ": file not open";
    }
    return false;
  }
  if (buf_.size() + n > kCapacity && !flush()) {
    ++not_written_;
    return false;
  }
  buf_.append(line, n);
  ends_.push_back(buf_.size());
  return true;
}

bool LineFile::append_lines(const std::string& text) {
  bool ok = true;
  for (std::size_t from = 0; from < text.size();) {
    const std::size_t eol = text.find('\n', from);
    const std::size_t end = eol == std::string::npos ? text.size() : eol + 1;
    ok = append(text.data() + from, end - from) && ok;
    from = end;
  }
  return ok;
}

bool LineFile::flush() {
  if (failed_) return false;
  if (fd_ < 0) return buf_.empty();
  std::size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t w = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int e = w < 0 ? errno : ENOSPC;
      // whole lines that made it; cut a partial line off so the file stays valid
      std::size_t whole = 0, whole_bytes = 0;
      while (whole < ends_.size() && ends_[whole] <= done) whole_bytes = ends_[whole++];
      if (whole_bytes < done) {
        const off_t keep = static_cast<off_t>(written_bytes_ + whole_bytes);
        if (::ftruncate(fd_, keep) != 0) {
          // the partial line stays; it is still counted as not written
        }
      }
      written_lines_ += whole;
      written_bytes_ += whole_bytes;
      not_written_ += ends_.size() - whole;
      buf_.clear();
      ends_.clear();
      set_error("writing", e);
      return false;
    }
    done += static_cast<std::size_t>(w);
  }
  written_lines_ += ends_.size();
  written_bytes_ += buf_.size();
  buf_.clear();
  ends_.clear();
  return true;
}

bool LineFile::close() {
  if (fd_ < 0) return !failed_;
  const bool ok = flush();
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0 && ok) {
    set_error("closing", errno);
    return false;
  }
  return ok;
}

}  // namespace canlog
}  // namespace slicegrasp
