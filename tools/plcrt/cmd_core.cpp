// The core commands: check, blocks, modules, schema, graph, inspect, sim, test (run: cmd_run.cpp).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common.hpp"
#include "output.hpp"
#include "plcrt/diagrams/testcase.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/probe.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/stats.hpp"
#include "plcrt/runtime/sim.hpp"

namespace plcrt::cli {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

std::string fmt(double v) { return fmt_num(v); }

ojson json_number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

std::string tools_dir() {
  if (const char* e = std::getenv("PLCRT_TOOLS_DIR")) return e;
  return std::string(PLCRT_SOURCE_DIR_FOR_DOCS) + "/tools";
}

struct SimOpts {
  std::string file;
  std::string duration;  // empty: the diagram's duration, else 1 s
  std::string trace, signals, metrics_json, plot;
  std::vector<std::string> sets;
  bool quiet = false;
  bool profile = false;
};

// `sim --profile`: every block's and module's cost per scan, most expensive first.
void print_profile(Env& env, const Diagram& d, const ScanStats& st) {
  struct Row {
    std::string name, type;
    ScanStats::Cost c;
  };
  std::vector<Row> rows;
  double total = 0;
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
    if (cb.module >= 0) continue;
    rows.push_back({cb.name, cb.type, st.block_cost(b)});
  }
  for (std::size_t m = 0; m < d.modules().size(); ++m)
    rows.push_back({d.modules()[m].name, "I/O " + d.modules()[m].type, st.module_cost(m)});
  // Cost per scan: a slow-task block runs on some scans only.
  const double scans = static_cast<double>(std::max<std::uint64_t>(st.scans(), 1));
  auto per_scan = [&](const Row& r) { return r.c.mean_ns * static_cast<double>(r.c.runs) / scans; };
  for (const auto& r : rows) total += per_scan(r);
  std::sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) { return per_scan(a) > per_scan(b); });
  env.out << "  profile (" << st.scans() << " scans; wall-clock time on this machine, including the profiler's own clock reads):\n"
          << "    ns/scan   share  mean ns   max ns  block\n";
  char buf[256];
  for (const auto& r : rows) {
    std::snprintf(buf, sizeof buf, "    %7.0f  %5.1f%%  %7.0f  %7lld  %s (%s)\n", per_scan(r), total > 0 ? 100.0 * per_scan(r) / total : 0.0,
                  r.c.mean_ns, static_cast<long long>(r.c.max_ns), r.name.c_str(), r.type.c_str());
    env.out << buf;
  }
  std::snprintf(buf, sizeof buf, "    %7.0f  total per scan (median scan %lld ns)\n", total, static_cast<long long>(st.scan_ns.percentile(0.5)));
  env.out << buf;
}

