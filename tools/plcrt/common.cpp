#include "common.hpp"

#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <ostream>

#include "plcrt/diagrams/station.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/units.hpp"
#if PLCRT_WITH_DDS
#include "plcrt/dds/modules.hpp"
#endif

namespace plcrt::cli {
namespace fs = std::filesystem;

namespace {

// Temporary files to remove when a signal ends the process. The handler may only call
// async-signal-safe functions (POSIX.1-2017 2.4.3): unlink, signal, raise; so the paths live in
// fixed buffers, claimed and released with atomics.
constexpr int kTempSlots = 16;
struct TempSlot {
  std::atomic<bool> used{false};
  std::atomic<bool> armed{false};
  char path[4096] = {};
};
std::array<TempSlot, kTempSlots> g_temps;
std::atomic<int> g_armed_count{0};
const int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
struct sigaction g_previous[4];

void remove_temps_and_reraise(int sig) {
  for (auto& s : g_temps)
    if (s.armed.load()) ::unlink(s.path);
  // Restore the disposition that was there before, then let the signal do what it would have.
  for (std::size_t i = 0; i < 4; ++i)
    if (kCleanupSignals[i] == sig) ::sigaction(sig, &g_previous[i], nullptr);
  ::raise(sig);
}

int arm_temp(const std::string& path) {
  if (path.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    bool expected = false;
    if (!g_temps[static_cast<std::size_t>(i)].used.compare_exchange_strong(expected, true)) continue;
    auto& s = g_temps[static_cast<std::size_t>(i)];
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.armed.store(true);
    if (g_armed_count.fetch_add(1) == 0) {
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_reraise;
      sigemptyset(&sa.sa_mask);
      for (std::size_t k = 0; k < 4; ++k) {
        // A signal the caller ignores (nohup) stays ignored.
        struct sigaction old {};
        ::sigaction(kCleanupSignals[k], nullptr, &old);
        g_previous[k] = old;
        if (old.sa_handler != SIG_IGN) ::sigaction(kCleanupSignals[k], &sa, nullptr);
      }
    }
    return i;
  }
  return -1;
}

void disarm_temp(int slot) {
  if (slot < 0) return;
  auto& s = g_temps[static_cast<std::size_t>(slot)];
  s.armed.store(false);
  s.used.store(false);
  if (g_armed_count.fetch_sub(1) == 1)
    for (std::size_t k = 0; k < 4; ++k) {
      struct sigaction cur {};
      ::sigaction(kCleanupSignals[k], nullptr, &cur);
      if (cur.sa_handler == remove_temps_and_reraise) ::sigaction(kCleanupSignals[k], &g_previous[k], nullptr);
    }
}

void make_parent_dir(const fs::path& p) {
  std::error_code ec;
  const fs::path parent = p.parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
}

}  // namespace

TempFileGuard::TempFileGuard(const std::string& path) : path_(path), slot_(arm_temp(path)) {}

TempFileGuard::~TempFileGuard() {
  std::error_code ec;
  fs::remove(path_, ec);
  disarm_temp(slot_);
}

OutputFile::~OutputFile() {
  if (out_.is_open()) out_.close();
  if (!tmp_.empty()) {
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  disarm_temp(slot_);
}

bool OutputFile::open(const std::string& path, std::string& error) {
  path_ = path;
  target_ = path;
  std::error_code ec;
  // Follow symbolic links (a chain of them too) to the file they name.
  fs::path t = path;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(t, ec)); ++hops) {
    fs::path link = fs::read_symlink(t, ec);
    if (ec) break;
    t = link.is_absolute() ? link : t.parent_path() / link;
  }
  target_ = t.string();
  const auto st = fs::status(t, ec);
  if (!ec && fs::exists(st) && fs::is_directory(st)) {
    error = "cannot write '" + path + "': it is a directory; expected a file name";
    return false;
  }
  if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
    // A device or FIFO: write through, never replace it.
    out_.open(target_, std::ios::binary | std::ios::out);
    if (!out_) {
      error = "cannot write '" + path + "': " + std::strerror(errno);
      return false;
    }
    return true;
  }
  make_parent_dir(t);
  tmp_ = target_ + ".tmp" + std::to_string(::getpid());
  slot_ = arm_temp(tmp_);
  out_.open(tmp_, std::ios::binary | std::ios::out | std::ios::trunc);
  if (!out_) {
    error = "cannot write '" + path + "': " + std::strerror(errno);
    std::error_code rc;
    fs::remove(tmp_, rc);
    tmp_.clear();
    return false;
  }
  return true;
}

