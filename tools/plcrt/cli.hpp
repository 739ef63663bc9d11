#pragma once
// The plcrt command line. Each command family adds its subcommands to the CLI11 app; a
// command's callback sets `Env::exit_code` (env.hpp).
#include <CLI/CLI.hpp>

#include "env.hpp"

namespace plcrt::cli {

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
void add_dds_commands(CLI::App& app, Env& env);        // monitor, set, force, unforce, ack, reload, record
void add_sweep_command(CLI::App& app, Env& env);       // sweep (cmd_sweep.cpp)

}  // namespace plcrt::cli
