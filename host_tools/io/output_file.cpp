// io/output_file.cpp — see output_file.hpp.
#include "io/output_file.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <atomic>

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

namespace slicegrasp {
namespace hostio {

namespace {

// The process's umask, read once (umask() can only be read by setting it).
mode_t process_umask() {
  static const mode_t m = [] {
    const mode_t old = ::umask(022);
    ::umask(old);
    return old;
  }();
  return m;
}

// A temporary file in `dir` for `name`: ".NAME.XXXXXX", or ".slicegrasp.XXXXXX"
// for a name so long that the suffix would pass NAME_MAX. Returns the fd (or
// -1, errno set) and the path in *temp.
int make_temp(const std::filesystem::path& dir, const std::string& name, std::string* temp) {
  const std::string base = name.size() <= 200 ? "." + name + ".XXXXXX" : std::string(".slicegrasp.XXXXXX");
  *temp = (dir / base).string();
  const int fd = ::mkstemp(&(*temp)[0]);
  if (fd < 0) temp->clear();  // nothing of ours to remove
  return fd;
}

// Copies all of `from` into `to` (truncated, its inode and links kept) and
// syncs it. Returns 0 or the errno of the failure.
int copy_into(const std::string& from, const std::string& to) {
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) return errno;
  const int out = ::open(to.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (out < 0) {
    const int e = errno;
    ::close(in);
    return e;
  }
  int err = 0;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(in, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = errno;
      break;
    }
    if (n == 0) break;
    for (ssize_t done = 0; done < n;) {
      const ssize_t w = ::write(out, buf + done, static_cast<std::size_t>(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        err = w < 0 ? errno : EIO;
        break;
      }
      done += w;
    }
    if (err != 0) break;
  }
  if (err == 0 && ::fsync(out) != 0) err = errno;
  if (::close(out) != 0 && err == 0) err = errno;
  ::close(in);
  return err;
}

// A name of an open descriptor (/dev/stdout, /dev/stderr, /dev/fd/N,
// /proc/PID/fd/N): it stands for the stream, whatever file the link resolves
// to, so it is written, not replaced.
bool names_a_stream(const std::string& path) {
  std::error_code ec;
  const std::string abs = std::filesystem::absolute(path, ec).lexically_normal().string();
  if (ec) return false;
  if (abs == "/dev/stdout" || abs == "/dev/stderr" || abs.rfind("/dev/fd/", 0) == 0) return true;
  if (abs.rfind("/proc/", 0) != 0) return false;
  const std::size_t fd = abs.find("/fd/", 6);
  return fd != std::string::npos && abs.find('/', 6) == fd;  // /proc/PID/fd/...
}

// Temporary files that a terminating signal must not leave behind, in fixed
// slots: the handler may make only async-signal-safe calls, so it reads no
// heap. A path is complete before its slot is marked live.
constexpr int kTempSlots = 16;
constexpr std::size_t kTempPathMax = 4096;
char g_temp_path[kTempSlots][kTempPathMax];
volatile std::sig_atomic_t g_temp_live[kTempSlots];

extern "C" void remove_temps_and_reraise(int sig) {
  for (int i = 0; i < kTempSlots; ++i) {
    if (g_temp_live[i] == 0) continue;
    std::atomic_signal_fence(std::memory_order_acquire);  // the path written before the flag
    ::unlink(g_temp_path[i]);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);  // die of the signal, as without the handler (exit status 128 + sig)
}

// SIGINT, SIGTERM and SIGHUP get the handler only where they still have their
// default action: a command with its own handler (canlog's graceful stop)
// or an ignored signal (nohup's SIGHUP) keeps it.
void install_temp_cleanup() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = remove_temps_and_reraise;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

// Returns the slot that now holds `path`, or -1 when every slot is taken or
// the path is too long (the file is then removed by discard() only).
int register_temp(const std::string& path) {
  if (path.size() >= kTempPathMax) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    if (g_temp_live[i] != 0) continue;
    std::memcpy(g_temp_path[i], path.c_str(), path.size() + 1);
    std::atomic_signal_fence(std::memory_order_release);  // the path before the flag
    g_temp_live[i] = 1;
    return i;
  }
  return -1;
}

// Holds SIGINT, SIGTERM and SIGHUP back for its lifetime (delivered when it
// ends): around a temporary's creation and registration, so no signal finds
// a file it does not know of, and around a commit's copy, so none cuts the
// destination short and then removes the only complete output.
class HoldStopSignals {
 public:
  HoldStopSignals() noexcept {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigaddset(&s, SIGHUP);
    held_ = ::pthread_sigmask(SIG_BLOCK, &s, &old_) == 0;
  }
  ~HoldStopSignals() {
    if (held_) ::pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  HoldStopSignals(const HoldStopSignals&) = delete;
  HoldStopSignals& operator=(const HoldStopSignals&) = delete;

 private:
  sigset_t old_;
  bool held_ = false;
};

// Flushes `path`'s data to the device (fsync): a rename that reaches the disk
// before the data would leave an empty or short file after a power cut.
// Returns 0 or the errno of the failure.
int sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return err;
}

// Makes a rename in `dir` durable; best effort (a directory that cannot be
// opened or synced leaves the rename as durable as the file system makes it).
void sync_dir(const std::string& dest) {
  const std::filesystem::path p(dest);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

OutputFile::~OutputFile() { discard(); }

void OutputFile::release_slot() {
  if (slot_ >= 0) g_temp_live[slot_] = 0;
  slot_ = -1;
}

void OutputFile::discard() {
  if (file_.is_open()) file_.close();
  if (!temp_.empty()) ::unlink(temp_.c_str());
  release_slot();
  temp_.clear();
  open_ = false;
}

void OutputFile::open(const std::string& path, const char* what) {
  namespace fs = std::filesystem;
  discard();
  path_ = path;
  what_ = what;
  copy_ = false;
  const auto fail = [&](int err) {
    throw std::runtime_error(path + ": cannot open for writing the " + what_ + ": " + std::strerror(err));
  };
  struct stat st {}, lst {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  const bool dangling = !exists && ::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode);
  if ((exists && !S_ISREG(st.st_mode)) || dangling || names_a_stream(path)) {
    // Appending: /dev/stdout reopened with O_TRUNC would cut the file the
    // shell appends it to; a device or a FIFO does not mind.
    file_.open(path, std::ios::binary | std::ios::app);
    if (!file_) fail(errno);
    dest_ = path;
    open_ = true;
    return;
  }
  std::error_code ec;
  dest_ = exists ? fs::canonical(path, ec).string() : path;
  if (ec) fail(ec.value());
  const fs::path dest(dest_);
  const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  const std::string name = dest.filename().string();
  // Renaming a new inode over the destination would part its hard links, and
  // give someone else's file our owner: such a file gets the complete output
  // copied into it at commit() instead.
  copy_ = exists && (st.st_nlink > 1 || (::geteuid() != 0 && st.st_uid != ::geteuid()));
  install_temp_cleanup();
  int fd = -1;
  {
    const HoldStopSignals hold;  // until the temporary is registered
    fd = make_temp(dir, name, &temp_);
    if (fd < 0 && exists) {
      // A directory we may not write (read-only, or sticky with someone else's
      // file) holding a file we may: the temporary goes to TMPDIR, copied in.
      const int err = errno;
      if (::access(dest_.c_str(), W_OK) != 0) fail(err);
      const fs::path tmp = fs::temp_directory_path(ec);
      if (ec) fail(err);  // no TMPDIR either: the directory's error
      fd = make_temp(tmp, name, &temp_);
      copy_ = true;
    }
    if (fd < 0) fail(errno);
    slot_ = register_temp(temp_);
  }
  // mkstemp makes 0600: give the output the destination's mode (and, as root,
  // its owner), or a new file's usual 0666 less the umask.
  const mode_t mode = exists ? (st.st_mode & 07777) : (0666 & ~process_umask());
  int err = ::fchmod(fd, mode) == 0 ? 0 : errno;
  if (err == 0 && exists && !copy_ && (st.st_uid != ::geteuid() || st.st_gid != ::getegid())) {
    if (::fchown(fd, st.st_uid, st.st_gid) != 0) {
      copy_ = true;  // the group could not be kept: copy into the file instead
    }
  }
  ::close(fd);
  if (err != 0) {
    discard();
    fail(err);
  }
  file_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    err = errno;
    discard();
    fail(err);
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
  if (temp_.empty()) {  // written directly
    open_ = false;
    return;
  }
  if (const int err = sync_file(temp_); err != 0) {
    discard();
    throw std::runtime_error(path_ + ": error while writing the " + what_ + ": " + std::strerror(err));
  }
  if (!copy_) {
    if (std::rename(temp_.c_str(), dest_.c_str()) == 0) {
      release_slot();  // after the rename: a signal between unlinks a name that is gone
      temp_.clear();
      open_ = false;
      sync_dir(dest_);
      return;
    }
    const int err = errno;
    if (err != EPERM && err != EACCES && err != EXDEV) {
      discard();
      throw std::runtime_error(path_ + ": cannot replace it with the " + what_ + ": " + std::strerror(err));
    }
    // e.g. a sticky directory: the file may be written, not replaced.
  }
  const HoldStopSignals hold;  // a stop waits for the copy and the temporary's removal
  const int err = copy_into(temp_, dest_);
  if (err != 0) {
    // The destination may now be cut short: keep the complete output.
    const std::string kept = temp_;
    release_slot();
    temp_.clear();
    open_ = false;
    throw std::runtime_error(path_ + ": error while writing the " + what_ + ": " + std::strerror(err) +
                             "; the complete output is kept in " + kept);
  }
  discard();
}

}  // namespace hostio
}  // namespace slicegrasp
