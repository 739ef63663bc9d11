// plcrt preflight: what this machine gives a real-time scan (plcrt/runtime/preflight.hpp), one
// line per check with its verdict and measured value, then what to do. Exit code 1 when a
// check fails (what `plcrt run --require-rt` would refuse), 0 otherwise.
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "plcrt/runtime/preflight.hpp"

namespace plcrt::cli {

void add_preflight_commands(CLI::App& app, Env& env) {
  auto* c = app.add_subcommand("preflight", "Check what this machine gives a real-time scan (kernel, clock, limits)");
  auto json = std::make_shared<bool>(false);
  auto prio = std::make_shared<int>(80);
  c->add_flag("--json", *json, "print the checks as a JSON object");
  c->add_option("--priority", *prio, "SCHED_FIFO priority to try, 1..99 (default 80)")->check(CLI::Range(1, 99));
  c->callback([&env, json, prio] {
    PreflightOptions opt;
    opt.priority = *prio;
    opt.lock_memory = true;
    const PreflightReport r = run_preflight(opt);
    if (*json) {
      nlohmann::json checks = nlohmann::json::array();
      for (const auto& k : r.checks)
        checks.push_back({{"name", k.name}, {"status", to_string(k.status)}, {"value", k.value}, {"advice", k.advice}});
      const nlohmann::json doc{{"priority", *prio}, {"required_ok", r.required_ok()}, {"checks", checks}};
      env.out << doc.dump(2) << "\n";
    } else {
      int n[3] = {0, 0, 0};
      for (const auto& k : r.checks) {
        ++n[static_cast<int>(k.status)];
        env.out << fmt::format("{:<5} {:<18} {}\n      {}\n", to_string(k.status), k.name, k.value, k.advice);
      }
      env.out << fmt::format("preflight: {} ok, {} warn, {} fail{}\n", n[0], n[1], n[2],
                             r.required_ok() ? "" : " (plcrt run --require-rt would refuse to start)");
    }
    env.exit_code = r.required_ok() ? 0 : 1;
  });
}

}  // namespace plcrt::cli
