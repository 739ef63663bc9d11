// plcrt sweep: one diagram run many times over a grid or a seeded Monte Carlo sample of its
// parameters, to see how its metrics hold up over a machine's uncertainty envelope.
//
// Every run is `plcrt sim` in a process of its own, forked from this one (J at a time): a run
// that faults, fails or crashes costs its own sample and is reported with its parameters, not
// the sweep. Samples are numbered and their values depend on the index alone (and the seed),
// never on which process finished first, so a sweep reruns to the same table bit for bit.
#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "cli.hpp"
#include "common.hpp"
#include "output.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::cli {
namespace sweep_impl {

namespace fs = std::filesystem;
using sjson = nlohmann::ordered_json;

// The most samples one sweep runs: a grid of 10^5 runs is hours of CPU already.
constexpr std::size_t kMaxSamples = 100000;

// One swept quantity: a parameter (--set-range, values in its SI unit) or a factor applied to
// the diagram's values of several parameters at once (--scale-range).
struct Range {
  std::string arg;                 // the option as given, for messages
  std::string flag;                // "--set-range #2" or "--scale-range #1"
  bool scale = false;
  std::vector<std::string> names;  // block.param (one for --set-range)
  std::string lo_text, hi_text;
  double lo = 0, hi = 0;           // SI value (set) or factor (scale)
  int points = 0;                  // grid points; 0 = the default
  bool integer = false;            // an Int parameter (--set-range only)
  std::string unit;                // SI unit of the values shown (set), "1" for a factor
  std::vector<double> base;        // the diagram's values of names (scale)
  std::string name;                // the label of a --scale-range (optional)
  std::vector<const ParamSpec*> specs;  // one per name
  std::vector<std::vector<double>> vectors;  // a vector's or matrix's values (row-major; else empty), one per name
  std::vector<int> cols;                     // a matrix's column count (else 0), one per name
  std::string label() const {
    if (!scale) return names[0];
    if (!name.empty()) return name;
    std::string s = "x(";
    for (std::size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
    return s + ")";
  }
};

struct Sample {
  int index = 0;                // 0 = the nominal run, 1.. the samples
  std::vector<double> values;   // one per range (empty for the nominal run)
  std::vector<std::string> sets;
  enum class Status { Ok, Faulted, Error, Crashed } status = Status::Ok;
  std::string message;          // the run's first error line, or the signal
  sjson metrics = sjson::object();
};

const char* status_name(Sample::Status s) {
  switch (s) {
    case Sample::Status::Ok: return "ok";
    case Sample::Status::Faulted: return "faulted";
    case Sample::Status::Error: return "error";
    case Sample::Status::Crashed: return "crashed";
  }
  return "?";
}

std::string num17(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string short_num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// NAME=LO:HI[:N]: false with a message completing "<flag> (<arg>): ".
bool parse_range_text(Range& r, std::string& error) {
  const auto eq = r.arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    error = "expected " + std::string(r.scale ? "NAME[,NAME...]=LO:HI[:N]" : "NAME=LO:HI[:N]") + ", e.g. " +
            (r.scale ? "robot.static_friction,robot.coulomb_friction=0.7:1.3" : "'robot.temperature=20 degC:35 degC:4'");
    return false;
  }
  std::string names = r.arg.substr(0, eq), rest = r.arg.substr(eq + 1);
  // --scale-range LABEL=NAMES=LO:HI: a short name for the factor in the tables.
  if (const auto eq2 = rest.find('='); r.scale && eq2 != std::string::npos) {
    r.name = trim(names);
    names = rest.substr(0, eq2);
    rest = rest.substr(eq2 + 1);
    if (r.name.empty() || r.name.find_first_of(",.:") != std::string::npos) {
      error = "the label '" + r.name + "' before the names must be a plain word (no ',', '.' or ':'), e.g. friction=a.p,b.q=0.7:1.3";
      return false;
    }
  }
  std::stringstream ns(names);
  for (std::string n; std::getline(ns, n, ',');) {
    n = trim(n);
    if (n.empty() || n.find('.') == std::string::npos || n.back() == '.' || n.front() == '.') {
      error = "'" + n + "' is not a parameter name; expected block.param, e.g. robot.temperature";
      return false;
    }
    r.names.push_back(n);
  }
  if (!r.scale && r.names.size() != 1) {
    error = "--set-range takes one parameter; to vary several together by one factor use --scale-range";
    return false;
  }
  std::vector<std::string> parts;
  std::stringstream rs(rest);
  for (std::string p; std::getline(rs, p, ':');) parts.push_back(trim(p));
  if (!rest.empty() && rest.back() == ':') parts.push_back("");
  if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty()) {
    error = "expected LO:HI or LO:HI:N after '=', found '" + rest + "'";
    return false;
  }
  r.lo_text = parts[0];
  r.hi_text = parts[1];
  if (parts.size() == 3) {
    const std::string& t = parts[2];
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0' || errno != 0 || n < 1 || n > static_cast<long>(kMaxSamples)) {
      error = "the point count '" + t + "' is not a whole number in [1, " + std::to_string(kMaxSamples) + "]";
      return false;
    }
    r.points = static_cast<int>(n);
  }
  return true;
}

