// The clients of a running station on a DDS domain (docs/dds.md): monitor, set, force, unforce,
// ack, reload, record. Each finds its station by name (or the only one on the domain) through
// the directory the runtime publishes.
#include <pwd.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "common.hpp"
#include "output.hpp"
#include "plcrt/diagrams/station.hpp"
#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/units.hpp"
#include "run_dds.hpp"
#if PLCRT_WITH_DDS
#include "plcrt/dds/link.hpp"
#include "plcrt/dds/modules.hpp"
#endif

namespace plcrt::cli {
namespace {

struct Target {
  std::string station;
  int domain = 0;
  std::string timeout = "5 s";
  std::string security, identity;  // the secure mode: a folder of tools/dds_certs.sh and a name in it
};

void add_target_options(CLI::App* c, Target& t) {
  c->add_option("--station", t.station, "the station's name (default: the only station on the domain)");
  c->add_option("--domain", t.domain, "DDS domain id (default 0; the station file's dds.domain)")->check(CLI::Range(0, 232));
  c->add_option("--timeout", t.timeout, "how long to wait for the station and its answers (default '5 s')");
  // From the environment too, as CYCLONEDDS_URI is: an operator's shell sets them once, and
  // every command of that shell speaks to the secure stations (an option given wins).
  c->add_option("--security", t.security, "DDS Security: the folder tools/dds_certs.sh made (secure mode, docs/dds.md)")
      ->envname("PLCRT_DDS_SECURITY");
  c->add_option("--identity", t.identity, "DDS Security: this client's identity in that folder (with --security)")
      ->envname("PLCRT_DDS_IDENTITY");
}

struct MonitorOpts {
  Target t;
  std::string signals;
  bool once = false, json = false;
};

struct RecordOpts {
  Target t;
  std::string signals, out, duration;
};

#if PLCRT_WITH_DDS

// Who sends: user@host:pid, for the runtime's audit lines and rate limit.
std::string client_name() {
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  const passwd* pw = getpwuid(getuid());
  return std::string(pw && pw->pw_name ? pw->pw_name : "?") + "@" + host + ":" + std::to_string(getpid());
}

// Joins the domain and finds the station; prints the error and returns null on failure.
struct Session {
  std::unique_ptr<dds::ClientEndpoint> ep;
  dds::DirectoryInfo dir;
  std::string station;
  double timeout = 5;
};

std::unique_ptr<Session> open_session(Env& env, const Target& t) {
  auto s = std::make_unique<Session>();
  std::string err;
  if (!parse_quantity(t.timeout, "s", s->timeout, err) || !(s->timeout > 0) || s->timeout > 3600) {
    env.err << "error: --timeout: " << (err.empty() ? "'" + t.timeout + "' is not a duration from 0 to an hour" : err) << "\n";
    env.exit_code = 2;
    return nullptr;
  }
  dds::Security sec;
  if (!t.security.empty() || !t.identity.empty()) {
    auto usage = [&](const std::string& m) {
      env.err << "error: " << m << "\n";
      env.exit_code = 2;
      return nullptr;
    };
    if (t.security.empty())
      return usage("--identity '" + t.identity + "' needs --security DIR (or PLCRT_DDS_SECURITY), the folder tools/dds_certs.sh made");
    if (t.identity.empty())
      return usage("--security '" + t.security + "' needs --identity NAME (or PLCRT_DDS_IDENTITY), this client's identity in it");
    if (!is_dds_identity_name(t.identity))
      return usage("--identity: '" + t.identity + "' is not an identity name; expected letters, digits, '_', '-' and '.'");
    const DdsSecurityFiles f = dds_security_files(t.security, t.identity);
    auto missing = missing_dds_security_files(f, false);
    for (auto& m : missing_dds_security_files(f, true)) missing.push_back(m);
    if (!missing.empty()) {
      std::string all;
      for (const auto& m : missing) all += "\n  " + m;
      return usage("--security " + t.security + " --identity " + t.identity + ": missing" + all +
                   "\n(tools/dds_certs.sh " + t.security + " " + t.identity + " makes them)");
    }
    sec = dds::security_of(f);
  }
  try {
    s->ep = std::make_unique<dds::ClientEndpoint>(t.domain, client_name(), sec);
  } catch (const std::exception& e) {
    env.err << "error: " << e.what() << "\n";
    env.exit_code = 2;
    return nullptr;
  }
  s->station = t.station;
  if (!s->ep->find(s->station, s->dir, s->timeout, err)) {
    env.err << "error: domain " << t.domain << ": " << err << "\n";
    env.exit_code = 2;
    return nullptr;
  }
  return s;
}

// One command, its answer printed; exit code 1 when refused.
bool send(Env& env, Session& s, dds::CommandKind kind, const std::string& target, const std::string& value,
          const std::string& what) {
  dds::CommandMsg c;
  c.station = s.station;
  c.kind = kind;
  c.target = target;
  c.value = value;
  dds::ReplyMsg r;
  std::string err;
  if (!s.ep->request(c, r, s.timeout, err)) {
    env.err << "error: " << err << "\n";
    env.exit_code = 2;
    return false;
  }
  if (r.accepted) {
    env.out << s.station << ": " << what;
    if (!r.old_value.empty() || !r.new_value.empty()) env.out << ": " << r.old_value << " -> " << r.new_value;
    env.out << " (" << r.reason << ")\n";
    return true;
  }
  env.err << s.station << ": " << what << " refused: " << r.reason << "\n";
  if (env.exit_code == 0) env.exit_code = 1;
  return false;
}

bool split_assignment(Env& env, const std::string& a, std::string& name, std::string& value) {
  const auto eq = a.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == a.size()) {
    env.err << "error: '" << a << "': expected NAME=VALUE\n";
    env.exit_code = 2;
    return false;
  }
  name = a.substr(0, eq);
  value = a.substr(eq + 1);
  return true;
}

// `plcrt set --repeat N`: the command round trip as a client sees it (the command written, the
// runtime woken, the command validated, staged, audited and answered, the reply taken), N times
// one after another, each waiting for its reply. One warm-up command goes first and is not
// counted: it also waits for this client's command writer and reply reader to match the
// runtime's (discovery), which is not the round trip. Timed with steady_clock around
// ClientEndpoint::request alone; percentiles by nearest rank (tools/bench_dds.sh compares them
// with ddsperf's ping-pong).
int do_set_repeat(Env& env, Session& s, const std::string& name, const std::string& value, int n, bool json) {
  dds::CommandMsg c;
  c.station = s.station;
  c.kind = dds::CommandKind::Set;
  c.target = name;
  c.value = value;
  dds::ReplyMsg r;
  std::string err;
  if (!s.ep->request(c, r, s.timeout, err)) {
    env.err << "error: " << err << "\n";
    return env.exit_code = 2;
  }
  if (!r.accepted) {  // a refused name or value: N more refusals would measure nothing useful
    env.err << s.station << ": set " << name << " refused: " << r.reason << " (the warm-up command; nothing measured)\n";
    return env.exit_code = 1;
  }
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  int refused = 0;
  std::string first_refusal;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = s.ep->request(c, r, s.timeout, err);
    const auto t1 = std::chrono::steady_clock::now();
    if (!ok) {
      env.err << "error: command " << i + 1 << " of " << n << ": " << err << "\n";
      return env.exit_code = 2;
    }
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (!r.accepted && refused++ == 0) first_refusal = r.reason;
  }
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  // Nearest rank: the smallest round trip with at least q of them at or below it.
  auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
    return sorted[std::clamp<std::size_t>(k, 1, sorted.size()) - 1];
  };
  double sum = 0;
  for (double x : us) sum += x;
  const double q[] = {sorted.front(), at(0.5), at(0.9), at(0.99), sorted.back(), sum / n};
  if (json) {
    auto r2 = [](double x) { return std::round(x * 100) / 100; };
    nlohmann::ordered_json j;
    j["station"] = s.station;
    j["command"] = "set";
    j["target"] = name;
    j["value"] = value;
    j["warmup"] = 1;
    j["n"] = n;
    j["accepted"] = n - refused;
    j["refused"] = refused;
    const char* keys[] = {"min_us", "p50_us", "p90_us", "p99_us", "max_us", "mean_us"};
    for (int i = 0; i < 6; ++i) j[keys[i]] = r2(q[i]);
    env.out << j.dump() << "\n";
  } else {
    std::ostringstream o;
    o.setf(std::ios::fixed);
    o.precision(1);
    o << s.station << ": set " << name << "=" << value << ", " << n << " times one after another, each waiting for its reply"
      << " (after 1 warm-up command, not counted: it includes discovery): " << n - refused << " accepted, " << refused
      << " refused\n"
      << "round trip [us]: n " << n << ", min " << q[0] << ", p50 " << q[1] << ", p90 " << q[2] << ", p99 " << q[3] << ", max "
      << q[4] << ", mean " << q[5] << "\n";
    env.out << o.str();
  }
  if (refused > 0) {
    env.err << s.station << ": " << refused << " of " << n << " refused; the first: " << first_refusal << "\n";
    if (env.exit_code == 0) env.exit_code = 1;
  }
  return env.exit_code;
}

