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
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "common.hpp"
#include "output.hpp"
#include "run_dds.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/io/can/eds.hpp"
#include "plcrt/diagrams/testcase.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/probe.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/stats.hpp"
#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/sim.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::cli {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

std::string fmt(double v) { return fmt_num(v); }

ojson json_number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

// A parameter value as JSON: numbers as numbers, vectors and matrices as arrays, the rest as
// the text the diagram would hold.
ojson param_json(const ParamValue& v) {
  switch (v.kind) {
    case ParamKind::Real: return json_number(v.real);
    case ParamKind::Int: return ojson(v.integer);
    case ParamKind::Bool: return ojson(v.boolean);
    case ParamKind::Vector: {
      ojson a = ojson::array();
      for (double x : v.vec()) a.push_back(json_number(x));
      return a;
    }
    case ParamKind::Matrix: {
      ojson a = ojson::array();
      for (int r = 0; r < v.mat().rows; ++r) {
        ojson row = ojson::array();
        for (int c = 0; c < v.mat().cols; ++c) row.push_back(json_number(v.mat()(r, c)));
        a.push_back(row);
      }
      return a;
    }
    default: return ojson(v.str());
  }
}

// A derived value (text from the block) as a number when the whole text is one.
ojson derived_json(const std::string& t) {
  double x = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
  if (!t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(x)) return ojson(x);
  return ojson(t);
}

// The declared spec of a block's or module's parameter (unit, tunable), if any.
const ParamSpec* param_spec(const Env& env, const CompiledBlock& cb, const std::string& name) {
  const std::vector<ParamSpec>* specs = nullptr;
  if (cb.module >= 0) {
    if (const auto* t = standard_io().find(cb.type)) specs = &t->params;
  } else if (const auto* t = env.registry.find(cb.type)) {
    specs = &t->params;
  }
  if (specs)
    for (const auto& s : *specs)
      if (s.name == name) return &s;
  return nullptr;
}

// Units shown to people: empty and "1" mean none.
std::string unit_suffix(const std::string& u) { return u.empty() || u == "1" || u == kSignalUnit ? std::string() : " " + u; }

// "5 blocks, 1 I/O module": the counts `check` and `inspect` print (blocks without modules).
std::string summary_counts(const Diagram& d) {
  const std::size_t nb = d.blocks().size() - d.modules().size(), nm = d.modules().size();
  return std::to_string(nb) + " block" + (nb == 1 ? "" : "s") + ", " + std::to_string(nm) + " I/O module" + (nm == 1 ? "" : "s");
}

// The sidecar of a trace: "<trace>.meta.json".
std::string trace_meta_path(const std::string& trace) { return trace + ".meta.json"; }

// {"units": {column: unit}, "panels": [{"name", "columns", "unit", "scale"}]}: what a plot needs
// beyond the numbers. Units are the SI units the ports declare ("" when a port declares none).
ojson trace_meta(const Diagram& d, const std::vector<std::pair<std::string, int>>& cols, const std::vector<BoundPlot>& plots) {
  ojson units = ojson::object();
  units["t"] = "s";
  for (const auto& c : cols) {
    std::string base = c.first.substr(0, c.first.find('['));
    int sig = -1, elem = -1;
    std::string err;
    units[c.first] = d.resolve_signal(base, sig, elem, err) ? d.signals()[static_cast<std::size_t>(sig)].unit : std::string();
  }
  ojson panels = ojson::array();
  for (const auto& p : plots) panels.push_back({{"name", p.name}, {"columns", p.columns}, {"unit", p.unit}, {"scale", p.scale}});
  return {{"format", "plcrt trace meta 1"}, {"units", units}, {"panels", panels}};
}


