#include "cli.hpp"

namespace plcrt::cli {

// The 'lqr' commands are added here by their family.
void add_lqr_commands(CLI::App& app, Env& env) {
  (void)app;
  (void)env;
}

}  // namespace plcrt::cli
