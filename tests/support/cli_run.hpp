// tests/support/cli_run.hpp — runs the `slicegrasp` executable as a user would
// (through /bin/sh, stdin from /dev/null) and captures exit status, stdout and
// stderr. Host tests only (uses std::system and temporary files).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// Every user runs the executable of the build on the repository's files.
#ifndef SLICEGRASP_CLI
#error "SLICEGRASP_CLI must name the slicegrasp executable"
#endif
#ifndef SLICEGRASP_SOURCE_DIR
#error "SLICEGRASP_SOURCE_DIR must name the repository"
#endif

namespace slicegrasp_test {

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

struct CliRun {
  int code = -1;  ///< exit status; -1 when the process did not exit (a signal: a crash)
  std::string out;
  std::string err;
};

/// Runs `exe` with `args` (each quoted). `prefix` is prepended to the shell
/// command (e.g. "timeout 120 ").
inline CliRun run_cli(const std::string& exe, const std::vector<std::string>& args,
                      const std::string& prefix = std::string()) {
  namespace fs = std::filesystem;
  static int serial = 0;
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = "slicegrasp_run_" + std::to_string(static_cast<long long>(::getpid())) +
                           "_" + std::to_string(++serial);
  const fs::path out = dir / (stem + ".out");
  const fs::path err = dir / (stem + ".err");
  std::string cmd = prefix + shell_quote(exe);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  cmd += " </dev/null >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

}  // namespace slicegrasp_test
