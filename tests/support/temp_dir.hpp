// temp_dir.hpp — a temporary directory for tests that write files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace sgtest {

/// A fresh directory under the system's temporary directory, named
/// PREFIX_PID_SERIAL, removed with everything in it at scope exit.
struct TempDir {
  std::filesystem::path dir;
  explicit TempDir(const std::string& prefix) {
    static int serial = 0;
    dir = std::filesystem::temp_directory_path() /
          (prefix + "_" + std::to_string(static_cast<long long>(::getpid())) + "_" + std::to_string(++serial));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// Writes `bytes` to DIR/name and returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::filesystem::path p = dir / name;
    std::ofstream f(p, std::ios::binary);
    f << bytes;
    return p.string();
  }
};

}  // namespace sgtest
