#pragma once
// What every command and the in-process entry point share, without the CLI11 headers: CLI11
// 2.1.2 (Debian) is header-only and costs about 11 s of compile time per file that includes it
// (measured at -O3), so only the files that add options (cli.hpp) include it, and the tests,
// which only call run_cli, do not.
#include <iosfwd>
#include <string>
#include <vector>

#include "plcrt/runtime/registry.hpp"

namespace plcrt::cli {

// A command's callback sets `exit_code` (0 ok, 1 test failures, 2 bad input or usage).
struct Env {
  Registry registry;
  std::ostream& out;
  std::ostream& err;
  int exit_code = 0;
  bool err_is_tty = false;
  // The process ends when the command returns (main's run, not the in-process test harness):
  // what it built may be left to the exit instead of being torn down.
  bool process_exits = false;
};

// Runs the command line in-process: args exclude the program name.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace plcrt::cli
