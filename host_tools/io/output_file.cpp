// io/output_file.cpp — see output_file.hpp.
#include "io/output_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

namespace slicegrasp {
namespace hostio {

namespace {

// The process's umask, without changing it (umask() can only be read by setting it).
mode_t current_umask() {
  const mode_t m = ::umask(022);
  ::umask(m);
  return m;
}

}  // namespace

OutputFile::~OutputFile() { discard(); }

void OutputFile::discard() {
  if (file_.is_open()) file_.close();
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
  open_ = false;
}

void OutputFile::open(const std::string& path, const char* what) {
  namespace fs = std::filesystem;
  discard();
  path_ = path;
  what_ = what;
  const auto fail = [&](const std::string& reason) {
    throw std::runtime_error(path + ": cannot open for writing the " + what_ + ": " + reason);
  };
  struct stat st {}, lst {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  const bool dangling = !exists && ::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode);
  if ((exists && !S_ISREG(st.st_mode)) || dangling) {
    // A device or a FIFO (streamed to as it is written), or a dangling link.
    file_.open(path, std::ios::binary | std::ios::trunc);
    if (!file_) fail(std::strerror(errno));
    dest_ = path;
    open_ = true;
    return;
  }
  std::error_code ec;
  dest_ = exists ? fs::canonical(path, ec).string() : path;
  if (ec) fail(ec.message());
  const fs::path dest(dest_);
  const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  std::string name = (dir / ("." + dest.filename().string() + ".XXXXXX")).string();
  const int fd = ::mkstemp(&name[0]);
  if (fd < 0) fail(std::strerror(errno));
  temp_ = name;
  // mkstemp makes 0600: give the output the mode (and, where allowed, the
  // owner) the destination has, or a new file's usual 0666 less the umask.
  const mode_t mode = exists ? (st.st_mode & 07777) : (0666 & ~current_umask());
  const bool moded = ::fchmod(fd, mode) == 0;
  if (exists && (st.st_uid != ::geteuid() || st.st_gid != ::getegid())) {
    if (::fchown(fd, st.st_uid, st.st_gid) != 0) { /* not root: the file becomes ours, as with any new file */ }
  }
  ::close(fd);
  if (!moded) {
    const int err = errno;
    discard();
    fail(std::strerror(err));
  }
  file_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    const int err = errno;
    discard();
    fail(std::strerror(err));
  }
  open_ = true;
}

void OutputFile::commit() {
  if (!open_) return;
  file_.flush();
  file_.close();
  if (!file_) {
    discard();
    throw std::runtime_error(path_ + ": error while writing the " + what_);
  }
  if (!temp_.empty()) {
    struct stat st {};
    if (::stat(dest_.c_str(), &st) == 0 && st.st_nlink > 1) {
      // A file of several names: renaming would part them, so the complete
      // output is copied into it (it was read intact until now).
      std::ifstream in(temp_, std::ios::binary);
      std::ofstream out(dest_, std::ios::binary | std::ios::trunc);
      if (in.peek() != std::ifstream::traits_type::eof()) out << in.rdbuf();
      out.close();
      const bool written = static_cast<bool>(out);
      discard();
      if (!written) throw std::runtime_error(path_ + ": error while writing the " + what_);
      return;
    }
    if (std::rename(temp_.c_str(), dest_.c_str()) != 0) {
      const int err = errno;
      discard();
      throw std::runtime_error(path_ + ": cannot replace it with the " + what_ + ": " + std::strerror(err));
    }
    temp_.clear();
  }
  open_ = false;
}

}  // namespace hostio
}  // namespace slicegrasp
