#include "cli.hpp"

namespace plcrt::cli {

// The 'kin' commands are added here by their family.
void add_kin_commands(CLI::App& app, Env& env) {
  (void)app;
  (void)env;
}

}  // namespace plcrt::cli
