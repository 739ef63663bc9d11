#pragma once
// The plcrt command line. Each command family adds its subcommands to the CLI11 app; a
// command's callback sets `Env::exit_code` (0 ok, 1 test failures, 2 bad input or usage).
#include <iosfwd>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "plcrt/runtime/registry.hpp"

namespace plcrt::cli {

struct Env {
  Registry registry;
  std::ostream& out;
  std::ostream& err;
  int exit_code = 0;
  bool err_is_tty = false;
};

// Runs the command line in-process: args exclude the program name.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Command families (one source file each).
void add_core_commands(CLI::App& app, Env& env);    // check, blocks, schema, graph, inspect, sim, test
void add_run_command(CLI::App& app, Env& env);      // run (cmd_run.cpp)
void add_fuzzy_commands(CLI::App& app, Env& env);   // fuzzy eval|bench|surface
void add_nn_commands(CLI::App& app, Env& env);      // nn train
void add_lqr_commands(CLI::App& app, Env& env);     // lqr
void add_kin_commands(CLI::App& app, Env& env);     // kin ik|fk|jacobian|workspace
void add_preflight_commands(CLI::App& app, Env& env);  // preflight
void add_retain_commands(CLI::App& app, Env& env);     // retain show
void add_canopen_commands(CLI::App& app, Env& env);    // canopen-node (cmd_canopen.cpp)

}  // namespace plcrt::cli
