// plcrt run: the runtime service. A diagram or a station file runs on the monotonic clock:
//   scan thread     SCHED_FIFO at the configured priority and CPU, memory locked, stack
//                   prefaulted; nothing on it but the scan loop (clock sleep, I/O, blocks);
//   watchdog thread a scan that does not complete within M periods drives every output module
//                   to its safe values and latches a fault;
//   service thread  this one: signals (sigtimedwait, every async signal blocked in all
//                   threads), the snapshot ring drained into the trace, fault events and
//                   overruns logged (rate-limited), statistics written every --stats-every,
//                   the summary and a last safe write at the end.
// Between the scan thread and this one only lock-free single-producer/single-consumer rings
// and single-writer atomics (runtime/observer.hpp, stats.hpp).
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "common.hpp"
#include "output.hpp"
#include "service_notify.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/observer.hpp"
#include "plcrt/runtime/preflight.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/units.hpp"
#include "plcrt/runtime/watchdog.hpp"

namespace plcrt::cli {
namespace {
using ojson = nlohmann::ordered_json;

struct RunOpts {
  std::string file;
  std::string duration;
  int priority = 0;
  int cpu = -1;
  bool lock = false;
  std::string policy = "log";
  int fault_after = 10;
  int watchdog = 0;  // periods; 0 = off
  std::vector<std::string> sets;
  std::string stats_json;
  std::string stats_every;
  std::string trace, signals;
  int decimate = 1;
  bool require_rt = false;
  bool no_profile = false;
  // Which options the command line gave (they override the station file).
  bool has_priority = false, has_cpu = false, has_lock = false, has_policy = false, has_fault_after = false,
       has_watchdog = false, has_require_rt = false;
};

// Log lines: journald reads a "<N>" syslog level prefix on stderr (sd-daemon(3)); a terminal
// gets plain "warning: ..." lines.
struct Log {
  std::ostream& err;
  bool journal = ServiceNotify::is_journal_stream(STDERR_FILENO);
  void line(int level, const char* tag, const std::string& msg) {
    if (journal) err << ServiceNotify::journal_prefix(level);
    err << tag << msg << "\n" << std::flush;
  }
  void error(const std::string& m) { line(3, "error: ", m); }
  void warning(const std::string& m) { line(4, "warning: ", m); }
  void info(const std::string& m) { line(6, "", m); }
};

// Crash path: the last host running, for a best-effort safe write from a fatal signal.
std::atomic<IoHost*> g_crash_host{nullptr};

extern "C" void on_fatal_signal(int sig) {
  // Async-signal-safe only: emergency_safe() sets flags / sends on the module's own handle; the
  // message goes out with write(2). Then the default action (core dump) with the handler reset.
  if (IoHost* h = g_crash_host.load()) h->emergency_safe_all();
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGABRT ? "SIGABRT" : sig == SIGFPE ? "SIGFPE"
                     : sig == SIGILL ? "SIGILL" : "a fatal signal";
  const char a[] = "plcrt run: fatal: ";
  const char b[] = "; I/O modules driven to their safe values (best effort); stopping\n";
  ssize_t r = write(STDERR_FILENO, a, sizeof a - 1);
  r = write(STDERR_FILENO, name, std::strlen(name));
  r = write(STDERR_FILENO, b, sizeof b - 1);
  (void)r;
  signal(sig, SIG_DFL);
  raise(sig);
}

void install_fatal_handlers() {
  static std::vector<char> altstack(1 << 16);  // handlers run on it, so a stack overflow is reported too
  stack_t ss{};
  ss.ss_sp = altstack.data();
  ss.ss_size = altstack.size();
  sigaltstack(&ss, nullptr);
  struct sigaction sa{};
  sa.sa_handler = on_fatal_signal;
  sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL, SIGTRAP, SIGSYS}) sigaction(s, &sa, nullptr);
}

// Every asynchronous catchable signal: blocked in all threads and taken by the service thread.
sigset_t async_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGQUIT, SIGHUP, SIGUSR1, SIGUSR2, SIGPIPE, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU,
                SIGXFSZ, SIGTSTP, SIGTTIN, SIGTTOU, SIGCHLD, SIGWINCH, SIGURG, SIGIO, SIGPWR})
    sigaddset(&set, s);
  for (int s = SIGRTMIN; s <= SIGRTMAX; ++s) sigaddset(&set, s);
  return set;
}

