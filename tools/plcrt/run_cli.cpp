#include <unistd.h>

#include <iostream>
#include <new>

#include "cli.hpp"
#include "plcrt/blocks/standard.hpp"

namespace plcrt::cli {

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Env env{Registry{}, out, err};
  env.err_is_tty = (&err == &std::cerr) && isatty(STDERR_FILENO);
  env.process_exits = &out == &std::cout;
  register_standard_blocks(env.registry);
  CLI::App app{"plcrt: a PLC-style scan-cycle runtime for block diagrams", "plcrt"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "plcrt 0.1.0");
  add_core_commands(app, env);
  add_run_command(app, env);
  add_fuzzy_commands(app, env);
  add_nn_commands(app, env);
  add_lqr_commands(app, env);
  add_kin_commands(app, env);
  add_preflight_commands(app, env);
  add_retain_commands(app, env);
  add_canopen_commands(app, env);
  add_dds_commands(app, env);
  add_sweep_command(app, env);
  std::vector<std::string> rev(args.rbegin(), args.rend());
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; usage errors exit 2.
    int code = app.exit(e, out, err);
    return code == 0 ? 0 : 2;
  } catch (const std::bad_alloc&) {
    // Sizes are bounded where they are read; this is the last line, in the user's words.
    err << "error: out of memory: the input needs more memory than this machine has\n";
    return 2;
  } catch (const std::exception& e) {
    // Nothing should get here (errors are diagnostics), but a crash is never the answer.
    err << "error: internal: " << e.what() << "\n";
    return 2;
  }
  return env.exit_code;
}

}  // namespace plcrt::cli
