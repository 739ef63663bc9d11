#include "cli.hpp"

namespace plcrt::cli {

void add_core_commands(CLI::App& app, Env& env) {
  (void)app;
  (void)env;
}

}  // namespace plcrt::cli
