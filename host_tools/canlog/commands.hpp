// canlog/commands.hpp — the `slicegrasp log ...` and `slicegrasp ctl ...` subcommands.
//
// Why it exists: the CLI's main file (host_tools/slicegrasp_main.cpp) stays the
// planner's; it only constructs CanTools next to its own subcommands and runs
// it when one of ours was parsed.
//
//   slicegrasp log IFACE [-o FILE.log] [--csv FILE.csv] [--rotate-size BYTES | --rotate-time S] [--duration S]
//   slicegrasp log decode FILE.log [--csv OUT.csv] [--plot OUT.svg] [--json OUT.json]
//   slicegrasp log replay FILE.log IFACE [--speed X]
//   slicegrasp ctl IFACE enable|disable|home|open|close|stop|status|execute [PLAN.json]
//                  [--node-id N] [--rank R] [--timeout S] [--hold] [--watch] [--duration S]
// Exit status of all of them: 0 success, 1 runtime failure (socket, bus,
// gripper, write error), 2 bad input or arguments (usage, malformed log line,
// unreadable plan). SIGINT / SIGTERM stop `log`, `log replay` and the
// `ctl --hold` / `--watch` loops cleanly.
#pragma once
#include <string>

namespace CLI {
class App;
}

namespace slicegrasp {
namespace cli {

class CanTools {
 public:
  /// Registers `log` (with `decode`, `replay`) and `ctl` on `app`.
  explicit CanTools(CLI::App& app);
  ~CanTools();
  CanTools(const CanTools&) = delete;
  CanTools& operator=(const CanTools&) = delete;
  /// Whether `name` is one of the commands registered here.
  static bool is_command(const std::string& name);
  /// True when the parse selected one of our commands.
  bool parsed() const;
  /// Runs it; returns the exit status.
  int run();

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace cli
}  // namespace slicegrasp