// The telemetry columns to show: all, or the named ones (each must be published).
bool pick_columns(Env& env, const Session& s, const std::string& list, std::vector<std::size_t>& idx) {
  const auto& cols = s.dir.telemetry;
  if (cols.empty()) {
    env.err << "error: station '" << s.station << "' publishes no telemetry (its dds.telemetry.signals is empty)\n";
    env.exit_code = 2;
    return false;
  }
  if (list.empty()) {
    for (std::size_t i = 0; i < cols.size(); ++i) idx.push_back(i);
    return true;
  }
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    auto it = std::find(cols.begin(), cols.end(), name);
    if (it == cols.end()) {
      const std::string sug = closest_match(name, cols);
      env.err << "error: --signals: station '" << s.station << "' does not publish '" << name << "'"
              << (sug.empty() ? "" : "; did you mean '" + sug + "'?") << " (published: " << quoted_list(cols, " and ") << ")\n";
      env.exit_code = 2;
      return false;
    }
    idx.push_back(static_cast<std::size_t>(it - cols.begin()));
  }
  return true;
}

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

int do_monitor(Env& env, const MonitorOpts& o) {
  auto s = open_session(env, o.t);
  if (!s) return env.exit_code;
  std::vector<std::size_t> idx;
  if (!pick_columns(env, *s, o.signals, idx)) return env.exit_code;
  const std::size_t width = s->dir.telemetry.size();
  signal(SIGINT, on_interrupt);
  g_interrupted.store(false);
  const bool tty = !o.json && !o.once && &env.out == &std::cout && isatty(STDOUT_FILENO);
  for (;;) {
    dds::TelemetryBatch b;
    if (!s->ep->next_telemetry(s->station, b, s->timeout)) {
      if (g_interrupted.load()) break;
      env.err << "error: no telemetry from station '" << s->station << "' within " << o.t.timeout << "\n";
      env.exit_code = 2;
      break;
    }
    if (b.count <= 0 || b.values.size() != static_cast<std::size_t>(b.count) * width) continue;
    const std::size_t last = static_cast<std::size_t>(b.count - 1);
    dds::StatsInfo st;
    const bool have_stats = s->ep->latest_stats(s->station, st);
    dds::FaultInfo f;
    const bool have_fault = s->ep->latest_fault(s->station, f);
    if (o.json) {
      nlohmann::ordered_json j;
      j["station"] = s->station;
      j["generation"] = b.generation;
      j["tick"] = b.tick[last];
      j["t"] = b.t[last];
      nlohmann::ordered_json v = nlohmann::ordered_json::object();
      for (auto i : idx) {
        const double x = b.values[last * width + i];
        v[s->dir.telemetry[i]] = std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
      }
      j["values"] = v;
      j["dropped"] = b.dropped;
      if (have_stats)
        j["stats"] = {{"scans", st.scans}, {"overruns", st.overruns}, {"latency_p99_ns", st.latency.p99_ns},
                      {"scan_p99_ns", st.scan.p99_ns}};
      if (have_fault) j["fault"] = {{"active", f.active}, {"count", f.count}, {"message", f.message}};
      env.out << j.dump() << "\n" << std::flush;
    } else {
      if (tty) env.out << "\x1b[H\x1b[2J";
      env.out << s->station << " (" << s->dir.diagram << ", generation " << b.generation << ")  t = " << fmt_num(b.t[last])
              << " s, scan " << b.tick[last];
      if (have_stats)
        env.out << ", " << st.scans << " scans, " << st.overruns << " overruns, latency p99 "
                << fmt_num(std::round(st.latency.p99_ns / 100) / 10) << " us";
      env.out << "\n";
      if (have_fault && f.active) env.out << "  FAULT: " << f.message << "\n";
      for (auto i : idx) env.out << "  " << s->dir.telemetry[i] << " = " << fmt_num(b.values[last * width + i]) << "\n";
      env.out << std::flush;
    }
    if (o.once || g_interrupted.load()) break;
  }
  signal(SIGINT, SIG_DFL);
  return env.exit_code;
}