// The compiled block (or module) and the declared spec of block.param; null when there is none.
const ParamSpec* find_param(const Env& env, const Diagram& d, const std::string& full, const CompiledBlock** out) {
  const auto dot = full.rfind('.');
  const std::string block = full.substr(0, dot), param = full.substr(dot + 1);
  for (const auto& cb : d.blocks()) {
    if (cb.name != block) continue;
    const std::vector<ParamSpec>* specs = nullptr;
    if (cb.module >= 0) {
      if (const auto* t = standard_io().find(cb.type)) specs = &t->params;
    } else if (const auto* t = env.registry.find(cb.type)) {
      specs = &t->params;
    }
    if (!specs || !cb.params.has(param)) return nullptr;
    for (const auto& s : *specs)
      if (s.name == param) {
        *out = &cb;
        return &s;
      }
  }
  return nullptr;
}

// Why block.param names nothing: no such block (with the closest block name) or no such
// parameter of it (with the closest parameter and the block's type).
std::string missing_param(const Diagram& d, const std::string& full) {
  const auto dot = full.rfind('.');
  const std::string block = full.substr(0, dot), param = full.substr(dot + 1);
  std::vector<std::string> blocks;
  for (const auto& cb : d.blocks()) {
    if (cb.name != block) {
      blocks.push_back(cb.name);
      continue;
    }
    std::vector<std::string> names;
    for (const auto& [k, v] : cb.params.values()) names.push_back(k);
    const std::string near = closest_match(param, names);
    return "'" + cb.name + "' (" + cb.type + ") has no parameter '" + param + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?") +
           " (plcrt inspect lists them)";
  }
  const std::string near = closest_match(block, blocks);
  return "no block or module named '" + block + "' in the diagram" + (near.empty() ? "" : "; did you mean '" + near + "'?");
}

// The value text of range r at v for its k-th parameter (what the sample's --set gets).
std::string value_text(const Range& r, std::size_t k, double v) {
  const std::vector<double>& vec = r.vectors[k];
  if (!vec.empty()) {
    auto elem = [&](std::size_t i) { return num17(r.scale ? vec[i] * v : v); };
    if (const int nc = r.cols[k]; nc > 0) {  // a matrix: [[row], [row], ...]
      std::string t = "[";
      for (std::size_t i = 0; i < vec.size(); ++i) {
        const bool first = i % static_cast<std::size_t>(nc) == 0, last = (i + 1) % static_cast<std::size_t>(nc) == 0;
        t += (first ? (i ? ", [" : "[") : ", ") + elem(i) + (last ? "]" : "");
      }
      return t + "]";
    }
    std::string t = "[";
    for (std::size_t i = 0; i < vec.size(); ++i) t += (i ? ", " : "") + elem(i);
    return t + "]";
  }
  if (r.scale) return num17(r.base[k] * v);
  if (r.integer) return std::to_string(static_cast<long long>(std::llround(v)));
  return num17(v);  // a plain number is SI, in the parameter's pressure convention
}