std::string signal_name(int s) {
  const char* d = sigdescr_np(s);
  const char* a = sigabbrev_np(s);
  if (a) return std::string("SIG") + a + (d ? std::string(" (") + d + ")" : "");
  return "signal " + std::to_string(s);
}

// Scan-thread hooks: snapshots for the trace, fault events for the log. No allocation.
class RunHooks final : public ScanHooks {
 public:
  explicit RunHooks(SnapshotRing* ring) : ring_(ring) {}
  void after_scan(Executor& ex, std::int64_t, ScanResult) override {
    if (ring_) ring_->push(ex);
    if (ex.fault().active && !latched_) {
      latched_ = true;
      faults.push(ex.fault());
    } else if (!ex.fault().active) {
      latched_ = false;
    }
  }
  boost::lockfree::spsc_queue<Fault, boost::lockfree::capacity<64>> faults;

 private:
  SnapshotRing* ring_;
  bool latched_ = false;
};

class CsvTrace final : public Observer {
 public:
  CsvTrace(std::ostream& o) : o_(o) {}
  void on_snapshot(const Snapshot& s) override {
    line_ = fmt_num(s.t);
    for (double v : s.values) {
      line_ += ',';
      line_ += fmt_num(v);
    }
    line_ += '\n';
    o_ << line_;
  }
  void flush() override { o_.flush(); }

 private:
  std::ostream& o_;
  std::string line_;
};

ojson quantiles(const Histogram& h) {
  return {{"min", h.min()}, {"p50", h.percentile(0.5)}, {"p99", h.percentile(0.99)}, {"p999", h.percentile(0.999)},
          {"max", h.max()}, {"mean", std::round(h.mean() * 10) / 10}, {"count", h.count()}};
}

struct FaultRecord {
  double t = 0;
  std::string source, message;
};

ojson stats_json(const Diagram& d, const ScanStats& st, const std::vector<FaultRecord>& faults, const RunOpts& o,
                 std::int64_t period_ns, double wall_s, const std::vector<std::string>& warnings, std::uint64_t dropped) {
  ojson j;
  j["diagram"] = d.name();
  j["period_ns"] = period_ns;
  j["wall_s"] = std::round(wall_s * 1000) / 1000;
  j["policy"] = o.policy;
  j["scans"] = st.scans();
  j["overruns"] = st.overruns();
  j["skipped_deadlines"] = st.skipped_deadlines();
  j["max_consecutive_overruns"] = st.max_consecutive_overruns();
  j["latency_ns"] = quantiles(st.latency_ns);
  j["scan_ns"] = quantiles(st.scan_ns);
  ojson blocks = ojson::array();
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& cb = d.blocks()[b];
    if (cb.module >= 0) continue;
    const auto c = st.block_cost(b);
    blocks.push_back({{"name", cb.name}, {"type", cb.type}, {"mean_ns", std::round(c.mean_ns * 10) / 10}, {"max_ns", c.max_ns},
                      {"runs", c.runs}, {"longest_in_overrun", c.longest_in_overrun}});
  }
  j["blocks"] = blocks;
  ojson mods = ojson::array();
  for (std::size_t m = 0; m < d.modules().size(); ++m) {
    const auto c = st.module_cost(m);
    mods.push_back({{"name", d.modules()[m].name}, {"type", d.modules()[m].type}, {"mean_ns", std::round(c.mean_ns * 10) / 10},
                    {"max_ns", c.max_ns}});
  }
  j["modules"] = mods;
  ojson ov = ojson::array();
  for (const auto& r : st.recent_overruns()) {
    ojson e{{"tick", r.tick}, {"scan_ns", r.scan_ns}, {"late_ns", r.late_ns}, {"wake_ns", r.wake_ns}};
    e["longest_block"] = r.block >= 0 ? ojson(d.blocks()[static_cast<std::size_t>(r.block)].name) : ojson(nullptr);
    e["longest_block_ns"] = r.block_ns;
    ov.push_back(e);
  }
  j["recent_overruns"] = ov;
  ojson fl = ojson::array();
  for (const auto& f : faults) fl.push_back({{"t", f.t}, {"source", f.source}, {"message", f.message}});
  j["faults"] = fl;
  j["trace_dropped"] = dropped;
  j["warnings"] = warnings;
  return j;
}

