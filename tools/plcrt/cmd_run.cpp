// plcrt run: the runtime service. A diagram or a station file runs on the monotonic clock:
//   scan thread     SCHED_FIFO at the configured priority and CPU, memory locked, stack
//                   prefaulted; nothing on it but the scan loop (clock sleep, I/O, blocks);
//   watchdog thread a scan that does not complete within M periods drives every output module
//                   to its safe values and latches a fault;
//   service thread  this one: signals (sigtimedwait, every async signal blocked in all
//                   threads), the snapshot ring drained into the trace, fault events and
//                   overruns logged (rate-limited), statistics written every --stats-every,
//                   retained state saved every retain period, online changes prepared (SIGHUP),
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

#include "cli.hpp"
#include "common.hpp"
#include "output.hpp"
#include "run_dds.hpp"
#include "service_notify.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/observer.hpp"
#include "plcrt/runtime/preflight.hpp"
#include "plcrt/runtime/retain.hpp"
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
  std::string retain, retain_period;  // retain file and how often it is saved
  int rollback_scans = 1000;          // an online change that faults within this many scans is rolled back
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

// A fault event for the log, tagged with the generation (the diagram) its block index belongs to.
struct FaultEvent {
  Fault fault;
  int generation = 0;
};
using FaultQueue = boost::lockfree::spsc_queue<FaultEvent, boost::lockfree::capacity<64>>;

// Scan-thread hooks of one generation: snapshots for the trace (its columns at this diagram's
// offsets), the retain capture, fault events for the log. No allocation.
class RunHooks final : public ScanHooks {
 public:
  RunHooks(SnapshotRing* ring, std::vector<int> offsets, SnapshotRing* telemetry, std::vector<int> telemetry_offsets,
           RetainCapture* capture, FaultQueue& faults, int generation)
      : ring_(ring), offsets_(std::move(offsets)), tele_(telemetry), tele_offsets_(std::move(telemetry_offsets)),
        capture_(capture), faults_(faults), generation_(generation) {}
  void after_scan(Executor& ex, std::int64_t, ScanResult) override {
    if (ring_) ring_->push(ex, offsets_);
    if (tele_) tele_->push(ex, tele_offsets_);
    if (capture_) capture_->capture(ex);
    if (ex.fault().active && !latched_) {
      latched_ = true;
      faults_.push({ex.fault(), generation_});
    } else if (!ex.fault().active) {
      latched_ = false;
    }
  }

 private:
  SnapshotRing* ring_;
  std::vector<int> offsets_;
  SnapshotRing* tele_;  // DDS telemetry (run_dds.hpp)
  std::vector<int> tele_offsets_;
  RetainCapture* capture_;
  FaultQueue& faults_;
  int generation_;
  bool latched_ = false;
};

// One diagram as it runs: the first, or one an online change brought. Members in dependency
// order (the executor runs the diagram; the hooks feed the capture).
struct Generation {
  int id = 0;
  DiagramDoc doc;
  std::unique_ptr<Diagram> d;
  std::unique_ptr<Executor> ex;
  std::unique_ptr<RetainPlan> plan;
  std::unique_ptr<RetainCapture> capture;
  std::unique_ptr<RunHooks> hooks;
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

// What retain did in this run (the `retain` object of the statistics).
struct RetainStatus {
  bool enabled = false;
  std::string file;
  bool restored = false;
  std::uint64_t generation = 0;  // restored from; then the last saved
  std::string source;
  std::vector<std::string> dropped, cold_started;
  std::uint64_t saves = 0, save_errors = 0;
  std::string last_error;
};

// What online changes did (the `online_changes` list of the statistics).
struct ChangeRecord {
  double t = 0;
  std::string file, outcome, summary, message;
};

ojson stats_json(const Diagram& d, const ScanStats& st, const std::vector<FaultRecord>& faults, const RunOpts& o,
                 std::int64_t period_ns, double wall_s, const std::vector<std::string>& warnings, std::uint64_t dropped,
                 const RetainStatus& rs, const std::vector<ChangeRecord>& changes) {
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
    // A record from before an online change indexes the old diagram: its name is not known here.
    e["longest_block"] = r.block >= 0 && r.epoch == st.epoch() && static_cast<std::size_t>(r.block) < d.blocks().size()
                             ? ojson(d.blocks()[static_cast<std::size_t>(r.block)].name)
                             : ojson(nullptr);
    e["longest_block_ns"] = r.block_ns;
    ov.push_back(e);
  }
  j["recent_overruns"] = ov;
  ojson fl = ojson::array();
  for (const auto& f : faults) fl.push_back({{"t", f.t}, {"source", f.source}, {"message", f.message}});
  j["faults"] = fl;
  j["trace_dropped"] = dropped;
  if (rs.enabled)
    j["retain"] = {{"file", rs.file},         {"restored", rs.restored}, {"generation", rs.generation},
                   {"source", rs.source},     {"dropped", rs.dropped},   {"cold_started", rs.cold_started},
                   {"saves", rs.saves},       {"save_errors", rs.save_errors}, {"last_error", rs.last_error}};
  ojson ch = ojson::array();
  for (const auto& c : changes)
    ch.push_back({{"t", c.t}, {"file", c.file}, {"outcome", c.outcome}, {"summary", c.summary}, {"message", c.message}});
  j["online_changes"] = ch;
  j["warnings"] = warnings;
  return j;
}

