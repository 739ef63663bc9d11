#include "cli.hpp"

namespace plcrt::cli {

// The 'nn' commands are added here by their family.
void add_nn_commands(CLI::App& app, Env& env) {
  (void)app;
  (void)env;
}

}  // namespace plcrt::cli