std::string us(double ns) { return fmt_num(std::round(ns / 100.0) / 10.0); }

int do_run(Env& env, RunOpts o) {
  Log log{env.err};
  // 1. What to run: a station file or a diagram.
  StationSpec st;
  std::string diagram_path = o.file;
  const bool station = is_station_file(o.file);
  if (station) {
    Diagnostics sd;
    if (!load_station(o.file, st, sd)) {
      print_diagnostics(env, sd);
      env.err << o.file << ": " << sd.error_count() << " error" << (sd.error_count() == 1 ? "" : "s") << "\n";
      return env.exit_code = 2;
    }
    diagram_path = st.diagram;
    if (!o.has_priority && st.realtime.priority) o.priority = *st.realtime.priority;
    if (!o.has_cpu && st.realtime.cpu) o.cpu = *st.realtime.cpu;
    if (!o.has_lock && st.realtime.lock_memory) o.lock = *st.realtime.lock_memory;
    if (!o.has_policy && st.realtime.overrun) o.policy = *st.realtime.overrun;
    if (!o.has_fault_after && st.realtime.fault_after) o.fault_after = *st.realtime.fault_after;
    if (!o.has_watchdog && st.realtime.watchdog_periods) o.watchdog = *st.realtime.watchdog_periods;
    if (!o.has_require_rt && st.realtime.require_rt) o.require_rt = *st.realtime.require_rt;
    if (o.stats_json.empty() && st.stats_file) o.stats_json = *st.stats_file;
    if (o.stats_every.empty() && st.stats_every) o.stats_every = fmt_num(*st.stats_every) + " s";
    if (o.trace.empty() && st.trace_file) {
      o.trace = *st.trace_file;
      std::string sig;
      for (const auto& s : st.trace_signals) sig += (sig.empty() ? "" : ",") + s;
      if (o.signals.empty()) o.signals = sig;
      if (o.decimate == 1) o.decimate = st.trace_decimate;
    }
  }
  // 2. Durations: wall time, a positive quantity.
  auto read_duration = [&](const std::string& text, const char* opt, double& out) {
    std::string err;
    if (!parse_quantity(text, "s", out, err)) {
      env.err << "error: " << opt << ": " << err << "\n";
      return false;
    }
    if (!(out > 0) || !std::isfinite(out) || out > 1e9) {
      env.err << "error: " << opt << ": '" << text << "' is not a wall time plcrt can run for; expected a positive duration "
              << "like '2 s' or '500 ms' (up to 1e9 s)\n";
      return false;
    }
    return true;
  };
  double duration = -1, stats_every = -1;
  if (!o.duration.empty() && !read_duration(o.duration, "--duration", duration)) return env.exit_code = 2;
  if (!o.stats_every.empty() && !read_duration(o.stats_every, "--stats-every", stats_every)) return env.exit_code = 2;
  if (!o.stats_every.empty() && o.stats_json.empty()) {
    env.err << "error: --stats-every needs --stats-json FILE (or stats.file in the station)\n";
    return env.exit_code = 2;
  }
  // 3. The diagram, with the station's bindings and overrides, then the command line's.
  DiagramDoc doc;
  std::unique_ptr<Diagram> d;
  {
    Diagnostics diag;
    if (load_diagram(diagram_path, env.registry, doc, diag)) {
      if (station) apply_station_io(st, doc.spec, diag);
      std::vector<std::pair<std::string, Node>> ov = station ? st.sets : std::vector<std::pair<std::string, Node>>{};
      auto file = std::make_shared<const std::string>("--set");
      int i = 0;
      for (const auto& s : o.sets) {
        std::pair<std::string, Node> x;
        if (parse_override(s, SourceMark{file, 1, ++i}, x, diag)) ov.push_back(std::move(x));
      }
      if (!diag.has_errors() && apply_overrides(doc.spec, ov, diag)) d = build_diagram(doc, env.registry, &standard_io(), diag);
    } else if (station && diag.items().empty()) {
      diag.error(st.diagram_mark, "cannot load the diagram '" + diagram_path + "'");
    }
    print_diagnostics(env, diag);
    if (!d || diag.has_errors()) {
      env.err << diagram_path << ": " << diag.error_count() << " error" << (diag.error_count() == 1 ? "" : "s") << "\n";
      return env.exit_code = 2;
    }
  }
  const std::int64_t period_ns = std::llround(d->base_period() * 1e9);
  if (o.cpu >= 0 && o.cpu >= static_cast<int>(std::thread::hardware_concurrency())) {
    env.err << "error: --cpu " << o.cpu << ": this machine has CPUs 0.." << std::thread::hardware_concurrency() - 1 << "\n";
    return env.exit_code = 2;
  }
  // 4. Trace selection (before any device is touched: a bad signal name changes nothing).
  std::vector<std::pair<std::string, int>> cols;
  if (!o.trace.empty() && !trace_columns(env, *d, doc, o.signals, cols)) return env.exit_code = 2;

  // 5. What this machine gives a real-time scan (before memory is locked or priority raised:
  // the checks try both and undo them). Whole-sentence warnings; --require-rt refuses on a
  // failed required check.
  std::vector<std::string> warnings;
  const RtReadiness rt = check_rt_readiness(o.priority, o.lock);
  for (const auto& w : rt.warnings) warnings.push_back(w);
  if (o.require_rt && !rt.required_ok) {
    for (const auto& w : warnings) log.warning(w);
    log.error("--require-rt: refusing to start, a required real-time check failed (plcrt preflight says which).");
    return env.exit_code = 2;
  }
  // Memory locked before the threads start, so their stacks are locked too.
  bool setup_failed = false;  // what --require-rt refuses: a refused lock, priority or pin
  if (o.lock && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    setup_failed = true;
    warnings.push_back(std::string("mlockall was refused (") + std::strerror(errno) +
                       "): page faults can delay scans; raise RLIMIT_MEMLOCK (systemd: LimitMEMLOCK=infinity) or run as root.");
  }
  // 6. Devices.
  IoHost host;
  {
    Diagnostics hd;
    if (!host.bring_up(*d, hd)) {
      print_diagnostics(env, hd);
      env.err << diagram_path << ": the I/O modules could not be started; nothing was written to them\n";
      return env.exit_code = 2;
    }
  }
  Executor ex(*d, host);
  MonotonicClock clock;
  if (!o.no_profile) ex.set_profile_clock(&clock);
  ScanStats stats(d->blocks().size(), d->modules().size());
  std::unique_ptr<SnapshotRing> ring;
  if (!cols.empty()) {
    std::vector<int> offs;
    for (const auto& c : cols) offs.push_back(c.second);
    // Two seconds of snapshots at the decimated rate: room for a slow disk.
    const auto cap = static_cast<std::size_t>(std::clamp<double>(2.0 / (d->base_period() * o.decimate), 64, 1 << 16));
    ring = std::make_unique<SnapshotRing>(offs, cap, o.decimate);
  }
  RunHooks hooks(ring.get());

  LoopOptions lopt;
  lopt.period_ns = period_ns;
  lopt.policy = o.policy == "skip" ? OverrunPolicy::Skip : o.policy == "fault" ? OverrunPolicy::Fault : OverrunPolicy::Log;
  lopt.fault_after = o.fault_after;
  if (duration > 0) lopt.max_time_ns = std::llround(duration * 1e9);

  // 7. Signals: all asynchronous ones blocked here before any thread starts (threads inherit
  // the mask), taken with sigtimedwait below; fatal ones get the crash handler.
  const sigset_t sigs = async_signals();
  sigset_t old_mask;
  pthread_sigmask(SIG_BLOCK, &sigs, &old_mask);
  install_fatal_handlers();
  g_crash_host.store(&host);

  std::atomic<bool> stop{false}, go{false};
  std::atomic<std::int64_t> heartbeat{clock.now_ns()};
  std::atomic<bool> scan_done{false};
  LoopResult result;
  std::promise<std::vector<std::string>> setup_promise;
  auto setup_future = setup_promise.get_future();
  std::thread scan_thread([&] {
    std::vector<std::string> w;
    pthread_setname_np(pthread_self(), "plcrt-scan");
    if (o.cpu >= 0) {
      cpu_set_t cs;
      CPU_ZERO(&cs);
      CPU_SET(static_cast<unsigned>(o.cpu), &cs);
      if (int e = pthread_setaffinity_np(pthread_self(), sizeof cs, &cs); e != 0)
        w.push_back("The scan thread could not be pinned to CPU " + std::to_string(o.cpu) + " (" + std::strerror(e) +
                    "): it may migrate between CPUs; check the CPU is online and in the process's cpuset.");
    }
    if (o.priority > 0) {
      sched_param sp{};
      sp.sched_priority = o.priority;
      if (int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0)
        w.push_back("SCHED_FIFO priority " + std::to_string(o.priority) + " was refused (" + std::strerror(e) +
                    "): the scan runs under normal scheduling and its wake-up latency is not bounded; grant CAP_SYS_NICE "
                    "or RLIMIT_RTPRIO >= " + std::to_string(o.priority) + " (systemd: LimitRTPRIO=" + std::to_string(o.priority) +
                    "), or run with --priority 0.");
    }
    // Prefault the stack the scan will use, so its first page faults happen now.
    {
      volatile char pre[256 * 1024];
      for (std::size_t i = 0; i < sizeof pre; i += 4096) pre[i] = 0;
    }
    setup_promise.set_value(w);
    while (!go.load(std::memory_order_acquire) && !stop.load(std::memory_order_acquire)) std::this_thread::yield();
    if (!stop.load()) result = run_scan_loop(ex, clock, lopt, &stats, &hooks, stop, &heartbeat);
    scan_done.store(true, std::memory_order_release);
  });
  for (auto& w : setup_future.get()) {
    warnings.push_back(w);
    setup_failed = true;
  }
  for (const auto& w : warnings) log.warning(w);
  if (o.require_rt && setup_failed) {
    log.error("--require-rt: refusing to start, the real-time setup above failed.");
    stop.store(true);
    scan_thread.join();
    pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    g_crash_host.store(nullptr);
    return env.exit_code = 2;
  }

  std::atomic<std::int64_t> wd_silent{0};
  std::unique_ptr<Watchdog> wd;
  if (o.watchdog > 0) {
    wd = std::make_unique<Watchdog>(clock, heartbeat, static_cast<std::int64_t>(o.watchdog) * period_ns, [&](std::int64_t silent) {
      host.emergency_safe_all();
      wd_silent.store(silent);
    });
    wd->start();
  }
  OutputFile trace;
  CsvTrace csv(trace.stream());
  if (ring) {
    std::string terr;
    if (!trace.open(o.trace, terr)) {
      log.error(terr + "; running without the trace.");
      ring.reset();
    } else {
      trace.stream() << "t";
      for (const auto& c : cols) trace.stream() << "," << c.first;
      trace.stream() << "\n";
    }
  }
  log.info(diagram_path + ": running, period " + fmt_num(d->base_period()) + " s, priority " + std::to_string(o.priority) +
           ", overrun policy " + o.policy + (o.watchdog > 0 ? ", watchdog " + std::to_string(o.watchdog) + " periods" : ""));
  const auto t0 = std::chrono::steady_clock::now();
  heartbeat.store(clock.now_ns());
  go.store(true, std::memory_order_release);
  // Under systemd (Type=notify): ready now, then a watchdog ping at half the unit's WatchdogSec
  // for as long as scans complete; a stuck scan or a tripped watchdog stops the pings, so
  // systemd restarts the unit.
  ServiceNotify::ready();
  ServiceNotify::status("running " + diagram_path);
  const auto sd_interval = ServiceNotify::watchdog_interval();
  const std::int64_t sd_ping_ns = sd_interval ? static_cast<std::int64_t>(sd_interval->count()) * 500 : 0;
  std::int64_t sd_next = clock.now_ns();

  std::vector<FaultRecord> faults;
  std::string stop_reason = duration > 0 ? "the duration ran out" : "";
  std::uint64_t overruns_logged = 0;
  auto last_overrun_log = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  auto next_stats = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(stats_every > 0 ? stats_every : 1e9));
  Observer* observers[1] = {&csv};
  bool watchdog_reported = false;
  // Overruns are reported from here, at most once a second, naming the block that ran longest
  // in the last one; what is left is reported at the end.
  // Who an overrun is charged to: the block that ran longest when the scan outlasted the period,
  // the scheduler when the scan fit and only the wake-up was late.
  auto blame = [&](const OverrunRecord& r) -> std::string {
    if (r.block >= 0)
      return "block '" + d->blocks()[static_cast<std::size_t>(r.block)].name + "' ran longest (" + us(static_cast<double>(r.block_ns)) +
             " us of " + us(static_cast<double>(r.scan_ns)) + " us)";
    return "the scan fit in the period (" + us(static_cast<double>(r.scan_ns)) + " us) but woke " + us(static_cast<double>(r.wake_ns)) +
           " us late: scheduling, not the diagram";
  };
  auto report_overruns = [&] {
    const auto recent = stats.recent_overruns();
    std::string who;
    if (!recent.empty()) who = "; in the last, " + blame(recent.back());
    log.warning(std::to_string(stats.overruns() - overruns_logged) + " overrun" + (stats.overruns() - overruns_logged == 1 ? "" : "s") +
                " since the last report (" + std::to_string(stats.overruns()) + " in all)" + who + ".");
    overruns_logged = stats.overruns();
    last_overrun_log = std::chrono::steady_clock::now();
  };
  auto write_stats = [&](bool final) {
    if (o.stats_json.empty()) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ojson j = stats_json(*d, stats, faults, o, period_ns, wall, warnings, ring ? ring->dropped() : 0);
    j["final"] = final;
    Env quiet{Registry{}, env.out, env.err};
    if (!write_file(quiet, o.stats_json, j.dump(2) + "\n")) log.error("cannot write the statistics to '" + o.stats_json + "'.");
  };
  while (!scan_done.load(std::memory_order_acquire)) {
    timespec wait{0, 20 * 1000 * 1000};
    siginfo_t info{};
    const int sig = sigtimedwait(&sigs, &info, &wait);
    if (sig > 0) {
      if (sig == SIGINT || sig == SIGTERM || sig == SIGQUIT || sig == SIGXCPU || sig == SIGPWR) {
        stop_reason = signal_name(sig);
        stop.store(true);
      } else if (sig == SIGUSR1) {
        log.info("statistics: " + std::to_string(stats.scans()) + " scans, " + std::to_string(stats.overruns()) +
                 " overruns, wake-up latency p99 " + us(static_cast<double>(stats.latency_ns.percentile(0.99))) + " us, max " +
                 us(static_cast<double>(stats.latency_ns.max())) + " us; scan time p99 " +
                 us(static_cast<double>(stats.scan_ns.percentile(0.99))) + " us");
        write_stats(false);
      } else if (sig == SIGHUP) {
        log.warning("SIGHUP: reloading the diagram while running (online change) is not available in this version; "
                    "the diagram keeps running unchanged.");
      } else if (sig != SIGCHLD && sig != SIGWINCH && sig != SIGURG) {
        log.warning(signal_name(sig) + " received and ignored; stop plcrt with SIGTERM or SIGINT.");
      }
    }
    if (ring) ring->drain(observers);
    Fault f;
    while (hooks.faults.pop(f)) {
      Executor* exp = &ex;
      (void)exp;
      FaultRecord r;
      r.t = static_cast<double>(f.tick) * d->base_period();
      if (f.module >= 0) {
        r.source = d->modules()[static_cast<std::size_t>(f.module)].name;
        r.message = "I/O module '" + r.source + "' faulted the diagram at t = " + fmt_num(r.t) + " s: " +
                    ex.modules()[static_cast<std::size_t>(f.module)]->fault_reason();
      } else {
        const auto& cb = d->blocks()[static_cast<std::size_t>(f.block)];
        r.source = cb.name;
        r.message = "block '" + cb.name + "' (" + cb.type + ") faulted at t = " + fmt_num(r.t) + " s: " + block_status_name(f.status) +
                    "; outputs driven to their safe values until restart";
      }
      log.error(r.message);
      faults.push_back(r);
    }
    if (stats.overruns() > overruns_logged && std::chrono::steady_clock::now() - last_overrun_log > std::chrono::seconds(1))
      report_overruns();
    if (wd && wd->tripped() && !watchdog_reported) {
      watchdog_reported = true;
      const std::string m = "watchdog: no scan completed for " + us(static_cast<double>(wd_silent.load())) + " us (limit " +
                            std::to_string(o.watchdog) + " periods); every output module was driven to its safe values";
      log.error(m);
      faults.push_back({static_cast<double>(ex.tick()) * d->base_period(), "watchdog", m});
      stop_reason = "the watchdog tripped";
      stop.store(true);
      // A scan that never returns cannot be joined: give it a second, then leave with the
      // outputs already safe.
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(1);
      while (!scan_done.load() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (!scan_done.load()) {
        write_stats(true);
        log.error("the scan thread did not return; exiting with outputs safe.");
        env.err.flush();
        env.out.flush();
        std::_Exit(1);
      }
    }
    if (sd_ping_ns > 0 && clock.now_ns() >= sd_next) {
      const bool alive = clock.now_ns() - heartbeat.load(std::memory_order_acquire) < sd_ping_ns && !(wd && wd->tripped());
      if (alive) ServiceNotify::watchdog();
      sd_next += sd_ping_ns;
    }
    if (stats_every > 0 && std::chrono::steady_clock::now() >= next_stats) {
      write_stats(false);
      next_stats += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(stats_every));
    }
  }
  ServiceNotify::stopping();
  scan_thread.join();
  if (stats.overruns() > overruns_logged) report_overruns();
  if (wd) wd->stop();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // 8. Safe values, then deactivate: on every way out.
  ScanInfo si;
  si.k = ex.tick();
  si.t = static_cast<double>(ex.tick()) * d->base_period();
  si.dt = d->base_period();
  host.stop(si);
  host.finalize(si);
  g_crash_host.store(nullptr);
  pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  if (ring) {
    ring->drain(observers);
    std::string terr;
    if (!trace.commit(terr)) log.error(terr);
  }
  Fault f;
  while (hooks.faults.pop(f)) {
    faults.push_back({static_cast<double>(f.tick) * d->base_period(), f.module >= 0 ? d->modules()[static_cast<std::size_t>(f.module)].name
                                                                                   : d->blocks()[static_cast<std::size_t>(f.block)].name,
                      ex.fault_message()});
    log.error(faults.back().message);
  }
  int code = 0;
  if (result.overrun_fault) {
    const std::string who = "; " + blame(result.last_overrun);
    const std::string m = std::to_string(o.fault_after) + " overruns in a row (policy fault): the last scan took " +
                          us(static_cast<double>(result.last_overrun.scan_ns)) + " us of a " + us(static_cast<double>(period_ns)) +
                          " us period" + who + "; outputs driven to their safe values";
    faults.push_back({static_cast<double>(result.last_overrun.tick) * d->base_period(), "overrun", m});
    log.error(m);
    stop_reason = "overrun fault";
    code = 1;
  }
  if (result.diagram_faulted || !faults.empty()) code = 1;
  if (stop_reason.empty()) stop_reason = "stopped";
  write_stats(true);
  const auto& L = stats.latency_ns;
  const auto& S = stats.scan_ns;
  env.out << o.file << ": " << stats.scans() << " scans in " << fmt_num(std::round(wall * 1000) / 1000) << " s (" << stop_reason << ")\n"
          << "  wake-up latency [us]: min " << us(static_cast<double>(L.min())) << ", p50 " << us(static_cast<double>(L.percentile(0.5)))
          << ", p99 " << us(static_cast<double>(L.percentile(0.99))) << ", p99.9 " << us(static_cast<double>(L.percentile(0.999)))
          << ", max " << us(static_cast<double>(L.max())) << "\n"
          << "  scan time [us]:       min " << us(static_cast<double>(S.min())) << ", p50 " << us(static_cast<double>(S.percentile(0.5)))
          << ", p99 " << us(static_cast<double>(S.percentile(0.99))) << ", p99.9 " << us(static_cast<double>(S.percentile(0.999)))
          << ", max " << us(static_cast<double>(S.max())) << "\n"
          << "  overruns " << stats.overruns() << " (skipped deadlines " << stats.skipped_deadlines() << ", longest run "
          << stats.max_consecutive_overruns() << ", policy " << o.policy << ")\n";
  if (!o.no_profile) {
    std::vector<std::pair<double, std::size_t>> cost;
    for (std::size_t b = 0; b < d->blocks().size(); ++b)
      if (d->blocks()[b].module < 0) cost.emplace_back(stats.block_cost(b).mean_ns, b);
    std::sort(cost.rbegin(), cost.rend());
    env.out << "  slowest blocks:";
    for (std::size_t i = 0; i < std::min<std::size_t>(3, cost.size()); ++i) {
      const auto c = stats.block_cost(cost[i].second);
      env.out << (i ? "," : "") << " " << d->blocks()[cost[i].second].name << " (mean " << us(c.mean_ns) << " us, max "
              << us(static_cast<double>(c.max_ns)) << " us)";
    }
    env.out << "\n";
  }
  for (const auto& fr : faults) env.out << "  fault: " << fr.message << "\n";
  if (!o.stats_json.empty()) env.out << "  statistics " << o.stats_json << "\n";
  return env.exit_code = code;
}

}  // namespace

