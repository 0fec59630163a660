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
// file_id(path, &id): the device and inode of a regular file, the identity
// same_file() compares, as a key; FileSet: a set of them, so asking whether a
// path names one of many files is one stat and a lookup, not one stat each.
//
// output_clash(inputs, role, outputs, dash_is_stdout): the check every
// command runs before it opens an output: the first output that
// names an input or an earlier output, as a message, or "" when none does.
#pragma once
#include <cstddef>
#include <filesystem>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <sys/stat.h>

namespace slicegrasp {
namespace hostio {

/// Device and inode of a regular file.
using FileId = std::pair<dev_t, ino_t>;

/// True and *id when `path` names an existing regular file (symbolic links
/// followed); false otherwise.
inline bool file_id(const std::string& path, FileId* id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  *id = FileId{st.st_dev, st.st_ino};
  return true;
}

/// Files as same_file() compares them, so contains(p) is same_file(p, q) for
/// some q of `paths`, in one stat and a lookup: existing regular files by
/// file_id(), paths that do not exist by their absolute path with links and
/// ".." resolved as far as they exist; other existing files (devices, pipes)
/// never match.
class FileSet {
 public:
  explicit FileSet(const std::vector<std::string>& paths) {
    for (const std::string& p : paths) {
      Key k;
      if (key(p, &k)) keys_.insert(std::move(k));
    }
  }
  bool contains(const std::string& path) const {
    Key k;
    return key(path, &k) && keys_.count(k) != 0;
  }

 private:
  // (id, "") for an existing regular file, ({0, 0}, name) for a path that
  // does not exist; false for any other file, or a name that cannot be resolved.
  using Key = std::pair<FileId, std::string>;
  static bool key(const std::string& path, Key* k) {
    namespace fs = std::filesystem;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      if (!S_ISREG(st.st_mode)) return false;
      *k = Key{FileId{st.st_dev, st.st_ino}, std::string()};
      return true;
    }
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(fs::absolute(path, ec), ec);
    if (ec) return false;
    *k = Key{FileId{}, c.string()};
    return true;
  }
  std::set<Key> keys_;
};

inline bool same_file(const std::string& a, const std::string& b) { return FileSet({b}).contains(a); }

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
