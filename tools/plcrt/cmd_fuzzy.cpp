#include "cli.hpp"

namespace plcrt::cli {

// The 'fuzzy' commands are added here by their family.
void add_fuzzy_commands(CLI::App& app, Env& env) {
  (void)app;
  (void)env;
}

}  // namespace plcrt::cli