bool OutputFile::commit(std::string& error) {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) {
    error = "writing '" + path_ + "' failed (disk full?)";
    return false;
  }
  if (tmp_.empty()) return true;
  // Keep the mode of a file being replaced (rename would carry the temporary's).
  struct stat old {};
  if (::stat(target_.c_str(), &old) == 0) ::chmod(tmp_.c_str(), old.st_mode & 07777);
  std::error_code ec;
  fs::rename(tmp_, target_, ec);
  if (ec) {
    error = "cannot write '" + path_ + "': " + ec.message();
    return false;
  }
  tmp_.clear();
  disarm_temp(slot_);
  slot_ = -1;
  return true;
}

bool write_output(Env& env, const std::string& path, const std::string& text) {
  OutputFile f;
  std::string err;
  if (!f.open(path, err)) {
    env.err << "error: " << err << "\n";
    env.exit_code = 2;
    return false;
  }
  f.stream() << text;
  if (!f.commit(err)) {
    env.err << "error: " << err << "\n";
    env.exit_code = 2;
    return false;
  }
  return true;
}

bool parse_run_length(const std::string& flag, const std::string& text, double period, std::int64_t& scans,
                      std::string& error) {
  double d = 0;
  std::string err;
  if (!parse_quantity(text, "s", d, err)) {
    error = flag + " '" + clip_text(text, 40) + "': " + err;
    return false;
  }
  if (!(d > 0)) {
    error = flag + " " + text + ": a run length must be positive (e.g. '2 s')";
    return false;
  }
  if (!whole_scans(d, period, kMaxRunScans, scans, err)) {
    error = flag + " " + err;
    return false;
  }
  if (scans < 1) {
    error = flag + " " + text + " is shorter than one scan (" + format_seconds(period) + ")";
    return false;
  }
  return true;
}

const IoRegistry& standard_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    register_standard_io(x);
#if PLCRT_WITH_DDS
    dds::register_dds_modules(x);  // dds.publish, dds.subscribe
#else
    for (const char* t : {"dds.publish", "dds.subscribe"})
      x.add_missing(t, "this plcrt is built without Cyclone DDS (-DPLCRT_WITH_DDS=OFF); distributed diagrams need it");
#endif
    return x;
  }();
  return r;
}

void print_module_counters(Env& env, const std::vector<IoModule*>& modules) {
  for (const auto* m : modules)
    for (const auto& [k, v] : m->counters()) env.out << "  " << m->name() << ": " << k << ": " << v << "\n";
}

void print_diagnostics(Env& env, const Diagnostics& diag) {
  if (!diag.items().empty()) env.err << diag.str();
}

std::unique_ptr<Diagram> load_and_compile(Env& env, const std::string& path, const std::vector<std::string>& sets,
                                          DiagramDoc& doc, Node* root) {
  Diagnostics diag;
  std::unique_ptr<Diagram> d;
  // A station file (*.station.yaml) stands for its diagram with the station's module bindings
  // and overrides, so `sim`, `graph` and `inspect` see what `run` would run.
  StationSpec st;
  const bool station = is_station_file(path);
  bool loaded = false;
  if (station) loaded = load_station(path, st, diag) && load_diagram(st.diagram, env.registry, doc, diag) && apply_station_io(st, doc.spec, diag);
  else loaded = root ? load_diagram_node(*root, path, env.registry, doc, diag) : load_diagram(path, env.registry, doc, diag);
  if (root) *root = Node();
  if (loaded) {
    std::vector<std::pair<std::string, Node>> ov;
    if (station) ov = st.sets;
    int i = 0;
    for (const auto& s : sets) {
      // Every message about an override names the argument it came from, not a line of the
      // diagram: "--set #2 (pid.kp=x)". Long arguments are cut so a message stays one line.
      std::string shown = s.size() > 60 ? s.substr(0, 57) + "..." : s;
      auto file = std::make_shared<const std::string>("--set #" + std::to_string(++i) + " (" + shown + ")");
      std::pair<std::string, Node> o;
      if (parse_override(s, SourceMark{file, 0, 0}, o, diag)) ov.push_back(std::move(o));
    }
    if (!diag.has_errors() && apply_overrides(doc.spec, ov, diag)) d = build_diagram(doc, env.registry, &standard_io(), diag);
  }
  print_diagnostics(env, diag);
  if (!d || diag.has_errors()) {
    env.err << path << ": " << diag.error_count() << " error" << (diag.error_count() == 1 ? "" : "s") << "\n";
    env.exit_code = 2;
    return nullptr;
  }
  return d;
}

std::string tools_dir() {
  if (const char* e = std::getenv("PLCRT_TOOLS_DIR")) return e;
  return std::string(PLCRT_SOURCE_DIR_FOR_DOCS) + "/tools";
}

}  // namespace plcrt::cli