int do_record(Env& env, const RecordOpts& o) {
  double dur = 0;
  std::string err;
  if (!parse_quantity(o.duration, "s", dur, err) || !(dur > 0) || dur > 1e7) {
    env.err << "error: --duration: " << (err.empty() ? "'" + o.duration + "' is not a positive duration" : err) << "\n";
    return env.exit_code = 2;
  }
  auto s = open_session(env, o.t);
  if (!s) return env.exit_code;
  std::vector<std::size_t> idx;
  if (!pick_columns(env, *s, o.signals, idx)) return env.exit_code;
  const std::size_t width = s->dir.telemetry.size();
  // The same CSV as plcrt sim --trace: "t,<signals>", shortest round-trip numbers.
  std::string csv = "t";
  for (auto i : idx) csv += "," + s->dir.telemetry[i];
  csv += "\n";
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                          std::chrono::duration<double>(dur));
  std::uint64_t rows = 0, lost = 0, last_seq = 0, dropped0 = 0, dropped1 = 0;
  while (std::chrono::steady_clock::now() < end) {
    dds::TelemetryBatch b;
    const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (!s->ep->next_telemetry(s->station, b, std::min(left, s->timeout))) {
      if (std::chrono::steady_clock::now() < end) {
        env.err << "error: no telemetry from station '" << s->station << "' within " << o.t.timeout << "\n";
        return env.exit_code = 2;
      }
      break;
    }
    if (b.count <= 0 || b.values.size() != static_cast<std::size_t>(b.count) * width) continue;
    if (last_seq > 0 && b.seq > last_seq + 1) lost += b.seq - last_seq - 1;
    if (last_seq == 0) dropped0 = b.dropped;
    dropped1 = b.dropped;
    last_seq = b.seq;
    for (std::size_t r = 0; r < static_cast<std::size_t>(b.count); ++r) {
      csv += fmt_num(b.t[r]);
      for (auto i : idx) csv += "," + fmt_num(b.values[r * width + i]);
      csv += "\n";
      ++rows;
    }
  }
  if (!write_file(env, o.out, csv)) return env.exit_code;
  env.out << o.out << ": " << rows << " rows of " << idx.size() << " signals from station '" << s->station << "'";
  if (lost > 0)
    env.out << "; " << lost << " telemetry samples lost on the way (best effort: they are not resent), "
            << "their rows are missing";
  if (dropped1 > dropped0)
    env.out << "; the runtime's snapshot ring dropped " << dropped1 - dropped0 << " snapshots (its service thread fell behind)";
  env.out << "\n";
  return env.exit_code;
}

