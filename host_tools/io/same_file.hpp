// io/same_file.hpp — whether two paths name the same file, so no output of a
// command overwrites its input or another of its outputs.
//
// same_file(a, b): true when both name the same regular file, existing (the
// same device and inode: hard links, symbolic links, "./x" and "x" all match)
// or to be created (the same absolute path once symbolic links and ".." are
// resolved as far as they exist). Devices and pipes (/dev/null, /dev/stdout)
// never match: writing one twice loses nothing. One path existing and the
// other not: different files. Host code (std::filesystem); thread-safe.
#pragma once
#include <filesystem>
#include <string>
#include <system_error>

#include <sys/stat.h>

namespace slicegrasp {
namespace hostio {

inline bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  struct stat sa {}, sb {};
  const bool ea = ::stat(a.c_str(), &sa) == 0, eb = ::stat(b.c_str(), &sb) == 0;
  if ((ea && !S_ISREG(sa.st_mode)) || (eb && !S_ISREG(sb.st_mode))) return false;
  if (ea && eb) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  if (ea != eb) return false;
  std::error_code e1, e2;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, e1), e1);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, e2), e2);
  return !e1 && !e2 && ca == cb;
}

}  // namespace hostio
}  // namespace slicegrasp