// Grid value i of n over [lo, hi], the ends exact.
double grid_value(const Range& r, int i, int n) {
  if (n == 1) return r.lo;
  if (i == n - 1) return r.hi;
  const double v = r.lo + (r.hi - r.lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  return r.integer ? std::round(v) : v;
}

int default_points(const Range& r) {
  if (r.lo == r.hi) return 1;
  if (r.integer) return static_cast<int>(r.hi - r.lo) + 1;
  return 3;
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The first line that says what went wrong ("error: ...", a diagnostic), else the first line.
std::string first_error_line(const std::string& text) {
  std::stringstream s(text);
  std::string first;
  for (std::string line; std::getline(s, line);) {
    if (line.empty()) continue;
    if (first.empty()) first = line;
    if (line.find("error") != std::string::npos || line.find("fault") != std::string::npos) return line;
  }
  return first;
}

struct Options {
  std::string file, duration, json, csv;
  std::vector<std::string> sets, set_ranges, scale_ranges, worst_low;
  long samples = 0;
  unsigned long long seed = 1;
  int jobs = 0;
  bool quiet = false;
  bool markdown = false;
};

// Runs sample s in a child process: `plcrt sim` in-process there, its metrics written to a
// file in `dir`. Returns the child's pid, or -1 (errno) when fork failed.
pid_t start_sample(const Options& o, const Sample& s, const std::string& dir) {
  std::vector<std::string> args{"sim", o.file, "-q", "--metrics-json", dir + "/" + std::to_string(s.index) + ".json"};
  if (!o.duration.empty()) args.insert(args.end(), {"--duration", o.duration});
  for (const auto& x : s.sets) args.insert(args.end(), {"--set", x});
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // The child: nothing of the parent's output is written twice (both flushed above); its own
  // output goes to a file the parent reads. _exit: no atexit handler or static destructor of
  // the parent's runs in the copy.
  std::ostringstream out, err;
  int rc = 2;
  try {
    rc = run_cli(args, out, err);
  } catch (...) {
    err << "error: internal: exception in the sample's run\n";
  }
  const std::string e = err.str() + out.str();
  const std::string path = dir + "/" + std::to_string(s.index) + ".err";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd >= 0) {
    std::size_t off = 0;
    while (off < e.size()) {
      const ssize_t w = ::write(fd, e.data() + off, e.size() - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::close(fd);
  }
  _exit(rc);
}

void collect(Sample& s, int status, const std::string& dir) {
  const std::string base = dir + "/" + std::to_string(s.index);
  const std::string err = read_text(base + ".err");
  if (WIFSIGNALED(status)) {
    s.status = Sample::Status::Crashed;
    s.message = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  } else {
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 2;
    s.status = rc == 0 ? Sample::Status::Ok : rc == 1 ? Sample::Status::Faulted : Sample::Status::Error;
    if (rc != 0) s.message = first_error_line(err);
  }
  std::error_code ec;
  if (fs::exists(base + ".json", ec)) {
    try {
      s.metrics = sjson::parse(read_text(base + ".json"));
    } catch (const std::exception&) {
      s.metrics = sjson::object();
    }
  }
  fs::remove(base + ".json", ec);
  fs::remove(base + ".err", ec);
}

// Runs every sample, at most `jobs` at a time. False when a process could not be started.
bool run_all(Env& env, const Options& o, std::vector<Sample>& samples, int jobs, const std::string& dir) {
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  const bool progress = env.err_is_tty && !o.quiet;
  while (done < samples.size()) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < samples.size()) {
      const pid_t pid = start_sample(o, samples[next], dir);
      if (pid < 0) {
        env.err << "error: cannot start a process for sample " << samples[next].index << ": " << std::strerror(errno) << "\n";
        for (const auto& [p, i] : running) waitpid(p, nullptr, 0);
        return false;
      }
      running[pid] = next++;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      env.err << "error: waiting for the sample processes: " << std::strerror(errno) << "\n";
      return false;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    collect(samples[it->second], status, dir);
    running.erase(it);
    ++done;
    if (progress) env.err << "\r  " << done << "/" << samples.size() << " runs" << std::flush;
  }
  if (progress) env.err << "\r" << std::string(40, ' ') << "\r";
  return true;
}

// A metric's value for ordering: null (a settling time never reached, an empty window) is the
// worst a metric can be.
double order_value(const sjson& v, bool low_is_worst) {
  if (v.is_number()) return v.get<double>();
  return low_is_worst ? -INFINITY : INFINITY;
}

int do_sweep(Env& env, const Options& o) {
  // 1. The ranges, as written.
  std::vector<Range> ranges;
  bool bad = false;
  auto add = [&](const std::vector<std::string>& args, bool scale) {
    int k = 0;
    for (const auto& a : args) {
      Range r;
      r.arg = a;
      r.scale = scale;
      r.flag = std::string(scale ? "--scale-range" : "--set-range") + " #" + std::to_string(++k);
      std::string why;
      if (!parse_range_text(r, why)) {
        env.err << "error: " << r.flag << " (" << a << "): " << why << "\n";
        bad = true;
        continue;
      }
      ranges.push_back(std::move(r));
    }
  };
  add(o.set_ranges, false);
  add(o.scale_ranges, true);
  if (bad) return env.exit_code = 2;
  if (ranges.empty()) {
    env.err << "error: nothing to sweep: give at least one --set-range NAME=LO:HI[:N] or --scale-range NAMES=LO:HI[:N]\n";
    return env.exit_code = 2;
  }
  if (o.samples < 0 || static_cast<std::size_t>(o.samples) > kMaxSamples) {
    env.err << "error: --samples " << o.samples << ": expected a count in [1, " << kMaxSamples << "]\n";
    return env.exit_code = 2;
  }
  if (o.jobs < 0) {
    env.err << "error: --jobs " << o.jobs << ": expected at least 1 (default: the CPUs this process may use)\n";
    return env.exit_code = 2;
  }
  // 2. The diagram with the fixed overrides: what every sample starts from, and where the
  // parameters, their units and (for --scale-range) their values are looked up.
  DiagramDoc doc;
  auto d = load_and_compile(env, o.file, o.sets, doc);
  if (!d) return 2;
  for (auto& r : ranges) {
    for (const auto& n : r.names) {
      const CompiledBlock* cb = nullptr;
      const ParamSpec* spec = find_param(env, *d, n, &cb);
      if (!spec) {
        env.err << "error: " << r.flag << " (" << r.arg << "): " << missing_param(*d, n) << "\n";
        bad = true;
        break;
      }
      // A real, an integer (--set-range), or a vector: element-wise under --scale-range, and of
      // one element under --set-range (math.constant's value).
      // A real, an integer (--set-range), a vector or a matrix: element-wise under
      // --scale-range, and of one element under --set-range (math.constant's value, a gain k).
      const ParamValue& pv = cb->params.get(spec->name);
      const bool vec = spec->kind == ParamKind::Vector, mat = spec->kind == ParamKind::Matrix;
      const std::vector<double>& elems = mat ? pv.mat().data : pv.vec();
      const bool ok = spec->kind == ParamKind::Real || (spec->kind == ParamKind::Int && !r.scale) ||
                      ((vec || mat) && (r.scale || elems.size() == 1));
      if (!ok) {
        env.err << "error: " << r.flag << " (" << r.arg << "): '" << n << "' is "
                << (spec->kind == ParamKind::Int ? "an integer parameter; a factor scales real values only"
                    : vec || mat ? std::string(mat ? "a matrix" : "a vector") + " of " + std::to_string(elems.size()) +
                                       " elements; --set-range takes one number (--scale-range scales every element)"
                          : "not a number parameter; expected a real or an integer one")
                << "\n";
        bad = true;
        break;
      }
      r.specs.push_back(spec);
      r.vectors.push_back(vec || mat ? elems : std::vector<double>{});
      r.cols.push_back(mat ? pv.mat().cols : 0);
      if (r.scale) {
        r.base.push_back(vec || mat ? (elems.empty() ? 0.0 : elems[0]) : pv.real);
      } else {
        r.integer = spec->kind == ParamKind::Int;
        r.unit = spec->unit;
      }
    }
    if (bad) continue;
    std::string why;
    const std::string target = r.scale || r.integer ? "1" : r.unit;
    if (!parse_quantity(r.lo_text, target, r.lo, why) || !parse_quantity(r.hi_text, target, r.hi, why)) {
      env.err << "error: " << r.flag << " (" << r.arg << "): " << why << "\n";
      bad = true;
      continue;
    }
    if (r.integer && (r.lo != std::round(r.lo) || r.hi != std::round(r.hi))) {
      env.err << "error: " << r.flag << " (" << r.arg << "): '" << r.names[0] << "' is an integer parameter; expected whole numbers for LO and HI\n";
      bad = true;
      continue;
    }
    if (!(r.lo <= r.hi)) {
      env.err << "error: " << r.flag << " (" << r.arg << "): LO (" << r.lo_text << ") is above HI (" << r.hi_text << "); expected LO <= HI\n";
      bad = true;
      continue;
    }
    if (r.scale && r.lo < 0) {
      env.err << "error: " << r.flag << " (" << r.arg << "): the factor " << r.lo_text << " is negative; expected factors >= 0\n";
      bad = true;
      continue;
    }
    // The declared bounds hold at both ends, so at every value between them.
    for (std::size_t j = 0; j < r.specs.size() && !bad; ++j) {
      const ParamSpec& sp = *r.specs[j];
      const std::vector<double> elems = r.vectors[j].empty() ? std::vector<double>{r.scale ? r.base[j] : 1.0} : r.vectors[j];
      for (double x : elems) {
        const double e1 = r.scale ? x * r.lo : r.lo, e2 = r.scale ? x * r.hi : r.hi;
        const double a = std::min(e1, e2), b = std::max(e1, e2);
        const std::string what = "'" + r.names[j] + "' " + (r.scale ? "scaled to " : "from ") + short_num(a) + " .. " + short_num(b) +
                                 (sp.unit.empty() || sp.unit == "1" || sp.unit == kSignalUnit ? "" : " " + sp.unit);
        if (sp.min && (a < *sp.min || (sp.min_exclusive && a == *sp.min))) {
          env.err << "error: " << r.flag << " (" << r.arg << "): " << what << " goes below the parameter's lower bound ("
                  << (sp.min_exclusive ? "> " : ">= ") << short_num(*sp.min) << ")\n";
          bad = true;
        } else if (sp.max && b > *sp.max) {
          env.err << "error: " << r.flag << " (" << r.arg << "): " << what << " goes above the parameter's upper bound (<= "
                  << short_num(*sp.max) << ")\n";
          bad = true;
        }
        if (bad) break;
      }
    }
    if (bad) continue;
    if (o.samples > 0 && r.points > 0) {
      env.err << "error: " << r.flag << " (" << r.arg << "): ':" << r.points << "' is the grid's point count; with --samples the values are drawn at random, so leave it out\n";
      bad = true;
      continue;
    }
    if (r.points > 1 && r.lo == r.hi) {
      env.err << "error: " << r.flag << " (" << r.arg << "): " << r.points << " points in an empty range; expected LO < HI\n";
      bad = true;
    }
  }
  if (bad) return env.exit_code = 2;
  // 3. The samples: values by index (and seed) only.
  std::vector<Sample> samples;
  Sample nominal;
  nominal.index = 0;
  nominal.sets = o.sets;
  samples.push_back(nominal);
  std::size_t count = 1;
  std::vector<int> points;
  if (o.samples == 0) {
    for (const auto& r : ranges) {
      points.push_back(r.points > 0 ? r.points : default_points(r));
      count *= static_cast<std::size_t>(points.back());
      if (count > kMaxSamples) {
        env.err << "error: the grid has more than " << kMaxSamples << " points; use fewer points or --samples N\n";
        return env.exit_code = 2;
      }
    }
  } else {
    count = static_cast<std::size_t>(o.samples);
  }
  // Monte Carlo draws: 53 random bits of mt19937_64 per value, sample-major then range-major,
  // mapped by hand (std::uniform_real_distribution's mapping is the library's to choose, which
  // would make a seed's samples differ between standard libraries).
  std::mt19937_64 rng(o.seed);
  for (std::size_t i = 0; i < count; ++i) {
    Sample s;
    s.index = static_cast<int>(i + 1);
    std::size_t rest = i;
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      const Range& r = ranges[k];
      double v;
      if (o.samples == 0) {
        const int n = points[k];
        v = grid_value(r, static_cast<int>(rest % static_cast<std::size_t>(n)), n);
        rest /= static_cast<std::size_t>(n);
      } else {
        const double u = static_cast<double>(rng() >> 11) * 0x1p-53;  // [0, 1)
        if (r.integer) v = std::min(r.hi, r.lo + std::floor(u * (r.hi - r.lo + 1.0)));
        else v = r.lo + (r.hi - r.lo) * u;
      }
      s.values.push_back(v);
    }
    s.sets = o.sets;
    for (std::size_t k = 0; k < ranges.size(); ++k)
      for (std::size_t j = 0; j < ranges[k].names.size(); ++j) s.sets.push_back(ranges[k].names[j] + "=" + value_text(ranges[k], j, s.values[k]));
    samples.push_back(std::move(s));
  }
  // 4. Run them.
  std::string dir_tmpl = (fs::temp_directory_path() / "plcrt-sweep-XXXXXX").string();
  if (!mkdtemp(dir_tmpl.data())) {
    env.err << "error: cannot create a directory for the runs' results in " << fs::temp_directory_path().string() << ": "
            << std::strerror(errno) << "\n";
    return env.exit_code = 2;
  }
  const std::string dir = dir_tmpl;
  const int jobs = o.jobs > 0 ? o.jobs : available_cpus();
  const auto t0 = std::chrono::steady_clock::now();
  const bool ran = run_all(env, o, samples, jobs, dir);
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (!ran) return env.exit_code = 2;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A nominal run that does not even start (bad input the fixed overrides caused, caught by the
  // compile above, or a module that cannot come up) makes every sample meaningless.
  if (samples[0].status == Sample::Status::Error) {
    env.err << "error: the nominal run of " << o.file << " failed: " << samples[0].message << "\n";
    return env.exit_code = 2;
  }
  // 5. Statistics over the samples that ran to the end.
  std::vector<std::string> metric_names;
  for (const auto& [k, v] : samples[0].metrics.items()) metric_names.push_back(k);
  struct Stat {
    std::string name;
    bool low_is_worst = false;
    int n = 0, nulls = 0;
    sjson median, worst, best;
    int worst_index = -1;
  };
  std::vector<Stat> stats;
  for (const auto& w : o.worst_low)
    if (std::find(metric_names.begin(), metric_names.end(), w) == metric_names.end()) {
      env.err << "error: --worst-low " << w << ": " << o.file << " has no metric of that name\n";
      return env.exit_code = 2;
    }
  int failed = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) failed += samples[i].status != Sample::Status::Ok;
  for (const auto& m : metric_names) {
    Stat st;
    st.name = m;
    st.low_is_worst = std::find(o.worst_low.begin(), o.worst_low.end(), m) != o.worst_low.end();
    std::vector<std::pair<double, int>> vals;  // ordered from best to worst
    for (std::size_t i = 1; i < samples.size(); ++i) {
      const auto& s = samples[i];
      if (s.status != Sample::Status::Ok || !s.metrics.contains(m)) continue;
      const double v = order_value(s.metrics[m], st.low_is_worst);
      st.nulls += !s.metrics[m].is_number();
      vals.emplace_back(st.low_is_worst ? -v : v, s.index);
    }
    st.n = static_cast<int>(vals.size());
    if (!vals.empty()) {
      // Stable: among equal values the lowest index is "the" worst sample.
      std::stable_sort(vals.begin(), vals.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      auto value_of = [&](int index) { return samples[static_cast<std::size_t>(index)].metrics[m]; };
      const auto worst_it = std::find_if(vals.begin(), vals.end(), [&](const auto& p) { return p.first == vals.back().first; });
      st.worst_index = worst_it->second;
      st.worst = value_of(st.worst_index);
      st.best = value_of(vals.front().second);
      // The median of the values (null as the worst): the middle one, or the mean of the two
      // middle ones when both are numbers.
      const std::size_t n = vals.size();
      const sjson a = value_of(vals[(n - 1) / 2].second), b = value_of(vals[n / 2].second);
      st.median = a.is_number() && b.is_number() ? sjson(0.5 * (a.get<double>() + b.get<double>())) : (n % 2 ? a : sjson(nullptr));
    }
    stats.push_back(std::move(st));
  }
  auto sample_params = [&](const Sample& s) {
    std::string t;
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      const Range& r = ranges[k];
      t += (k ? ", " : "") + r.label() + "=" + short_num(s.values[k]);
      if (!r.scale && !r.integer && r.unit != "1" && !r.unit.empty() && r.unit != kSignalUnit) t += " " + r.unit;
    }
    return t;
  };
  // 6. Report.
  const std::size_t n_samples = samples.size() - 1;
  if (!o.quiet) {
    env.out << "sweep " << o.file << ": " << n_samples << " sample" << (n_samples == 1 ? "" : "s");
    if (o.samples == 0) {
      env.out << " (grid";
      for (std::size_t k = 0; k < points.size(); ++k) env.out << (k ? " x " : " ") << points[k];
      env.out << ")";
    } else {
      env.out << " (Monte Carlo, seed " << o.seed << ")";
    }
    env.out << " and the nominal run, " << jobs << " job" << (jobs == 1 ? "" : "s") << ", " << short_num(std::round(wall * 100) / 100)
            << " s wall; " << n_samples - static_cast<std::size_t>(failed) << " ran to the end, " << failed << " did not\n";
    for (const auto& r : ranges) {
      env.out << "  " << r.label() << ": " << r.lo_text << " .. " << r.hi_text;
      if (r.scale) {
        env.out << " times the diagram's (";
        for (std::size_t j = 0; j < r.names.size(); ++j) env.out << (j ? ", " : "") << short_num(r.base[j]);
        env.out << ")";
      }
      env.out << "\n";
    }
    std::size_t w = 6;
    for (const auto& st : stats) w = std::max(w, st.name.size());
    char buf[512];
    std::snprintf(buf, sizeof buf, "  %-*s  %11s  %11s  %11s  %s\n", static_cast<int>(w), "metric", "nominal", "median", "worst",
                  "worst sample");
    env.out << (o.markdown ? std::string("\n| metric | nominal | median | worst | worst sample |\n|---|---|---|---|---|\n") : std::string(buf));
    for (const auto& st : stats) {
      const sjson& nv = samples[0].metrics.contains(st.name) ? samples[0].metrics[st.name] : sjson(nullptr);
      auto txt = [](const sjson& v) { return v.is_number() ? short_num(v.get<double>()) : std::string("null"); };
      std::string where = st.worst_index > 0 ? "#" + std::to_string(st.worst_index) + " " + sample_params(samples[static_cast<std::size_t>(st.worst_index)]) : "-";
      if (st.nulls > 0) where += "  (" + std::to_string(st.nulls) + " of " + std::to_string(st.n) + " null)";
      if (st.low_is_worst) where += "  (lowest is worst)";
      if (o.markdown) {
        env.out << "| " << st.name << " | " << txt(nv) << " | " << (st.n ? txt(st.median) : "-") << " | " << (st.n ? txt(st.worst) : "-")
                << " | " << where << " |\n";
        continue;
      }
      std::snprintf(buf, sizeof buf, "  %-*s  %11s  %11s  %11s  %s\n", static_cast<int>(w), st.name.c_str(), txt(nv).c_str(),
                    st.n ? txt(st.median).c_str() : "-", st.n ? txt(st.worst).c_str() : "-", where.c_str());
      env.out << buf;
    }
    if (samples[0].status != Sample::Status::Ok) env.out << "  the nominal run " << status_name(samples[0].status) << ": " << samples[0].message << "\n";
    int shown = 0;
    for (std::size_t i = 1; i < samples.size(); ++i) {
      const auto& s = samples[i];
      if (s.status == Sample::Status::Ok) continue;
      if (++shown > 10) {
        env.out << "  ... and " << failed - 10 << " more (all in --json / --csv)\n";
        break;
      }
      env.out << "  #" << s.index << " " << status_name(s.status) << " (" << sample_params(s) << "): " << s.message << "\n";
    }
  }
  if (!o.json.empty()) {
    sjson j;
    j["file"] = o.file;
    j["mode"] = o.samples == 0 ? "grid" : "monte_carlo";
    if (o.samples > 0) j["seed"] = o.seed;
    j["sets"] = o.sets;
    sjson pr = sjson::array();
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      const Range& r = ranges[k];
      sjson e = {{"name", r.label()}, {"kind", r.scale ? "scale" : "set"}, {"parameters", r.names}, {"lo", r.lo}, {"hi", r.hi},
                 {"unit", r.scale ? std::string("1") : r.unit}};
      if (o.samples == 0) e["points"] = points[k];
      if (r.scale) e["base"] = r.base;
      pr.push_back(e);
    }
    j["ranges"] = pr;
    auto sample_json = [&](const Sample& s) {
      sjson e = {{"index", s.index}, {"status", status_name(s.status)}};
      if (!s.message.empty()) e["message"] = s.message;
      sjson v = sjson::object();
      for (std::size_t k = 0; k < s.values.size(); ++k) v[ranges[k].label()] = s.values[k];
      e["values"] = v;
      e["sets"] = s.sets;
      e["metrics"] = s.metrics;
      return e;
    };
    j["nominal"] = sample_json(samples[0]);
    sjson sm = sjson::object();
    for (const auto& st : stats) {
      sjson e = {{"samples", st.n}, {"nulls", st.nulls}, {"worst_is", st.low_is_worst ? "lowest" : "highest"}};
      e["nominal"] = samples[0].metrics.contains(st.name) ? samples[0].metrics[st.name] : sjson(nullptr);
      e["median"] = st.n ? st.median : sjson(nullptr);
      e["best"] = st.n ? st.best : sjson(nullptr);
      e["worst"] = st.n ? st.worst : sjson(nullptr);
      if (st.worst_index > 0) e["worst_sample"] = st.worst_index;
      sm[st.name] = e;
    }
    j["summary"] = sm;
    sjson all = sjson::array();
    for (std::size_t i = 1; i < samples.size(); ++i) all.push_back(sample_json(samples[i]));
    j["samples"] = all;
    j["failed"] = failed;
    if (!write_file(env, o.json, j.dump(2) + "\n")) return 2;
  }
  if (!o.csv.empty()) {
    std::string t = "index,status";
    for (const auto& r : ranges) t += ",\"" + r.label() + "\"";
    for (const auto& m : metric_names) t += "," + m;
    t += "\n";
    for (const auto& s : samples) {
      t += std::to_string(s.index) + "," + status_name(s.status);
      for (std::size_t k = 0; k < ranges.size(); ++k) t += "," + (s.values.empty() ? std::string() : fmt_num(s.values[k]));
      for (const auto& m : metric_names) {
        const bool has = s.metrics.contains(m) && s.metrics[m].is_number();
        t += "," + (has ? fmt_num(s.metrics[m].get<double>()) : std::string());
      }
      t += "\n";
    }
    if (!write_file(env, o.csv, t)) return 2;
  }
  // Like `test`: 1 when a run did not end well (a fault, an error, a crash), for a CI to see.
  return env.exit_code = failed > 0 || samples[0].status != Sample::Status::Ok ? 1 : 0;
}

}  // namespace sweep_impl