// The tasks of the running diagram; a threaded one with the deadlines its jobs missed.
ojson tasks_json(const Executor& ex) {
  ojson a = ojson::array();
  const auto& ts = ex.diagram().tasks();
  for (std::size_t t = 0; t < ts.size(); ++t) {
    ojson e{{"name", ts[t].name}, {"period", ts[t].period}, {"threaded", ts[t].threaded}};
    if (ts[t].threaded) e["late"] = ex.task_late(static_cast<int>(t));
    a.push_back(e);
  }
  return a;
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
    if (o.retain.empty() && st.retain_file) o.retain = *st.retain_file;
    if (o.retain_period.empty() && st.retain_period) o.retain_period = fmt_num(*st.retain_period) + " s";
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
  double retain_period = 1.0;
  if (!o.retain_period.empty() && !read_duration(o.retain_period, "--retain-period", retain_period)) return env.exit_code = 2;
  if (!o.retain_period.empty() && o.retain.empty()) {
    env.err << "error: --retain-period needs --retain FILE (or retain.file in the station)\n";
    return env.exit_code = 2;
  }
  if (!o.stats_every.empty() && o.stats_json.empty()) {
    env.err << "error: --stats-every needs --stats-json FILE (or stats.file in the station)\n";
    return env.exit_code = 2;
  }
  // 3. The diagram, with the station's bindings and overrides, then the command line's. The same
  // steps again on SIGHUP (an online change): the station file is read again too.
  auto compile = [&](DiagramDoc& doc, Diagnostics& diag) -> std::unique_ptr<Diagram> {
    StationSpec now = st;
    if (station && !load_station(o.file, now, diag)) return nullptr;
    const std::string path = station ? now.diagram : o.file;
    std::unique_ptr<Diagram> out;
    if (load_diagram(path, env.registry, doc, diag)) {
      if (station) apply_station_io(now, doc.spec, diag);
      std::vector<std::pair<std::string, Node>> ov = station ? now.sets : std::vector<std::pair<std::string, Node>>{};
      auto file = std::make_shared<const std::string>("--set");
      int i = 0;
      for (const auto& s : o.sets) {
        std::pair<std::string, Node> x;
        if (parse_override(s, SourceMark{file, 1, ++i}, x, diag)) ov.push_back(std::move(x));
      }
      if (!diag.has_errors() && apply_overrides(doc.spec, ov, diag)) out = build_diagram(doc, env.registry, &standard_io(), diag);
    } else if (station && diag.items().empty()) {
      diag.error(now.diagram_mark, "cannot load the diagram '" + path + "'");
    }
    if (diag.has_errors()) out.reset();
    return out;
  };
  auto gen0 = std::make_unique<Generation>();
  {
    Diagnostics diag;
    gen0->d = compile(gen0->doc, diag);
    print_diagnostics(env, diag);
    if (!gen0->d) {
      env.err << diagram_path << ": " << diag.error_count() << " error" << (diag.error_count() == 1 ? "" : "s") << "\n";
      return env.exit_code = 2;
    }
  }
  const Diagram* d = gen0->d.get();
  DiagramDoc& doc = gen0->doc;
  const std::int64_t period_ns = std::llround(d->base_period() * 1e9);
  if (o.cpu >= 0 && o.cpu >= static_cast<int>(std::thread::hardware_concurrency())) {
    env.err << "error: --cpu " << o.cpu << ": this machine has CPUs 0.." << std::thread::hardware_concurrency() - 1 << "\n";
    return env.exit_code = 2;
  }
  // 4. Trace selection (before any device is touched: a bad signal name changes nothing).
  std::vector<std::pair<std::string, int>> cols;
  if (!o.trace.empty() && !trace_columns(env, *d, doc, o.signals, cols)) return env.exit_code = 2;
  // Every asynchronous signal is blocked from here, before any thread starts (DDS's, the
  // drivers', the scan thread: threads inherit the mask), and taken with sigtimedwait by the
  // service loop below; the mask is restored on every way out.
  const sigset_t sigs = async_signals();
  sigset_t old_mask;
  pthread_sigmask(SIG_BLOCK, &sigs, &old_mask);
  struct MaskRestore {
    sigset_t m, taken;
    ~MaskRestore() {
      // A signal that arrived after the service loop's last sigtimedwait is still pending here:
      // the DDS listener's wake signal (kill(getpid()) is process-directed, and RT signals
      // queue), or any other of the set. The run has stopped; they are taken now, before the
      // mask is restored, or restoring it would deliver them, and the default action of most
      // ends the process (an exit by signal 35 after a clean stop was seen once under load).
      const timespec zero{0, 0};
      while (sigtimedwait(&taken, nullptr, &zero) > 0) {
      }
      pthread_sigmask(SIG_SETMASK, &m, nullptr);
    }
  } mask_restore{old_mask, sigs};
  // 4b. The station on a DDS domain (its dds: section checked against the diagram first).
  std::unique_ptr<RunDds> dds;
  if (station) {
    Diagnostics dd;
    dds = RunDds::create(st, *d, dd);
    if (dd.has_errors()) {
      print_diagnostics(env, dd);
      env.err << o.file << ": " << dd.error_count() << " error" << (dd.error_count() == 1 ? "" : "s") << "\n";
      return env.exit_code = 2;
    }
  }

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
  gen0->ex = std::make_unique<Executor>(*d, host);
  // Threaded tasks on their own threads (below the scan's priority); a late job counts against
  // the overrun policy: `fault` latches after --fault-after deadlines missed in a row.
  if (o.policy == "fault") gen0->ex->set_task_fault_after(o.fault_after);
  for (auto& w : gen0->ex->start_task_threads(o.priority)) {
    warnings.push_back(w);
    setup_failed = true;
  }
  MonotonicClock clock;
  if (!o.no_profile) gen0->ex->set_profile_clock(&clock);
  ScanStats stats(d->blocks().size(), d->modules().size());
  std::unique_ptr<SnapshotRing> ring;
  std::vector<int> offs0;
  if (!cols.empty()) {
    for (const auto& c : cols) offs0.push_back(c.second);
    // Two seconds of snapshots at the decimated rate: room for a slow disk.
    const auto cap = static_cast<std::size_t>(std::clamp<double>(2.0 / (d->base_period() * o.decimate), 64, 1 << 16));
    ring = std::make_unique<SnapshotRing>(offs0, cap, o.decimate);
  }
  OutputFile trace;
  CsvTrace csv(trace.stream());
  // Opened before any hooks hold the ring: a trace that cannot be opened drops the ring here,
  // never under a scan thread that pushes into it.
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
  FaultQueue fault_queue;
  // 6b. Retained state: restored before the first scan, from the newest valid generation.
  RetainStatus rs;
  rs.enabled = !o.retain.empty();
  rs.file = o.retain;
  gen0->plan = std::make_unique<RetainPlan>(*d);
  if (!rs.enabled && !d->retained().empty())
    warnings.push_back("The diagram retains " + std::to_string(d->retained().size()) +
                       " blocks but no retain file is set (--retain FILE, or retain.file in the station): their state is lost at exit.");
  if (rs.enabled) {
    make_parent(o.retain);
    if (gen0->plan->empty())
      warnings.push_back("--retain " + o.retain + ": the diagram has no retain: section, so the file holds no state.");
    const RetainLoad rl = load_retain(o.retain);
    for (const auto& p : rl.problems) log.warning("retain: " + p + (rl.image ? "; using the other generation" : ""));
    if (rl.image) {
      const RetainReport rep = apply_retain(*gen0->plan, *rl.image, *gen0->ex);
      rs.restored = true;
      rs.generation = rl.image->generation;
      rs.source = rl.source;
      rs.dropped = rep.dropped;
      rs.cold_started = rep.cold_started;
      for (const auto& m : rep.messages) log.warning(m);
      log.info("retain: restored generation " + std::to_string(rl.image->generation) + " from " + rl.source + " (" +
               std::to_string(rep.restored_blocks.size()) + " blocks, saved after tick " + std::to_string(rl.image->tick) + ")");
    } else if (!rl.problems.empty()) {
      log.error("retain: no valid generation of " + o.retain + " (both are corrupt or unreadable): COLD START, every retained block "
                "starts from its initial state. The bad files are kept as they are until the first save replaces them.");
    } else {
      log.info("retain: no retain file yet at " + o.retain + ": cold start");
    }
  }
  gen0->capture = std::make_unique<RetainCapture>(*gen0->plan);
  gen0->hooks = std::make_unique<RunHooks>(ring.get(), offs0, dds ? dds->ring() : nullptr, dds ? dds->offsets(*d) : std::vector<int>{},
                                           rs.enabled ? gen0->capture.get() : nullptr, fault_queue, 0);
  Generation* cur = gen0.get();
  std::vector<std::unique_ptr<Generation>> gens;
  gens.push_back(std::move(gen0));

  LoopOptions lopt;
  lopt.period_ns = period_ns;
  lopt.policy = o.policy == "skip" ? OverrunPolicy::Skip : o.policy == "fault" ? OverrunPolicy::Fault : OverrunPolicy::Log;
  lopt.fault_after = o.fault_after;
  if (duration > 0) lopt.max_time_ns = std::llround(duration * 1e9);

  // 7. Signals: the asynchronous ones are blocked since step 4; fatal ones get the crash handler.
  install_fatal_handlers();
  g_crash_host.store(&host);

  std::atomic<bool> stop{false}, go{false};
  std::atomic<Changeover*> change_slot{nullptr};
  StateDiff next_diff;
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
    if (!stop.load()) result = run_scan_loop(*cur->ex, clock, lopt, &stats, cur->hooks.get(), stop, &heartbeat, &change_slot);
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
  Changeover* in_flight = nullptr;
  std::unique_ptr<Changeover> change;
  std::unique_ptr<Generation> next_gen;
  std::vector<ChangeRecord> changes;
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
    if (r.block >= 0 && r.epoch != stats.epoch()) return "a block of the diagram before the online change ran longest";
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
    ojson j = stats_json(*d, stats, faults, o, period_ns, wall, warnings, ring ? ring->dropped() : 0, rs, changes);
    j["tasks"] = tasks_json(*cur->ex);
    j["final"] = final;
    Env quiet{Registry{}, env.out, env.err};
    if (!write_file(quiet, o.stats_json, j.dump(2) + "\n")) log.error("cannot write the statistics to '" + o.stats_json + "'.");
  };
  // Fault events: resolved against the generation (diagram) that raised them.
  auto gen_of = [&](int id) -> Generation* {
    for (auto& g : gens)
      if (g->id == id) return g.get();
    return nullptr;
  };
  auto fault_text = [&](const Generation& g, const Fault& f, FaultRecord& r) {
    r.t = static_cast<double>(f.tick) * g.d->base_period();
    if (f.module >= 0) {
      r.source = g.d->modules()[static_cast<std::size_t>(f.module)].name;
      r.message = "I/O module '" + r.source + "' faulted the diagram at t = " + fmt_num(r.t) + " s: " +
                  g.ex->modules()[static_cast<std::size_t>(f.module)]->fault_reason();
    } else {
      const auto& cb = g.d->blocks()[static_cast<std::size_t>(f.block)];
      r.source = cb.name;
      r.message = "block '" + cb.name + "' (" + cb.type + ") faulted at t = " + fmt_num(r.t) + " s: " + block_status_name(f.status);
    }
  };
  auto pop_faults = [&] {
    FaultEvent e;
    while (fault_queue.pop(e)) {
      Generation* g = e.generation == (next_gen ? next_gen->id : -1) ? next_gen.get() : gen_of(e.generation);
      if (!g) continue;
      FaultRecord r;
      fault_text(*g, e.fault, r);
      if (in_flight && g == next_gen.get()) {
        // The new diagram faulted in its window: poll_change() reports the rollback.
        log.warning("online change: " + r.message);
        continue;
      }
      r.message += dds ? "; outputs driven to their safe values until acknowledged (plcrt ack) or restart"
                       : "; outputs driven to their safe values until restart";
      log.error(r.message);
      faults.push_back(r);
      if (dds) dds->fault(true, faults.size(), e.fault.tick, r.message);
    }
  };
  // Retained state: a capture asked for every retain period, written when the scan thread has
  // copied it. Not while an online change is in flight (the capture belongs to one diagram).
  auto next_retain = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(retain_period));
  bool disk_error_reported = false;
  auto save_now = [&](const RetainImage& img) {
    std::string err;
    if (save_retain(o.retain, img, err)) {
      ++rs.saves;
      rs.generation = img.generation;
      if (disk_error_reported) log.info("retain: saving works again (generation " + std::to_string(img.generation) + ")");
      disk_error_reported = false;
    } else {
      ++rs.save_errors;
      rs.last_error = err;
      // Once per run of failures: a full disk must not flood the log at the retain rate.
      if (!disk_error_reported)
        log.error("retain: " + err + "; the run goes on, " + o.retain + " keeps generation " + std::to_string(rs.generation) +
                  (rs.generation == 0 ? " (none saved yet)" : ""));
      disk_error_reported = true;
    }
  };
  auto poll_retain = [&] {
    if (!rs.enabled || cur->plan->empty() || in_flight) return;
    if (cur->capture->ready()) save_now(cur->capture->take(rs.generation + 1));
    if (std::chrono::steady_clock::now() >= next_retain) {
      if (!cur->capture->pending()) cur->capture->request();
      const auto step = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(retain_period));
      next_retain += step;
      if (next_retain < std::chrono::steady_clock::now()) next_retain = std::chrono::steady_clock::now() + step;  // no backlog
    }
  };
  // Online change (SIGHUP): compile here, prepare the new executor and its modules, hand it to
  // the scan thread, which swaps it in at the next scan boundary and watches it.
  // `cause`: "SIGHUP" or "reload from <client>"; returns false (and why) when refused.
  auto start_change = [&](const std::string& cause, std::string* refusal) -> bool {
    if (in_flight) {
      log.warning(cause + ": an online change is still in progress; this one is ignored.");
      if (refusal) *refusal = "an online change is still in progress";
      return false;
    }
    const std::string src = station ? o.file + " -> " + st.diagram : o.file;
    auto g = std::make_unique<Generation>();
    g->id = static_cast<int>(gens.size()) + static_cast<int>(changes.size()) + 1;
    Diagnostics diag;
    g->d = compile(g->doc, diag);
    PreparedChange pc;
    if (g->d) {
      if (!prepare_change(*cur->d, *g->d, host, pc, diag)) g->d.reset();
    }
    if (!g->d) {
      std::string msg = diag.str();
      while (!msg.empty() && msg.back() == '\n') msg.pop_back();
      log.error(cause + ": the new diagram was not taken, the running one goes on unchanged:\n" + msg);
      changes.push_back({static_cast<double>(cur->ex->tick()) * d->base_period(), src, "refused", "", msg});
      if (refusal) *refusal = "the new diagram was not taken, the running one goes on unchanged: " + msg;
      return false;
    }
    g->ex = std::move(pc.ex);
    if (!o.no_profile) g->ex->set_profile_clock(&clock);
    if (o.policy == "fault") g->ex->set_task_fault_after(o.fault_after);
    for (const auto& w : g->ex->start_task_threads(o.priority)) log.warning(w);
    std::vector<std::string> names;
    for (const auto& c : cols) names.push_back(c.first);
    const std::vector<int> offs = column_offsets(*g->d, names);
    g->plan = std::make_unique<RetainPlan>(*g->d);
    g->capture = std::make_unique<RetainCapture>(*g->plan);
    g->hooks = std::make_unique<RunHooks>(ring.get(), offs, dds ? dds->ring() : nullptr,
                                          dds ? dds->offsets(*g->d) : std::vector<int>{}, rs.enabled ? g->capture.get() : nullptr,
                                          fault_queue, g->id);
    change = std::make_unique<Changeover>();
    change->next = g->ex.get();
    change->hooks = g->hooks.get();
    change->profile = std::make_unique<ScanStats::Profile>(g->d->blocks().size(), g->d->modules().size());
    change->watch_scans = o.rollback_scans;
    next_diff = std::move(pc.diff);
    change->diff = &next_diff;
    next_gen = std::move(g);
    in_flight = change.get();
    log.info(cause + ": online change prepared (" + summarize(next_diff) + "); swapping at the next scan boundary, rolled back if it "
             "faults within " + std::to_string(o.rollback_scans) + " scans");
    for (const auto& r : next_diff.reasons) log.info("  re-initialised " + r);
    change_slot.store(in_flight, std::memory_order_release);
    return true;
  };
  auto poll_change = [&] {
    if (!in_flight) return;
    const int status = in_flight->status.load(std::memory_order_acquire);
    if (status == Changeover::Pending || status == Changeover::Watching) {
      if (status == Changeover::Pending && scan_done.load(std::memory_order_acquire)) {
        // The loop ended before it took the change: nothing was swapped.
        change_slot.store(nullptr);
        log.warning("online change: the run stopped before the swap; the change was not made.");
        next_gen.reset();
        change.reset();
        in_flight = nullptr;
      }
      return;
    }
    ChangeRecord rec;
    rec.t = static_cast<double>(in_flight->swap_tick) * d->base_period();
    rec.file = station ? st.diagram : o.file;
    rec.summary = summarize(next_diff);
    ScanInfo si;
    si.k = cur->ex->tick();
    if (status == Changeover::Committed) {
      pop_faults();  // the old diagram's last events, resolved while it is still here
      rec.outcome = "committed";
      rec.message = "online change committed at t = " + fmt_num(rec.t) + " s: " + rec.summary;
      log.info(rec.message);
      // The old generation goes, off the scan thread; modules only it declared are stopped.
      const int old_id = cur->id;
      gens.push_back(std::move(next_gen));
      cur = gens.back().get();
      d = cur->d.get();
      host.drop_unused(*d, si);
      gens.erase(std::remove_if(gens.begin(), gens.end(), [&](const auto& g) { return g->id == old_id; }), gens.end());
      cur = gens.back().get();
      d = cur->d.get();
      if (dds) dds->attach(*d, *cur->ex);
    } else {
      FaultRecord r;
      if (status == Changeover::RolledBack && next_gen->ex->fault().active) fault_text(*next_gen, next_gen->ex->fault(), r);
      rec.outcome = status == Changeover::RolledBack ? "rolled back" : "refused";
      rec.message = status == Changeover::RolledBack
                        ? "online change rolled back: the new diagram faulted " +
                              std::to_string(in_flight->end_tick - in_flight->swap_tick) + " scans after the swap (" + r.message +
                              "); the previous diagram resumed with the state it had at the swap"
                        : "online change refused at the swap: the running diagram is faulted";
      log.error(rec.message);
      pop_faults();
      next_gen.reset();
      host.drop_unused(*d, si);
    }
    changes.push_back(rec);
    change.reset();
    in_flight = nullptr;
  };
  RunDds::Hooks dds_hooks;
  dds_hooks.reload = [&](const std::string& cause, std::string& why) { return start_change(cause, &why); };
  dds_hooks.log = [&](const std::string& m) { log.info(m); };
  if (dds) dds->attach(*d, *cur->ex);
  while (!scan_done.load(std::memory_order_acquire)) {
    // 20 ms between looks at the rings, shorter when a retain save is due sooner (a retain
    // period below 20 ms is kept) or a capture is waiting to be written.
    std::int64_t wait_ns = 20 * 1000 * 1000;
    if (rs.enabled && !cur->plan->empty()) {
      const auto until = std::chrono::duration_cast<std::chrono::nanoseconds>(next_retain - std::chrono::steady_clock::now()).count();
      wait_ns = std::clamp<std::int64_t>(until, 500 * 1000, wait_ns);
      if (cur->capture->pending()) wait_ns = 500 * 1000;
    }
    timespec wait{0, static_cast<long>(wait_ns)};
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
        start_change("SIGHUP", nullptr);
      } else if (sig == dds_wake_signal()) {
        // A remote command arrived (run_dds.hpp): answered now, before the rings are drained
        // (the command round trip, docs/dds.md).
        if (dds) dds->poll(stats, dds_hooks);
      } else if (sig != SIGCHLD && sig != SIGWINCH && sig != SIGURG) {
        log.warning(signal_name(sig) + " received and ignored; stop plcrt with SIGTERM or SIGINT.");
      }
    }
    if (ring) ring->drain(observers);
    poll_change();
    pop_faults();
    if (dds) dds->poll(stats, dds_hooks);
    poll_retain();
    if (stats.overruns() > overruns_logged && std::chrono::steady_clock::now() - last_overrun_log > std::chrono::seconds(1))
      report_overruns();
    if (wd && wd->tripped() && !watchdog_reported) {
      watchdog_reported = true;
      const std::string m = "watchdog: no scan completed for " + us(static_cast<double>(wd_silent.load())) + " us (limit " +
                            std::to_string(o.watchdog) + " periods); every output module was driven to its safe values";
      log.error(m);
      faults.push_back({static_cast<double>(cur->ex->tick()) * d->base_period(), "watchdog", m});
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
  Executor& ex = *(result.current ? result.current : cur->ex.get());
  // The scan loop returned: a change it took but the service did not see yet is settled now.
  poll_change();
  si.k = ex.tick();
  si.t = static_cast<double>(ex.tick()) * d->base_period();
  si.dt = d->base_period();
  host.stop(si);
  host.finalize(si);
  g_crash_host.store(nullptr);
  // (The signal mask is restored when this function returns, after the DDS endpoint has gone:
  // its wake signal must never reach an unblocked thread.)
  if (ring) {
    ring->drain(observers);
    std::string terr;
    if (!trace.commit(terr)) log.error(terr);
  }
  pop_faults();
  if (dds) {
    dds->poll(stats, RunDds::Hooks{});
    dds->finish();
  }
  // The last retained state: the scan has stopped, its arenas are read directly.
  if (rs.enabled && !cur->plan->empty()) save_now(snapshot_retain(*cur->plan, ex, rs.generation + 1));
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
  for (std::size_t t = 0; t < ex.diagram().tasks().size(); ++t)
    if (ex.diagram().tasks()[t].threaded)
      env.out << "  threaded task " << ex.diagram().tasks()[t].name << " (" << fmt_num(ex.diagram().tasks()[t].period * 1e3)
              << " ms, own thread): " << ex.task_late(static_cast<int>(t)) << " deadlines missed\n";
  print_module_counters(env, ex.modules());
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
  c->add_option("--retain", o->retain, "retain file: the state of the diagram's retain: blocks, restored at start and saved "
                                      "every --retain-period and at a clean stop (two generations, FILE and FILE.prev)");
  c->add_option("--retain-period", o->retain_period, "how often the retained state is saved, e.g. '1 s' (default 1 s)");
  c->add_option("--rollback-scans", o->rollback_scans,
                "online change (SIGHUP): roll back to the old diagram if the new one faults within N scans (default 1000)")
      ->check(CLI::Range(0, 100000000));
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
