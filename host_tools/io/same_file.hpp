// io/same_file.hpp — whether two paths name the same file, so no output of a
// command overwrites its input or another of its outputs.
//
// same_file(a, b): true when both name the same regular file, existing (the
// same device and inode: hard links, symbolic links, "./x" and "x" all match)
// or to be created (the same absolute path once symbolic links and ".." are
// resolved as far as they exist). Devices and pipes (/dev/null, /dev/stdout)
// never match: writing one twice loses nothing. One path existing and the
// other not: different files. Host code (std::filesystem); thread-safe.
//
// output_clash(inputs, role, outputs, dash_is_stdout): the check every
// command runs before it opens an output: the first output that
// names an input or an earlier output, as a message, or "" when none does.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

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

/// Outputs as (flag, path) pairs in the order the command names them, e.g.
/// {"--csv", "a.csv"}. A path "" is no output; with `dash_is_stdout`, "-"
/// is stdout and not a file. Returns "FLAG PATH is ROLE" for the first output
/// that names an input (`input_role` says what the inputs are, e.g. "an input
/// file"), "FLAG1 and FLAG2 name the same file PATH" for two outputs that name
/// one file, and "" when every output is its own file.
inline std::string output_clash(const std::vector<std::string>& inputs, const char* input_role,
                                const std::vector<std::pair<const char*, std::string>>& outputs,
                                bool dash_is_stdout) {
  const auto is_file = [&](const std::string& p) { return !p.empty() && !(dash_is_stdout && p == "-"); };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (!is_file(path)) continue;
    for (const std::string& in : inputs) {
      if (same_file(path, in)) return std::string(flag) + " " + path + " is " + input_role;
    }
    for (std::size_t k = 0; k < i; ++k) {
      if (is_file(outputs[k].second) && same_file(path, outputs[k].second)) {
        return std::string(outputs[k].first) + " and " + flag + " name the same file " + path;
      }
    }
  }
  return "";
}

}  // namespace hostio
}  // namespace slicegrasp