void add_sweep_command(CLI::App& app, Env& env) {
  auto* c = app.add_subcommand(
      "sweep",
      "Run a diagram over a grid or a seeded Monte Carlo sample of its parameters (one process per run, in parallel); "
      "print each metric's nominal, median and worst value and the worst sample's parameters");
  auto o = std::make_shared<sweep_impl::Options>();
  c->add_option("file", o->file, "diagram or station file")->required();
  c->add_option("--set-range", o->set_ranges,
                "a parameter's range: block.param=LO:HI[:N], values with units like --set ('robot.temperature=20 degC:35 degC:4'); "
                "N grid points (default 3; an integer parameter: every value)");
  c->add_option("--scale-range", o->scale_ranges,
                "one factor on the diagram's values of several real, vector or matrix parameters: [LABEL=]a.p,b.q=LO:HI[:N] "
                "(e.g. friction=robot.static_friction,robot.coulomb_friction=0.7:1.3)");
  c->add_option("--samples", o->samples, "Monte Carlo: N samples drawn uniformly in the ranges (default: the grid)");
  c->add_option("--seed", o->seed, "seed of the Monte Carlo draws (default 1)");
  c->add_option("-j,--jobs", o->jobs, "runs at a time (default: the CPUs this process may use)");
  c->add_option("--set", o->sets, "a fixed override for every run: block.param=value (repeatable)");
  c->add_option("--duration", o->duration, "simulated time of each run (default: the diagram's)");
  c->add_option("--worst-low", o->worst_low, "a metric whose lowest value is its worst (default: the highest; repeatable)");
  c->add_option("--json", o->json, "write every sample (values, status, metrics) and the summary as JSON");
  c->add_option("--csv", o->csv, "write one row per run: index, status, the swept values, the metrics (index 0: nominal)");
  c->add_flag("--markdown", o->markdown, "print the table of metrics as Markdown (for docs)");
  c->add_flag("-q,--quiet", o->quiet, "print nothing but errors");
  c->callback([&env, o] { sweep_impl::do_sweep(env, *o); });
}

}  // namespace plcrt::cli