#else

std::unique_ptr<int> no_dds(Env& env) {
  env.err << "error: this plcrt was built without DDS (-DPLCRT_WITH_DDS=OFF)\n";
  env.exit_code = 2;
  return nullptr;
}

#endif

}  // namespace

void add_dds_commands(CLI::App& app, Env& env) {
  const char* group = "Remote (DDS)";
  // monitor
  {
    auto* c = app.add_subcommand("monitor", "Watch a running station's telemetry, statistics and fault state (DDS)")->group(group);
    auto o = std::make_shared<MonitorOpts>();
    add_target_options(c, o->t);
    c->add_option("--signals", o->signals, "comma-separated telemetry signals (default: every published one)");
    c->add_flag("--once", o->once, "print one update and exit");
    c->add_flag("--json", o->json, "one JSON object per update");
#if PLCRT_WITH_DDS
    c->callback([&env, o] { do_monitor(env, *o); });
#else
    c->callback([&env] { no_dds(env); });
#endif
  }
  // set / force
  for (const bool force : {false, true}) {
    auto* c = app.add_subcommand(force ? "force" : "set",
                                 force ? "Force a signal of a running station: NAME=VALUE (only those its dds.forcible lists)"
                                       : "Set tunable parameters of a running station: block.param=VALUE (only those its "
                                         "dds.writable lists)")
                  ->group(group);
    auto t = std::make_shared<Target>();
    auto a = std::make_shared<std::vector<std::string>>();
    add_target_options(c, *t);
    c->add_option("assignments", *a, force ? "signal=value (a number, optional unit)" : "block.param=value (diagram syntax)")
        ->required();
    // set --repeat N [--json]: the command round trip, measured (tools/bench_dds.sh).
    auto rep = std::make_shared<int>(0);
    auto rep_json = std::make_shared<bool>(false);
    if (!force) {
      auto* ro = c->add_option("--repeat", *rep, "send the one assignment N times, each after the last one's reply, and print "
                                                 "the round trip's min, p50, p90, p99 and max in us (after one warm-up command)")
                     ->check(CLI::Validator(
                         [](std::string& v) {
                           const bool digits = !v.empty() && v.size() <= 7 && v.find_first_not_of("0123456789") == std::string::npos;
                           if (digits && std::stoi(v) >= 1 && std::stoi(v) <= 1000000) return std::string();
                           return "expected a whole number of commands from 1 to 1000000; found '" + v + "'";
                         },
                         "N", "repeat count"));
      c->add_flag("--json", *rep_json, "with --repeat: the summary as one JSON line")->needs(ro);
    }
#if PLCRT_WITH_DDS
    c->callback([&env, t, a, force, rep, rep_json] {
      if (*rep > 0) {
        std::string name, value;
        if (a->size() != 1) {
          env.err << "error: --repeat sends one assignment; found " << a->size() << "\n";
          env.exit_code = 2;
          return;
        }
        if (!split_assignment(env, a->front(), name, value)) return;
        auto s = open_session(env, *t);
        if (s) do_set_repeat(env, *s, name, value, *rep, *rep_json);
        return;
      }
      auto s = open_session(env, *t);
      if (!s) return;
      for (const auto& x : *a) {
        std::string name, value;
        if (!split_assignment(env, x, name, value)) return;
        send(env, *s, force ? dds::CommandKind::Force : dds::CommandKind::Set, name, value, (force ? "force " : "set ") + name);
      }
    });
#else
    c->callback([&env] { no_dds(env); });
#endif
  }
  // unforce
  {
    auto* c = app.add_subcommand("unforce", "Release forced signals of a running station")->group(group);
    auto t = std::make_shared<Target>();
    auto a = std::make_shared<std::vector<std::string>>();
    add_target_options(c, *t);
    c->add_option("signals", *a, "signal names")->required();
#if PLCRT_WITH_DDS
    c->callback([&env, t, a] {
      auto s = open_session(env, *t);
      if (!s) return;
      for (const auto& n : *a) send(env, *s, dds::CommandKind::Unforce, n, "", "unforce " + n);
    });
#else
    c->callback([&env] { no_dds(env); });
#endif
  }
  // ack / reload
  for (const bool reload : {false, true}) {
    auto* c = app.add_subcommand(reload ? "reload" : "ack",
                                 reload ? "Online change of a running station: it reads its station and diagram files again"
                                        : "Acknowledge a running station's latched fault")
                  ->group(group);
    auto t = std::make_shared<Target>();
    add_target_options(c, *t);
#if PLCRT_WITH_DDS
    c->callback([&env, t, reload] {
      auto s = open_session(env, *t);
      if (!s) return;
      send(env, *s, reload ? dds::CommandKind::Reload : dds::CommandKind::Ack, "", "", reload ? "reload" : "ack");
    });
#else
    c->callback([&env] { no_dds(env); });
#endif
  }
  // record
  {
    auto* c = app.add_subcommand("record", "Record a running station's telemetry to CSV (the format of plcrt sim --trace)")
                  ->group(group);
    auto o = std::make_shared<RecordOpts>();
    add_target_options(c, o->t);
    c->add_option("--signals", o->signals, "comma-separated telemetry signals (default: every published one)");
    c->add_option("-o,--output", o->out, "CSV file")->required();
    c->add_option("--duration", o->duration, "how long to record, e.g. '2 s'")->required();
#if PLCRT_WITH_DDS
    c->callback([&env, o] { do_record(env, *o); });
#else
    c->callback([&env] { no_dds(env); });
#endif
  }
}

}  // namespace plcrt::cli