void add_run_command(CLI::App& app, Env& env) {
  auto* c = app.add_subcommand("run", "Run a diagram or a station file (*.station.yaml) on the real-time clock until "
                                      "SIGINT/SIGTERM or --duration; safe outputs and a summary at every stop");
  auto o = std::make_shared<RunOpts>();
  c->add_option("file", o->file, "diagram or station file")->required();
  c->add_option("--duration", o->duration, "stop after this wall time, e.g. '2 s', '500 ms' (default: until a signal)");
  auto* pr = c->add_option("--priority", o->priority, "SCHED_FIFO priority of the scan thread, 1..99 (needs CAP_SYS_NICE); 0 = normal")
                 ->check(CLI::Range(0, 99));
  auto* cpu = c->add_option("--cpu", o->cpu, "pin the scan thread to this CPU")->check(CLI::Range(0, 4095));
  auto* lk = c->add_flag("--lock-memory", o->lock, "mlockall the process (no page faults in the scan)");
  auto* po = c->add_option("--overrun", o->policy, "overrun policy: log, skip, fault")->check(CLI::IsMember({"log", "skip", "fault"}));
  auto* fa = c->add_option("--fault-after", o->fault_after, "with --overrun fault: overruns in a row that fault (default 10)")
                 ->check(CLI::Range(1, 1000000));
  auto* wd = c->add_option("--watchdog", o->watchdog, "watchdog: safe outputs when no scan completes within N periods (0 = off)")
                 ->check(CLI::Range(0, 1000000));
  c->add_option("--set", o->sets, "override a parameter: block.param=value (repeatable)");
  c->add_option("--stats-json", o->stats_json, "write statistics as JSON at exit (and every --stats-every)");
  c->add_option("--stats-every", o->stats_every, "also write the statistics this often, e.g. '10 s'");
  c->add_option("--trace", o->trace, "write a CSV trace (as plcrt sim --trace), from the service thread");
  c->add_option("--signals", o->signals, "comma-separated signals for the trace (default: all)");
  c->add_option("--decimate", o->decimate, "trace every N-th scan")->check(CLI::Range(1, 1000000));
  auto* rr = c->add_flag("--require-rt", o->require_rt, "refuse to start (exit 2) when SCHED_FIFO, the CPU pin or mlockall is refused");
  c->add_flag("--no-profile", o->no_profile, "no per-block timing (the scan then reads no clock between blocks)");
  c->callback([&env, o, pr, cpu, lk, po, fa, wd, rr] {
    RunOpts x = *o;
    x.has_priority = pr->count() > 0;
    x.has_cpu = cpu->count() > 0;
    x.has_lock = lk->count() > 0;
    x.has_policy = po->count() > 0;
    x.has_fault_after = fa->count() > 0;
    x.has_watchdog = wd->count() > 0;
    x.has_require_rt = rr->count() > 0;
    do_run(env, x);
  });
}

}  // namespace plcrt::cli