int do_sim(Env& env, const SimOpts& o) {
  DiagramDoc doc;
  auto d = load_and_compile(env, o.file, o.sets, doc);
  if (!d) return 2;
  IoHost host;
  {
    Diagnostics hd;
    if (!host.bring_up(*d, hd)) {
      print_diagnostics(env, hd);
      return env.exit_code = 2;
    }
  }
  Executor ex(*d, host);
  std::int64_t n = 0;
  std::string err;
  if (!o.duration.empty()) {
    if (!parse_run_length("--duration", o.duration, d->base_period(), n, err)) {
      env.err << "error: " << err << "\n";
      return env.exit_code = 2;
    }
  } else {
    n = scans_for(doc.duration.value_or(1.0), d->base_period());  // checked by the loader
  }
  std::vector<std::pair<std::string, int>> cols;
  const bool want_trace = !o.trace.empty() || !o.plot.empty();
  if (want_trace && !trace_columns(env, *d, doc, o.signals, cols)) return env.exit_code = 2;
  Diagnostics diag;
  std::vector<MetricProbe> probes(doc.metrics.size());
  for (std::size_t i = 0; i < doc.metrics.size(); ++i) probes[i].bind(*d, doc.metrics[i], diag);
  if (diag.has_errors()) {
    print_diagnostics(env, diag);
    return env.exit_code = 2;
  }
  std::string trace_path = o.trace;
  // --plot without --trace: the trace is a temporary file next to the plot, removed afterwards
  // (also when a signal ends the run).
  const bool temp_trace = trace_path.empty() && !o.plot.empty();
  if (temp_trace) trace_path = o.plot + ".trace" + std::to_string(getpid()) + ".csv";
  std::unique_ptr<TempFileGuard> temp_guard;
  if (temp_trace) temp_guard = std::make_unique<TempFileGuard>(trace_path);
  OutputFile trace_file;
  std::ostream& trace = trace_file.stream();
  if (want_trace) {
    if (!o.plot.empty()) make_parent(o.plot);
    if (!trace_file.open(trace_path, err)) {
      env.err << "error: trace: " << err << "\n";
      return env.exit_code = 2;
    }
    trace << "t";
    for (const auto& c : cols) trace << "," << c.first;
    trace << "\n";
  }
  auto arena = ex.arena();
  const bool progress = env.err_is_tty && !o.quiet && n >= 200000;
  std::int64_t next_progress = n / 50;
  auto t0 = std::chrono::steady_clock::now();
  std::string line;
  MonotonicClock prof_clock;
  ScanStats prof(d->blocks().size(), d->modules().size());
  if (o.profile) ex.set_profile_clock(&prof_clock);
  std::int64_t prof_last = prof_clock.now_ns();
  SimResult r = run_virtual(ex, n, {}, [&](double t) {
    if (o.profile) {
      prof.add_scan();
      prof.add_profile(ex.block_ns(), ex.module_ns());
      const std::int64_t now = prof_clock.now_ns();
      prof.scan_ns.record(now - prof_last);
      prof_last = now;
    }
    for (auto& p : probes) p.sample(t, arena);
    if (want_trace) {
      line = fmt(t);
      for (const auto& c : cols) {
        line += ',';
        line += fmt(arena[static_cast<std::size_t>(c.second)]);
      }
      line += '\n';
      trace << line;
    }
    if (progress && ex.tick() >= next_progress) {
      const int pct = static_cast<int>(100 * ex.tick() / n);
      env.err << "\r[" << std::string(static_cast<std::size_t>(pct / 4), '#') << std::string(static_cast<std::size_t>(25 - pct / 4), ' ')
              << "] " << pct << "% t=" << fmt(t) << " s" << std::flush;
      next_progress += n / 50;
    }
  });
  if (progress) env.err << "\r" << std::string(60, ' ') << "\r";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (want_trace && !trace_file.commit(err)) {
    env.err << "error: trace: " << err << "\n";
    return env.exit_code = 2;
  }
  ojson mj = ojson::object();
  for (auto& p : probes) mj[p.spec().name] = json_number(p.value());
  if (!o.metrics_json.empty() && !write_file(env, o.metrics_json, mj.dump(2) + "\n")) return 2;
  if (!o.quiet) {
    env.out << o.file << ": simulated " << fmt(static_cast<double>(r.scans) * d->base_period()) << " s (" << r.scans
            << " scans) in " << fmt(std::round(wall * 1000) / 1000) << " s wall";
    if (want_trace && !temp_trace) env.out << "; trace " << trace_path;
    env.out << "\n";
    for (auto& p : probes) env.out << "  " << p.spec().name << " = " << fmt(p.value()) << "\n";
  }
  if (o.profile) print_profile(env, *d, prof);
  if (!o.plot.empty()) {
    std::string cmd = "/usr/bin/python3 '" + tools_dir() + "/plot_trace.py' '" + trace_path + "' -o '" + o.plot + "'";
    if (!doc.spec.name.empty()) cmd += " --title '" + doc.spec.name + "'";
    int rc = std::system(cmd.c_str());
    if (rc != 0) {
      env.err << "error: plotting failed (needs /usr/bin/python3 with matplotlib, Debian python3-matplotlib); the trace is in "
              << trace_path << "\n";
      return env.exit_code = 2;
    }
    temp_guard.reset();  // removes the temporary trace
    if (!o.quiet) env.out << "  plot " << o.plot << "\n";
  }
  if (r.faulted) {
    env.err << o.file << ": " << r.fault << "\n";
    return env.exit_code = 1;
  }
  return 0;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace

void add_core_commands(CLI::App& app, Env& env) {
  // check
  {
    auto* c = app.add_subcommand("check", "Check diagrams (parse and compile) and test files (*.test.yaml: every case compiled, every signal resolved); report every problem (exit 0 valid, 2 otherwise)");
    auto files = std::make_shared<std::vector<std::string>>();
    c->add_option("files", *files, "diagram or test files")->required();
    c->callback([&env, files] {
      int worst = 0;
      for (const auto& f : *files) {
        if (f.size() > 10 && f.compare(f.size() - 10, 10, ".test.yaml") == 0) {
          // A test file: load it, then compile its diagram once per case with the case's
          // overrides and bind every stimulus and assertion, running a single scan (a dry run:
          // wrong signal names, metrics or overrides are reported without simulating).
          Diagnostics diag;
          TestFileSpec tf;
          bool ok = load_test_file(f, tf, diag);
          if (ok) {
            for (auto tc : tf.cases) {
              tc.dry_run = true;
              CaseResult r;
              ok = run_test_case(tf, tc, env.registry, &standard_io(), r, diag) && ok;
            }
          }
          print_diagnostics(env, diag);
          if (!ok) {
            worst = 2;
            continue;
          }
          env.out << f << ": ok (test file, " << tf.cases.size() << " cases of " << tf.diagram << ")\n";
          continue;
        }
        DiagramDoc doc;
        env.exit_code = 0;
        auto d = load_and_compile(env, f, {}, doc);
        if (!d) { worst = 2; continue; }
        // The metrics are bound as `sim` binds them, so what `sim` refuses `check` refuses.
        {
          Diagnostics md;
          for (const auto& m : doc.metrics) MetricProbe().bind(*d, m, md);
          if (md.has_errors()) {
            print_diagnostics(env, md);
            env.err << f << ": " << md.error_count() << " error" << (md.error_count() == 1 ? "" : "s") << "\n";
            worst = 2;
            continue;
          }
        }
        env.out << f << ": ok (" << d->blocks().size() - d->modules().size() << " blocks, " << d->modules().size()
                << " I/O modules, " << d->signals().size() << " signals, period " << fmt(d->base_period()) << " s)\n";
      }
      env.exit_code = worst;
    });
  }
  // blocks
  {
    auto* c = app.add_subcommand("blocks", "The block reference: every block type with ports, parameters and sources");
    auto type = std::make_shared<std::string>();
    auto md = std::make_shared<bool>(false);
    c->add_option("type", *type, "one block type, e.g. math.gain");
    c->add_flag("--markdown", *md, "Markdown (as in the README)");
    c->callback([&env, type, md] {
      if (!type->empty() && !env.registry.find(*type)) {
        std::string sug = closest_match(*type, env.registry.names());
        env.err << "error: unknown block type '" << *type << "'" << (sug.empty() ? "" : "; did you mean '" + sug + "'?") << "\n";
        env.exit_code = 2;
        return;
      }
      env.out << block_reference(env.registry, *type, *md);
    });
  }
  // modules
  {
    auto* c = app.add_subcommand("modules", "The I/O module reference: module types with channels and parameters");
    auto type = std::make_shared<std::string>();
    auto md = std::make_shared<bool>(false);
    c->add_option("type", *type, "one module type");
    c->add_flag("--markdown", *md, "Markdown");
    c->callback([&env, type, md] {
      if (!type->empty() && !standard_io().find(*type)) {
        std::string sug = closest_match(*type, standard_io().names());
        env.err << "error: unknown I/O module type '" << *type << "'" << (sug.empty() ? "" : "; did you mean '" + sug + "'?") << "\n";
        env.exit_code = 2;
        return;
      }
      env.out << module_reference(standard_io(), *type, *md);
    });
  }
  // schema
  {
    auto* c = app.add_subcommand("schema", "JSON Schema (draft 2020-12) of the diagram format, for editors");
    auto out = std::make_shared<std::string>();
    c->add_option("-o,--output", *out, "write to a file instead of stdout");
    c->callback([&env, out] {
      std::string s = diagram_schema(env.registry, standard_io());
      if (out->empty()) env.out << s;
      else write_file(env, *out, s);
    });
  }
  // graph
  {
    auto* c = app.add_subcommand("graph", "Graphviz picture of a compiled diagram (DOT, or SVG through Graphviz's dot)");
    auto file = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    c->add_option("file", *file, "diagram file")->required();
    c->add_option("-o,--output", *out, "out.dot or out.svg (default: DOT on stdout)");
    c->callback([&env, file, out] {
      DiagramDoc doc;
      auto d = load_and_compile(env, *file, {}, doc);
      if (!d) return;
      std::string dot = diagram_dot(*d);
      if (out->empty()) {
        env.out << dot;
        return;
      }
      std::string ext = fs::path(*out).extension().string();
      if (ext == ".dot" || ext == ".gv") {
        write_file(env, *out, dot);
        return;
      }
      if (ext != ".svg" && ext != ".png" && ext != ".pdf") {
        env.err << "error: unknown output format '" << ext << "'; expected .dot, .svg, .png or .pdf\n";
        env.exit_code = 2;
        return;
      }
      if (std::system("command -v dot >/dev/null 2>&1") != 0) {
        env.err << "error: Graphviz 'dot' is not installed (Debian package graphviz); write a .dot file instead\n";
        env.exit_code = 2;
        return;
      }
      std::string tmp = *out + ".dot.tmp" + std::to_string(getpid());
      TempFileGuard guard(tmp);  // removed on every exit path, a signal included
      if (!write_file(env, tmp, dot)) return;
      std::string cmd = "dot -T" + ext.substr(1) + " '" + tmp + "' -o '" + *out + "'";
      int rc = std::system(cmd.c_str());
      if (rc != 0) {
        env.err << "error: Graphviz failed to render " << *out << "\n";
        env.exit_code = 2;
      }
    });
  }
  // inspect
  {
    auto* c = app.add_subcommand("inspect", "Execution order, resolved parameters, and what was derived at compile time");
    auto file = std::make_shared<std::string>();
    auto block = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto sets = std::make_shared<std::vector<std::string>>();
    c->add_option("file", *file, "diagram file")->required();
    c->add_option("--block", *block, "only this block");
    c->add_flag("--json", *json, "JSON output");
    c->add_option("--set", *sets, "override block.param=value");
    c->callback([&env, file, block, json, sets] {
      DiagramDoc doc;
      auto d = load_and_compile(env, *file, *sets, doc);
      if (!d) return;
      if (!block->empty() && d->find_block(*block) < 0) {
        std::vector<std::string> names;
        for (const auto& b : d->blocks()) names.push_back(b.name);
        std::string sug = closest_match(*block, names);
        env.err << "error: no block '" << *block << "'" << (sug.empty() ? "" : "; did you mean '" + sug + "'?") << "\n";
        env.exit_code = 2;
        return;
      }
      ojson j;
      j["diagram"] = d->name();
      j["period"] = d->base_period();
      ojson tasks = ojson::array();
      for (const auto& t : d->tasks()) tasks.push_back({{"name", t.name}, {"period", t.period}, {"divisor", t.divisor}});
      j["tasks"] = tasks;
      ojson order = ojson::array();
      int pos = 0;
      for (int b : d->order()) {
        const auto& cb = d->blocks()[static_cast<std::size_t>(b)];
        ++pos;
        if (!block->empty() && cb.name != *block) continue;
        ojson e;
        e["position"] = pos;
        e["name"] = cb.name;
        e["type"] = cb.type;
        e["task"] = d->tasks()[static_cast<std::size_t>(cb.task)].name;
        e["source"] = cb.mark.str();
        ojson params = ojson::object();
        for (const auto& [k, v] : cb.params.values()) params[k] = v.str();
        e["params"] = params;
        ojson derived = ojson::object();
        auto dv = cb.module >= 0 ? d->modules()[static_cast<std::size_t>(cb.module)].derived : cb.block->derived();
        for (const auto& [k, v] : dv) derived[k] = v;
        e["derived"] = derived;
        ojson ins = ojson::object();
        for (std::size_t i = 0; i < cb.input_signal.size(); ++i)
          ins[cb.block->inputs()[i].name] = d->signals()[static_cast<std::size_t>(cb.input_signal[i])].name;
        e["inputs"] = ins;
        ojson outs = ojson::object();
        for (const auto& o : cb.block->outputs()) outs[o.name] = o.size;
        e["outputs"] = outs;
        e["state"] = {{"reals", cb.block->state_reals()}, {"words", cb.block->state_words()}};
        order.push_back(e);
      }
      j["blocks"] = order;
      j["arena"] = {{"signals", d->arena_size()}, {"state_reals", d->state_reals()}, {"state_words", d->state_words()},
                    {"work", d->work_reals()}};
      if (*json) {
        env.out << j.dump(2) << "\n";
        return;
      }
      env.out << "diagram " << d->name() << ": period " << fmt(d->base_period()) << " s, " << d->blocks().size()
              << " blocks, arena " << d->arena_size() << " signals + " << d->state_reals() << " state\n";
      for (const auto& e : j["blocks"]) {
        env.out << "#" << e["position"].get<int>() << " " << e["name"].get<std::string>() << " (" << e["type"].get<std::string>()
                << ", task " << e["task"].get<std::string>() << ", " << e["source"].get<std::string>() << ")\n";
        for (const auto& [k, v] : e["inputs"].items()) env.out << "    in  " << k << " <- " << v.get<std::string>() << "\n";
        for (const auto& [k, v] : e["params"].items()) env.out << "    " << k << " = " << v.get<std::string>() << "\n";
        for (const auto& [k, v] : e["derived"].items()) env.out << "    derived " << k << " = " << v.get<std::string>() << "\n";
      }
    });
  }
  // sim
  {
    auto* c = app.add_subcommand("sim", "Run a diagram on the virtual clock (as fast as possible, bit-identical reruns)");
    auto o = std::make_shared<SimOpts>();
    c->add_option("file", o->file, "diagram file")->required();
    c->add_option("--duration", o->duration, "simulated time, e.g. 2 or '500 ms' (default: the diagram's duration, else 1 s)");
    c->add_option("--trace", o->trace, "write a CSV trace: t,<block>.<port>... one row per base scan");
    c->add_option("--signals", o->signals, "comma-separated signals for the trace (default: all)");
    c->add_option("--set", o->sets, "override a parameter: block.param=value (repeatable)");
    c->add_option("--metrics-json", o->metrics_json, "write the diagram's metrics as a JSON object name -> number");
    c->add_option("--plot", o->plot, "plot the traced signals to a PNG (matplotlib)");
    c->add_flag("-q,--quiet", o->quiet, "print nothing on success");
    c->add_flag("--profile", o->profile, "print each block's and module's cost per scan, most expensive first");
    c->callback([&env, o] { do_sim(env, *o); });
  }
  // test
  {
    auto* c = app.add_subcommand("test", "Run diagram test cases written as YAML data");
    auto files = std::make_shared<std::vector<std::string>>();
    auto junit = std::make_shared<std::string>();
    c->add_option("files", *files, "test files")->required();
    c->add_option("--junit", *junit, "write a JUnit XML report");
    c->callback([&env, files, junit] {
      int passed = 0, failed = 0;
      bool bad_input = false;
      std::ostringstream xml;
      for (const auto& f : *files) {
        Diagnostics diag;
        TestFileSpec tf;
        if (!load_test_file(f, tf, diag)) {
          print_diagnostics(env, diag);
          bad_input = true;
          continue;
        }
        int fp = 0, ff = 0;
        std::ostringstream cases;
        for (const auto& tc : tf.cases) {
          CaseResult r;
          Diagnostics cd;
          if (!run_test_case(tf, tc, env.registry, &standard_io(), r, cd)) {
            print_diagnostics(env, cd);
            env.out << "ERROR " << f << ": " << tc.name << " (bad input, see above)\n";
            bad_input = true;
            ++ff;
            cases << "  <testcase classname=\"" << xml_escape(f) << "\" name=\"" << xml_escape(tc.name)
                  << "\" time=\"0\"><error message=\"bad input\">" << xml_escape(cd.str()) << "</error></testcase>\n";
            continue;
          }
          if (r.passed) {
            ++fp;
            env.out << "PASS " << f << ": " << r.name << " (" << fmt(r.simulated) << " s simulated in " << fmt(std::round(r.wall * 1000) / 1000)
                    << " s)\n";
          } else {
            ++ff;
            env.out << "FAIL " << f << ": " << r.name << "\n";
            for (const auto& m : r.failures) env.out << "    " << m << "\n";
          }
          cases << "  <testcase classname=\"" << xml_escape(f) << "\" name=\"" << xml_escape(r.name) << "\" time=\"" << r.wall << "\">";
          if (!r.passed) {
            std::string msg;
            for (const auto& m : r.failures) msg += m + "\n";
            cases << "<failure message=\"" << xml_escape(r.failures.front()) << "\">" << xml_escape(msg) << "</failure>";
          }
          cases << "</testcase>\n";
        }
        passed += fp;
        failed += ff;
        xml << " <testsuite name=\"" << xml_escape(f) << "\" tests=\"" << fp + ff << "\" failures=\"" << ff << "\">\n"
            << cases.str() << " </testsuite>\n";
      }
      bool junit_ok = true;
      if (!junit->empty())
        junit_ok = write_file(env, *junit, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites tests=\"" + std::to_string(passed + failed) +
                                    "\" failures=\"" + std::to_string(failed) + "\">\n" + xml.str() + "</testsuites>\n");
      env.out << passed << " passed, " << failed << " failed\n";
      // A report that could not be written is a failure a CI must see, not a warning.
      env.exit_code = bad_input || !junit_ok ? 2 : failed > 0 ? 1 : 0;
    });
  }

}

}  // namespace plcrt::cli