struct SimOpts {
  std::string file;
  std::string duration;  // empty: the diagram's duration, else 1 s
  std::string trace, signals, metrics_json, plot;
  std::vector<std::string> sets;
  bool quiet = false;
  bool profile = false;
  std::vector<std::string> changes;  // --change-at T:FILE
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
  std::vector<BoundPlot> plots;
  if (!bind_plots(doc, *d, plots, diag)) {
    print_diagnostics(env, diag);
    return env.exit_code = 2;
  }
  if (!o.plot.empty()) {
    // A plot draws the panels of the `plots:` section: their signals join the trace when
    // --signals left them out.
    for (const auto& p : plots)
      for (const auto& c : p.columns) {
        bool have = false;
        for (const auto& x : cols) have = have || x.first == c;
        if (have) continue;
        int sig = -1, elem = -1;
        std::string why;
        if (!d->resolve_signal(c, sig, elem, why)) continue;
        const auto& si = d->signals()[static_cast<std::size_t>(sig)];
        cols.emplace_back(c, si.offset + std::max(elem, 0));
      }
  }
  std::vector<MetricProbe> probes(doc.metrics.size());
  for (std::size_t i = 0; i < doc.metrics.size(); ++i) probes[i].bind(*d, doc.metrics[i], diag);
  if (diag.has_errors()) {
    print_diagnostics(env, diag);
    return env.exit_code = 2;
  }
  // --change-at T:FILE, in time order: each is an online change at scan T / period.
  struct Change {
    std::int64_t at = 0;
    std::string file;
  };
  std::vector<Change> changes;
  for (const auto& c : o.changes) {
    const auto colon = c.find(':');
    Change ch;
    if (colon == std::string::npos || colon == 0 || colon + 1 == c.size()) {
      env.err << "error: --change-at '" << c << "': expected TIME:FILE, like '2 s:new.yaml'\n";
      return env.exit_code = 2;
    }
    if (!parse_run_length("--change-at", c.substr(0, colon), d->base_period(), ch.at, err)) {
      env.err << "error: " << err << "\n";
      return env.exit_code = 2;
    }
    ch.file = c.substr(colon + 1);
    if (ch.at >= n) {
      env.err << "error: --change-at '" << c << "' is at or after the end of the run (" << fmt(static_cast<double>(n) * d->base_period())
              << " s)\n";
      return env.exit_code = 2;
    }
    changes.push_back(ch);
  }
  std::stable_sort(changes.begin(), changes.end(), [](const Change& a, const Change& b) { return a.at < b.at; });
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
  Executor* cur = &ex;
  const Diagram* cur_d = d.get();
  // What an online change leaves behind stays alive to the end of the run (the trace and the
  // probes were bound to it until the change).
  std::vector<std::unique_ptr<Diagram>> diagrams;
  std::vector<std::unique_ptr<Executor>> executors;
  const bool progress = env.err_is_tty && !o.quiet && n >= 200000;
  std::int64_t next_progress = n / 50;
  auto t0 = std::chrono::steady_clock::now();
  std::string line;
  MonotonicClock prof_clock;
  ScanStats prof(d->blocks().size(), d->modules().size());
  if (o.profile) ex.set_profile_clock(&prof_clock);
  std::int64_t prof_last = prof_clock.now_ns();
  auto observe = [&](double t) {
    const Executor& running = *cur;
    const auto arena = running.arena();
    if (o.profile) {
      prof.add_scan();
      prof.add_profile(running.block_ns(), running.module_ns());
      const std::int64_t now = prof_clock.now_ns();
      prof.scan_ns.record(now - prof_last);
      prof_last = now;
    }
    for (auto& p : probes) p.sample(t, arena);
    if (want_trace) {
      line = fmt(t);
      for (const auto& c : cols) {
        line += ',';
        line += c.second >= 0 ? fmt(arena[static_cast<std::size_t>(c.second)]) : std::string("nan");
      }
      line += '\n';
      trace << line;
    }
    if (progress && running.tick() >= next_progress) {
      const int pct = static_cast<int>(100 * running.tick() / n);
      env.err << "\r[" << std::string(static_cast<std::size_t>(pct / 4), '#') << std::string(static_cast<std::size_t>(25 - pct / 4), ' ')
              << "] " << pct << "% t=" << fmt(t) << " s" << std::flush;
      next_progress += n / 50;
    }
  };
  SimResult r;
  for (const auto& ch : changes) {
    SimResult seg = run_virtual(*cur, ch.at - cur->tick(), {}, observe);
    // With threaded tasks the swap waits for the boundary where each job is due to be
    // published, as in `plcrt run` (executor.hpp); their results are published there.
    while (!seg.faulted && !cur->at_hand_over_point()) {
      SimResult one = run_virtual(*cur, 1, {}, observe);
      seg.scans += one.scans;
      seg.t_end = one.t_end;
      seg.faulted = one.faulted;
      seg.fault = one.fault;
    }
    if (!seg.faulted) {
      cur->hand_over();
      if (cur->fault().active) {
        seg.faulted = true;
        seg.fault = cur->fault_message();
      }
    }
    r.scans += seg.scans;
    r.t_end = seg.t_end;
    if (seg.faulted) {
      r.faulted = true;
      r.fault = seg.fault;
      break;
    }
    // The online change: the new diagram compiled, its added modules brought up, the state
    // carried at the scan boundary, exactly as `plcrt run` does it on SIGHUP.
    DiagramDoc ndoc;
    auto nd = load_and_compile(env, ch.file, {}, ndoc);
    if (!nd) return 2;
    PreparedChange pc;
    Diagnostics cd;
    if (!prepare_change(*cur_d, *nd, host, pc, cd)) {
      print_diagnostics(env, cd);
      return env.exit_code = 2;
    }
    pc.ex->adopt(*cur, pc.diff);
    if (!o.quiet)
      env.out << "t = " << fmt(static_cast<double>(cur->tick()) * d->base_period()) << " s: online change to " << ch.file << ": "
              << summarize(pc.diff) << "\n";
    for (const auto& why : pc.diff.reasons) env.out << "  re-initialised " << why << "\n";
    // The trace keeps its columns (a signal the new diagram lacks reads nan) and the metrics
    // their accumulated values, bound to the new diagram's signals of the same names.
    for (auto& c : cols) {
      int sig = -1, elem = -1;
      std::string why;
      c.second = -1;
      if (nd->resolve_signal(c.first, sig, elem, why)) {
        const auto& si = nd->signals()[static_cast<std::size_t>(sig)];
        if (elem >= 0 || si.size == 1) c.second = si.offset + std::max(elem, 0);
      }
    }
    Diagnostics md;
    for (std::size_t i = 0; i < probes.size(); ++i) probes[i].bind(*nd, doc.metrics[i], md);
    if (md.has_errors()) {
      env.err << "error: --change-at " << ch.file << ": the metrics of " << o.file << " need signals the new diagram lacks\n";
      print_diagnostics(env, md);
      return env.exit_code = 2;
    }
    if (o.profile) {
      auto fresh = std::make_unique<ScanStats::Profile>(nd->blocks().size(), nd->modules().size());
      prof.swap_profile(fresh);
      pc.ex->set_profile_clock(&prof_clock);
    }
    cur = pc.ex.get();
    cur_d = nd.get();
    executors.push_back(std::move(pc.ex));
    diagrams.push_back(std::move(nd));
  }
  if (!r.faulted) {
    SimResult seg = run_virtual(*cur, n - cur->tick(), {}, observe);
    r.scans += seg.scans;
    r.t_end = seg.t_end;
    r.faulted = seg.faulted;
    r.fault = seg.fault;
  }
  if (progress) env.err << "\r" << std::string(60, ' ') << "\r";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (want_trace && !trace_file.commit(err)) {
    env.err << "error: trace: " << err << "\n";
    return env.exit_code = 2;
  }
  if (want_trace) {
    std::error_code ec;
    // The units of the columns and the plot panels go into a sidecar next to the trace: the
    // CSV itself stays plain (one header row, numbers), as every reader of it expects.
    // Only next to a regular file (not next to /dev/null or a FIFO), and a sidecar that cannot
    // be written costs the plot its units, not the run: a warning.
    if (fs::is_regular_file(trace_path, ec)) {
      const std::string meta = trace_meta_path(trace_path), meta_tmp = meta + ".tmp" + std::to_string(getpid());
      bool ok = false;
      {
        std::ofstream m(meta_tmp, std::ios::binary);
        ok = static_cast<bool>(m << trace_meta(*d, cols, plots).dump(2) << "\n");
      }
      if (ok) fs::rename(meta_tmp, meta, ec);
      if (!ok || ec) {
        fs::remove(meta_tmp, ec);
        env.err << "warning: cannot write the trace's units to '" << meta << "'; a plot of it will have no units\n";
      }
    }
  }
  ojson mj = ojson::object();
  for (auto& p : probes) mj[p.spec().name] = json_number(p.value());
  if (!o.metrics_json.empty() && !write_file(env, o.metrics_json, mj.dump(2) + "\n")) return 2;
  if (!o.quiet) {
    env.out << o.file << ": simulated " << fmt(static_cast<double>(r.scans) * d->base_period()) << " s (" << r.scans
            << " scans) in " << fmt(std::round(wall * 1000) / 1000) << " s wall";
    if (want_trace && !temp_trace) env.out << "; trace " << trace_path;
    env.out << "\n";
    // A metric without a value (a settling time never reached, an empty window) prints as the
    // JSON writes it, null, not as the inf or nan it is held in.
    for (auto& p : probes) env.out << "  " << p.spec().name << " = " << (std::isfinite(p.value()) ? fmt(p.value()) : "null") << "\n";
    print_module_counters(env, cur->modules());
  }
  if (o.profile) print_profile(env, *cur_d, prof);
  if (!o.plot.empty()) {
    // Figures beyond the first are written next to it (out-2.png, ...): remove those of an
    // earlier run first, so that what is there afterwards is this run's.
    const fs::path plot_path(o.plot);
    auto page = [&](int k) {
      return (plot_path.parent_path() / (plot_path.stem().string() + "-" + std::to_string(k) + plot_path.extension().string())).string();
    };
    {
      // Every "<stem>-<n><ext>" beside the plot, n >= 2 (not only a contiguous run of them).
      std::error_code ec;
      const fs::path dir = plot_path.parent_path().empty() ? fs::path(".") : plot_path.parent_path();
      const std::string stem = plot_path.stem().string() + "-", ext = plot_path.extension().string();
      std::vector<fs::path> stale;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string fname = e.path().filename().string();
        if (fname.size() <= stem.size() + ext.size() || fname.compare(0, stem.size(), stem) != 0 ||
            fname.compare(fname.size() - ext.size(), ext.size(), ext) != 0)
          continue;
        const std::string num = fname.substr(stem.size(), fname.size() - stem.size() - ext.size());
        if (num.find_first_not_of("0123456789") == std::string::npos && num != "0" && num != "1") stale.push_back(e.path());
      }
      for (const auto& f : stale) fs::remove(f, ec);
    }
    std::string cmd = "/usr/bin/python3 '" + tools_dir() + "/plot_trace.py' '" + trace_path + "' -o '" + o.plot + "' --quiet";
    if (!doc.spec.name.empty()) cmd += " --title '" + doc.spec.name + "'";
    int rc = std::system(cmd.c_str());
    if (rc != 0) {
      env.err << "error: plotting failed (needs /usr/bin/python3 with matplotlib, Debian python3-matplotlib); the trace is in "
              << trace_path << "\n";
      return env.exit_code = 2;
    }
    temp_guard.reset();  // removes the temporary trace
    if (temp_trace) {
      std::error_code ec;
      fs::remove(trace_meta_path(trace_path), ec);
    }
    if (!o.quiet) {
      env.out << "  plot " << o.plot;
      int pages = 1;
      for (int k = 2; fs::exists(page(k)); ++k) ++pages;
      if (pages > 1) env.out << " and " << pages - 1 << " more figure" << (pages > 2 ? "s" : "") << " (" << page(2) << (pages > 2 ? " ... " + page(pages) : "") << ")";
      env.out << "\n";
    }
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

namespace {
// The last file's diagram is not torn down: the command ends after it, and freeing a diagram of
// 100,000 blocks one small object at a time took a tenth of `plcrt check`'s time (as a
// compiler leaves its syntax tree to the process's exit). Held from a static pointer, so leak
// checkers see it as reachable; only a real process does this (env.process_exits: the
// in-process test harness frees as before).
void keep_until_exit(std::unique_ptr<Diagram> d, DiagramDoc doc) {
  struct Kept {
    std::unique_ptr<Diagram> d;
    DiagramDoc doc;
  };
  static auto* kept = new std::vector<Kept>();
  kept->push_back({std::move(d), std::move(doc)});
}

void print_check_notes(Env& env, const Diagram& d) {
  for (const auto& m : d.modules())
    for (const auto& n : m.check_notes) env.out << "  module '" << m.name << "': " << n << "\n";
}
}  // namespace

void add_core_commands(CLI::App& app, Env& env) {
  // check
  {
    auto* c = app.add_subcommand("check", "Check diagrams (parse and compile), station files (*.station.yaml), CANopen device descriptions (*.eds, *.dcf), fuzzy rule bases (*.fis, *.fll) and test files (*.test.yaml: every case compiled, every signal resolved); report every problem (exit 0 valid, 2 otherwise)");
    auto files = std::make_shared<std::vector<std::string>>();
    c->add_option("files", *files, "diagram or test files")->required();
    c->callback([&env, files] {
      int worst = 0;
      for (const auto& f : *files) {
        const auto ext = std::filesystem::path(f).extension().string();
        // Prints the diagnostics; true (and the count) when the file was refused.
        auto refused = [&](bool ok, const Diagnostics& dg) {
          print_diagnostics(env, dg);
          if (ok && !dg.has_errors()) return false;
          env.err << f << ": " << dg.error_count() << " error" << (dg.error_count() == 1 ? "" : "s") << "\n";
          worst = 2;
          return true;
        };
        if (ext == ".eds" || ext == ".EDS" || ext == ".dcf" || ext == ".DCF") {
          // A CANopen device description (CiA 306).
          Diagnostics ed;
          can::Eds eds;
          const bool ok = can::load_eds(f, eds, ed);
          if (refused(ok, ed)) continue;
          env.out << f << ": ok (" << (eds.dcf ? "DCF" : "EDS") << ", '" << eds.device.product_name << "', " << eds.objects.size() << " variables, "
                  << eds.device.nr_rx_pdo << " RPDOs, " << eds.device.nr_tx_pdo << " TPDOs)\n";
          continue;
        }
        if (ext == ".fis" || ext == ".fll") {
          // A rule base (MATLAB .fis, fuzzylite .fll) as fuzzy.mamdani / fuzzy.sugeno read it;
          // not YAML, so it must not reach the diagram loader.
          Diagnostics fd;
          fuzzy::FisSpec spec;
          const bool ok = fuzzy::read_rule_base_file(f, spec, fd);
          if (refused(ok, fd)) continue;
          env.out << f << ": ok (" << (spec.type == fuzzy::FisType::Mamdani ? "Mamdani" : "Sugeno") << " rule base '" << spec.name << "', "
                  << spec.inputs.size() << " input" << (spec.inputs.size() == 1 ? "" : "s") << ", " << spec.outputs.size() << " output"
                  << (spec.outputs.size() == 1 ? "" : "s") << ", " << spec.rules.size() << " rule" << (spec.rules.size() == 1 ? "" : "s") << ")\n";
          continue;
        }
        if (is_station_file(f)) {
          // A station file: its diagram with the station's bindings and overrides, compiled
          // (modules built to learn their channels, no device opened).
          Diagnostics sd;
          StationSpec st;
          DiagramDoc doc;
          std::unique_ptr<Diagram> d;
          if (load_station(f, st, sd) && load_diagram(st.diagram, env.registry, doc, sd) && apply_station_io(st, doc.spec, sd) &&
              apply_overrides(doc.spec, st.sets, sd))
            d = build_diagram(doc, env.registry, &standard_io(), sd);
          if (d && !check_station_dds(st, *d, sd)) d.reset();
          if (refused(d != nullptr, sd)) continue;
          env.out << f << ": ok (station '" << st.name << "', " << st.diagram << ": " << summary_counts(*d) << ")\n";
          print_check_notes(env, *d);
          continue;
        }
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
              ok = run_test_case(tf, tc, env.registry, &standard_io(), r, diag, /*dry_run=*/true) && ok;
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
        // Read once: a file that defines one subsystem is checked as one, not as a diagram
        // missing its period and full of unknown keys; any other goes on to be compiled from
        // the same tree (a file that cannot be read is read again there, to report why).
        Node root;
        Diagnostics rd;
        const bool read = read_yaml_file(f, root, rd);
        {
          if (read && is_subsystem_file(root)) {
            SubsystemCheck sc;
            Diagnostics sd;
            const bool ok = check_subsystem_file(root, f, env.registry, &standard_io(), sc, sd);
            print_diagnostics(env, sd);
            if (!ok) {
              env.err << f << ": " << sd.error_count() << " error" << (sd.error_count() == 1 ? "" : "s") << "\n";
              worst = 2;
              continue;
            }
            env.out << f << ": ok (subsystem '" << sc.name << "', " << sc.blocks << " block" << (sc.blocks == 1 ? "" : "s");
            if (!sc.unchecked_params.empty())
              env.out << "; " << quoted_list(sc.unchecked_params, " and ")
                      << (sc.unchecked_params.size() == 1 ? " has no default: the blocks using it are"
                                                           : " have no default: the blocks using them are")
                      << " checked where the subsystem is instantiated";
            env.out << ")\n";
            continue;
          }
        }
        DiagramDoc doc;
        env.exit_code = 0;
        auto d = load_and_compile(env, f, {}, doc, read ? &root : nullptr);
        if (!d) { worst = 2; continue; }
        // What `sim` binds later is checked now too: metrics (as sim binds them), plot panels,
        // and metric windows that end on a setpoint step.
        Diagnostics extra;
        std::vector<MetricProbe> probes(doc.metrics.size());
        for (std::size_t i = 0; i < doc.metrics.size(); ++i) probes[i].bind(*d, doc.metrics[i], extra);
        std::vector<BoundPlot> plots;
        bind_plots(doc, *d, plots, extra);
        lint_windows(doc.metrics, *d, {}, extra);
        print_diagnostics(env, extra);
        if (extra.has_errors()) {
          env.err << f << ": " << extra.error_count() << " error" << (extra.error_count() == 1 ? "" : "s") << "\n";
          worst = 2;
          continue;
        }
        env.out << f << ": ok (" << summary_counts(*d) << ", " << d->signals().size() << " signals, period "
                << fmt(d->base_period()) << " s)\n";
        print_check_notes(env, *d);
        if (env.process_exits && &f == &files->back()) keep_until_exit(std::move(d), std::move(doc));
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
    auto show = std::make_shared<std::string>();
    auto sets = std::make_shared<std::vector<std::string>>();
    c->add_option("-o,--output", *out, "out.dot or out.svg (default: DOT on stdout)");
    c->add_option("--params", *show, "comma-separated parameters whose values are drawn in the blocks: kp (every block with one) or ax1/pid.kp");
    c->add_option("--set", *sets, "override a parameter: block.param=value (repeatable)");
    c->callback([&env, file, out, show, sets] {
      DiagramDoc doc;
      auto d = load_and_compile(env, *file, *sets, doc);
      if (!d) return;
      std::vector<std::string> wanted;
      {
        std::stringstream ss(*show);
        std::string item;
        while (std::getline(ss, item, ',')) if (!item.empty()) wanted.push_back(item);
      }
      // Every requested parameter must exist somewhere: a typo is an error, not an empty picture.
      std::vector<std::string> all;
      for (const auto& cb : d->blocks())
        for (const auto& [k, v] : cb.params.values()) { all.push_back(k); all.push_back(cb.name + "." + k.str()); }
      for (const auto& w : wanted) {
        bool found = false;
        for (const auto& cb : d->blocks())
          for (const auto& [k, v] : cb.params.values()) found = found || shows_param({w}, cb.name, k);
        if (!found) {
          std::string sug = closest_match(w, all);
          env.err << "error: --params: no block has a parameter '" << w << "'" << (sug.empty() ? "" : "; did you mean '" + sug + "'?") << "\n";
          env.exit_code = 2;
        }
      }
      if (env.exit_code != 0) return;
      std::string dot = diagram_dot(*d, wanted);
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
      for (const auto& t : d->tasks()) {
        ojson e{{"name", t.name}, {"period", t.period}, {"divisor", t.divisor}, {"threaded", t.threaded}};
        if (t.threaded) {
          e["priority"] = t.priority;
          e["cpu"] = t.cpu;
        }
        tasks.push_back(e);
      }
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
        for (const auto& [k, v] : cb.params.values()) {
          const ParamSpec* ps = param_spec(env, cb, k);
          ojson pj = {{"value", param_json(v)}};
          // The unit the value is held in (SI, the parameter's declared unit).
          if (ps && (v.kind == ParamKind::Real || v.kind == ParamKind::Vector || v.kind == ParamKind::Matrix)) {
            pj["unit"] = ps->unit;
            // In the unit of the signal: that of the block's one output (SI), if it has one.
            if (ps->unit == kSignalUnit)
              pj["unit"] = cb.output_signal.size() == 1 ? d->signals()[static_cast<std::size_t>(cb.output_signal[0])].unit : std::string();
          }
          pj["tunable"] = ps ? ps->tunable : false;
          params[k] = pj;
        }
        e["params"] = params;
        ojson derived = ojson::object();
        auto dv = cb.module >= 0 ? d->modules()[static_cast<std::size_t>(cb.module)].derived : cb.block->derived();
        for (const auto& [k, v] : dv) derived[k] = derived_json(v);
        e["derived"] = derived;
        ojson ins = ojson::object();
        for (std::size_t i = 0; i < cb.input_signal.size(); ++i) {
          const auto& port = cb.block->inputs()[i];
          ins[port.name] = {{"from", d->signals()[static_cast<std::size_t>(cb.input_signal[i])].name}, {"size", port.size},
                            {"unit", port.unit}};
        }
        e["inputs"] = ins;
        ojson outs = ojson::object();
        // The signal's unit: the port's, or the one a signal-agnostic block's values gave it.
        for (std::size_t i = 0; i < cb.block->outputs().size(); ++i)
          outs[cb.block->outputs()[i].name] = {{"size", cb.block->outputs()[i].size},
                                               {"unit", d->signals()[static_cast<std::size_t>(cb.output_signal[i])].unit}};
        e["outputs"] = outs;
        ojson elems = ojson::array();
        for (const auto& el : cb.block->state_elements())
          elems.push_back({{"name", el.name}, {"size", el.size}, {"kind", el.word ? "words" : "reals"}});
        bool retained = false;
        for (int r : d->retained()) retained = retained || d->blocks()[static_cast<std::size_t>(r)].name == cb.name;
        e["state"] = {{"reals", cb.block->state_reals()}, {"words", cb.block->state_words()}, {"elements", elems}, {"retained", retained}};
        order.push_back(e);
      }
      j["blocks"] = order;
      j["arena"] = {{"signals", d->arena_size()}, {"state_reals", d->state_reals()}, {"state_words", d->state_words()},
                    {"work", d->work_reals()}};
      if (*json) {
        env.out << j.dump(2) << "\n";
        return;
      }
      // The same counts as `check` and the same 1-based execution positions as `graph`.
      env.out << "diagram " << d->name() << ": period " << fmt(d->base_period()) << " s, " << summary_counts(*d) << ", arena "
              << d->arena_size() << " signal values + " << d->state_reals() << " state\n";
      auto text = [](const ojson& v) {
        if (v.is_string()) return v.get<std::string>();
        if (v.is_number_float()) return fmt(v.get<double>());
        return v.dump();
      };
      for (const auto& e : j["blocks"]) {
        env.out << "#" << e["position"].get<int>() << " " << e["name"].get<std::string>() << " (" << e["type"].get<std::string>()
                << ", task " << e["task"].get<std::string>() << ", " << e["source"].get<std::string>() << ")\n";
        for (const auto& [k, v] : e["inputs"].items())
          env.out << "    in  " << k << " <- " << v["from"].get<std::string>()
                  << (unit_suffix(v["unit"].get<std::string>()).empty() ? "" : " [" + v["unit"].get<std::string>() + "]") << "\n";
        for (const auto& [k, v] : e["outputs"].items())
          if (!unit_suffix(v["unit"].get<std::string>()).empty()) env.out << "    out " << k << " [" << v["unit"].get<std::string>() << "]\n";
        for (const auto& [k, v] : e["params"].items()) {
          std::string val = v["value"].is_array() ? v["value"].dump() : text(v["value"]);
          if (v["value"].is_array()) {
            // dump() writes 0.2 as 0.2 but keeps full precision; shortest text reads better.
            std::string t;
            std::function<void(const ojson&)> put = [&](const ojson& x) {
              if (x.is_array()) {
                t += "[";
                for (std::size_t i = 0; i < x.size(); ++i) { if (i) t += ", "; put(x[i]); }
                t += "]";
              } else {
                t += text(x);
              }
            };
            put(v["value"]);
            val = t;
          }
          env.out << "    " << k << " = " << val << (v.contains("unit") ? unit_suffix(v["unit"].get<std::string>()) : "")
                  << (v["tunable"].get<bool>() ? "  (tunable)" : "") << "\n";
        }
        for (const auto& [k, v] : e["derived"].items()) env.out << "    derived " << k << " = " << text(v) << "\n";
        if (!e["state"]["elements"].empty()) {
          // The names a retain file and an online change match the state by.
          env.out << "    state";
          for (const auto& el : e["state"]["elements"])
            env.out << " " << el["name"].get<std::string>() << "[" << el["size"].get<int>() << "]" << (el["kind"] == "words" ? "(words)" : "");
          env.out << (e["state"]["retained"].get<bool>() ? "  (retained)" : "") << "\n";
        }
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
    c->add_option("--change-at", o->changes,
                  "online change at TIME to FILE, e.g. '2 s:new.yaml' (repeatable): state carried as plcrt run does on SIGHUP");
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
