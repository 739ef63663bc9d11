#include "plcrt/runtime/preflight.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/utsname.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace plcrt {
namespace {

namespace fs = std::filesystem;

// Capability numbers from linux/capability.h (stable kernel ABI).
constexpr int kCapIpcLock = 14;
constexpr int kCapSysNice = 23;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The value of a "Key:\tvalue" line of /proc/<pid>/status.
std::optional<std::string> status_field(const std::string& status, const std::string& key) {
  std::istringstream in(status);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return trim(line.substr(key.size() + 1));
  return std::nullopt;
}

bool has_capability(const std::optional<std::string>& status, int cap) {
  if (!status) return false;
  const auto eff = status_field(*status, "CapEff");
  if (!eff) return false;
  try {
    const unsigned long long mask = std::stoull(*eff, nullptr, 16);
    return (mask >> cap) & 1ULL;
  } catch (const std::exception&) {
    return false;
  }
}

std::string limit_text(const std::optional<std::uint64_t>& v) {
  return v ? std::to_string(*v) : std::string("unlimited");
}

std::string rlimit_text(const RlimitValue& r) {
  return "soft " + limit_text(r.soft) + ", hard " + limit_text(r.hard);
}

std::string error_text(int e) { return std::string(std::strerror(e)); }

// --- the real system calls -------------------------------------------------------------------

std::string real_uname_version() {
  utsname u{};
  if (uname(&u) != 0) return {};
  return u.version;
}

RlimitValue real_rlimit(int resource) {
  rlimit r{};
  RlimitValue v;
  if (getrlimit(resource, &r) != 0) return v;
  if (r.rlim_cur != RLIM_INFINITY) v.soft = static_cast<std::uint64_t>(r.rlim_cur);
  if (r.rlim_max != RLIM_INFINITY) v.hard = static_cast<std::uint64_t>(r.rlim_max);
  return v;
}

// On a thread of its own, so that the process's scheduling is never changed, and put back to
// SCHED_OTHER before the thread ends (a thread's policy dies with it, the reset says so).
Trial real_try_fifo(int priority) {
  Trial t;
  std::thread th([&t, priority] {
    sched_param sp{};
    sp.sched_priority = priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    t.granted = rc == 0;
    t.error = rc;
    if (rc == 0) {
      sched_param normal{};
      pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    }
  });
  th.join();
  return t;
}

// mlockall then munlockall, unless the process already holds locked memory: then the answer is
// known (granted) and undoing a lock someone else took would be wrong.
Trial real_try_mlockall() {
  Trial t;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // A sanitizer's shadow memory is terabytes of reserved mappings: MCL_CURRENT would try to
  // fault all of it in. Such a build is for testing, never for a real-time scan.
  t.error = ENOTSUP;
  return t;
#endif
  if (const auto st = read_text("/proc/self/status")) {
    if (const auto lck = status_field(*st, "VmLck"); lck && std::atoll(lck->c_str()) > 0) {
      t.granted = true;
      return t;
    }
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    t.granted = true;
    munlockall();
  } else {
    t.error = errno;
  }
  return t;
}

long real_timer_slack() { return prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0); }

// --- the checks ------------------------------------------------------------------------------

PreflightCheck check_preemption(const PreflightOptions& opt, const std::string& version) {
  PreflightCheck c{"kernel.preemption", CheckStatus::Ok, "", ""};
  const auto rt = read_text(opt.sys_root + "/kernel/realtime");
  std::istringstream words(version);
  bool has_rt = rt && trim(*rt) == "1", has_full = false, has_dynamic = false;
  for (std::string w; words >> w;) {
    has_rt = has_rt || w == "PREEMPT_RT";
    has_full = has_full || w == "PREEMPT";
    has_dynamic = has_dynamic || w == "PREEMPT_DYNAMIC";
  }
  c.value = (has_rt ? "PREEMPT_RT" : has_dynamic ? "PREEMPT_DYNAMIC" : has_full ? "PREEMPT" : "no preemption") +
            std::string(" (uname -v: ") + version + ")";
  if (has_rt) {
    c.advice = "The kernel is PREEMPT_RT: wake-up latency is bounded; nothing to do.";
  } else if (has_full || has_dynamic) {
    c.status = CheckStatus::Warn;
    c.advice = std::string("The kernel is ") + (has_dynamic ? "PREEMPT_DYNAMIC" : "PREEMPT") +
               ", not PREEMPT_RT, so wake-up latency has no hard bound under load; for production install a "
               "real-time kernel (Debian: linux-image-rt-amd64) and reboot into it.";
  } else {
    c.status = CheckStatus::Fail;
    c.advice = "The kernel is not preemptible (neither PREEMPT nor PREEMPT_RT in uname -v), so a scan can wait "
               "milliseconds behind kernel work; install a real-time kernel (Debian: linux-image-rt-amd64).";
  }
  return c;
}

PreflightCheck check_clocksource(const PreflightOptions& opt) {
  PreflightCheck c{"clocksource", CheckStatus::Ok, "", ""};
  const std::string dir = opt.sys_root + "/devices/system/clocksource/clocksource0";
  const auto cur = read_text(dir + "/current_clocksource");
  if (!cur) {
    c.status = CheckStatus::Warn;
    c.value = "unknown";
    c.advice = "Cannot read " + dir + "/current_clocksource, so the clocksource is unknown; check that sysfs is mounted.";
    return c;
  }
  c.value = trim(*cur);
  const auto avail = read_text(dir + "/available_clocksource");
  const std::string available = avail ? trim(*avail) : std::string("unknown");
  // Counters read in user space through the vDSO (clock_gettime without a system call).
  static const char* const kFast[] = {"tsc", "kvm-clock", "arch_sys_counter", "hyperv_clocksource_tsc_page",
                                      "riscv_clocksource", "timebase"};
  if (std::find(std::begin(kFast), std::end(kFast), c.value) != std::end(kFast)) {
    c.advice = "The clocksource " + c.value + " is read without a system call; nothing to do.";
  } else if (c.value == "jiffies" || c.value == "refined-jiffies") {
    // jiffies advance once per timer tick (1 to 10 ms): a 1 ms period cannot be timed on them.
    c.status = CheckStatus::Fail;
    c.advice = "The clocksource is " + c.value + ", which advances once per timer tick, too coarse for a scan " +
               "period; select a hardware counter (available: " + available + ") with clocksource= on the kernel " +
               "command line.";
  } else {
    c.status = CheckStatus::Warn;
    c.advice = "The clocksource " + c.value + " is slow to read (every clock_gettime is a system call or a " +
               "port read); if tsc is available (available: " + available + "), boot with clocksource=tsc " +
               "tsc=reliable.";
  }
  return c;
}

PreflightCheck check_governor(const PreflightOptions& opt) {
  PreflightCheck c{"cpu.governor", CheckStatus::Ok, "", ""};
  const fs::path cpus = fs::path(opt.sys_root) / "devices/system/cpu";
  std::vector<std::pair<int, std::string>> gov;
  std::error_code ec;
  for (fs::directory_iterator it(cpus, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() < 4 || n.rfind("cpu", 0) != 0 || !std::all_of(n.begin() + 3, n.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; })) continue;
    if (const auto g = read_text((it->path() / "cpufreq/scaling_governor").string()))
      gov.emplace_back(std::stoi(n.substr(3)), trim(*g));
  }
  std::sort(gov.begin(), gov.end());
  if (gov.empty()) {
    c.value = "no cpufreq interface";
    c.advice = "The kernel exposes no frequency scaling (a fixed clock, or a virtual machine whose host decides); "
               "nothing to do here.";
    return c;
  }
  std::string slow;
  for (const auto& [cpu, g] : gov) {
    c.value += (c.value.empty() ? "" : " ") + ("cpu" + std::to_string(cpu)) + "=" + g;
    if (g != "performance") slow += (slow.empty() ? "cpu" : ", cpu") + std::to_string(cpu);
  }
  if (slow.empty()) {
    c.advice = "Every CPU runs the performance governor; nothing to do.";
  } else {
    c.status = CheckStatus::Warn;
    c.advice = "The governor of " + slow + " is not performance, so a wake-up can wait for the clock to ramp up; " +
               "set it with 'cpupower frequency-set -g performance' (Debian linux-cpupower) or " +
               "cpufreq.default_governor=performance on the kernel command line.";
  }
  return c;
}

PreflightCheck check_isolated(const PreflightOptions& opt) {
  PreflightCheck c{"cpu.isolated", CheckStatus::Ok, "", ""};
  const auto iso = read_text(opt.sys_root + "/devices/system/cpu/isolated");
  if (!iso) {
    c.status = CheckStatus::Warn;
    c.value = "unknown";
    c.advice = "Cannot read " + opt.sys_root + "/devices/system/cpu/isolated; check that sysfs is mounted.";
    return c;
  }
  c.value = trim(*iso).empty() ? "none" : trim(*iso);
  if (trim(*iso).empty()) {
    c.status = CheckStatus::Warn;
    c.advice = "No CPU is isolated, so the scan shares its CPU with every other task and interrupt; reserve one "
               "with isolcpus=N nohz_full=N rcu_nocbs=N on the kernel command line and pin the scan task to it.";
  } else {
    c.advice = "CPUs " + c.value + " are isolated; pin the scan task to one of them.";
  }
  return c;
}

PreflightCheck check_rtprio(const PreflightOptions& opt, const RlimitValue& r, bool cap_sys_nice) {
  PreflightCheck c{"rlimit.rtprio", CheckStatus::Ok, rlimit_text(r), ""};
  const auto p = static_cast<std::uint64_t>(std::max(opt.priority, 0));
  if (opt.priority <= 0) {
    c.advice = "No SCHED_FIFO priority was asked for, so RLIMIT_RTPRIO does not matter.";
  } else if (!r.soft || *r.soft >= p) {
    c.advice = "RLIMIT_RTPRIO allows priority " + std::to_string(p) + "; nothing to do.";
  } else if (cap_sys_nice) {
    c.value += " (CAP_SYS_NICE held)";
    c.advice = "RLIMIT_RTPRIO is below " + std::to_string(p) + " but the process holds CAP_SYS_NICE, which " +
               "overrides it; nothing to do.";
  } else {
    c.status = CheckStatus::Fail;
    c.advice = "RLIMIT_RTPRIO (" + limit_text(r.soft) + ") is below the priority " + std::to_string(p) +
               ", so SCHED_FIFO will be refused; set LimitRTPRIO=" + std::to_string(p) +
               " in the systemd unit, or add '<user> - rtprio 99' to /etc/security/limits.conf and log in again.";
  }
  return c;
}

PreflightCheck check_memlock(const PreflightOptions& opt, const RlimitValue& r, bool cap_ipc_lock) {
  PreflightCheck c{"rlimit.memlock", CheckStatus::Ok, rlimit_text(r), ""};
  if (!opt.lock_memory) {
    c.advice = "Memory is not to be locked, so RLIMIT_MEMLOCK does not matter.";
  } else if (!r.soft) {
    c.advice = "RLIMIT_MEMLOCK is unlimited; nothing to do.";
  } else if (cap_ipc_lock) {
    c.value += " (CAP_IPC_LOCK held)";
    c.advice = "RLIMIT_MEMLOCK is finite but the process holds CAP_IPC_LOCK, which overrides it; nothing to do.";
  } else {
    // mlockall(MCL_FUTURE) succeeds under a finite limit, then every allocation that would take
    // the locked total past it fails (mlockall(2), ENOMEM / EAGAIN on mmap).
    c.status = CheckStatus::Warn;
    c.advice = "RLIMIT_MEMLOCK is " + limit_text(r.soft) + " bytes: with memory locked, allocations fail once " +
               "the process reaches it; set LimitMEMLOCK=infinity in the systemd unit, or add " +
               "'<user> - memlock unlimited' to /etc/security/limits.conf.";
  }
  return c;
}

PreflightCheck check_fifo(const PreflightOptions& opt, const Trial& t) {
  PreflightCheck c{"sched.fifo", CheckStatus::Ok, "", ""};
  if (opt.priority <= 0) {
    c.status = CheckStatus::Warn;
    c.value = "not requested";
    c.advice = "The scan runs under normal time-sharing scheduling; give it a SCHED_FIFO priority with --priority N "
               "(1..99) for a real-time scan.";
  } else if (t.granted) {
    c.value = "granted at priority " + std::to_string(opt.priority);
    c.advice = "SCHED_FIFO at priority " + std::to_string(opt.priority) + " is granted; nothing to do.";
  } else {
    c.status = CheckStatus::Fail;
    c.value = "refused at priority " + std::to_string(opt.priority) + " (" + error_text(t.error) + ")";
    c.advice = "SCHED_FIFO at priority " + std::to_string(opt.priority) + " is refused (" + error_text(t.error) +
               "); run under the plcrt@ systemd unit (LimitRTPRIO), raise RLIMIT_RTPRIO, or grant CAP_SYS_NICE " +
               "('setcap cap_sys_nice+ep' on the binary).";
  }
  return c;
}

PreflightCheck check_mlockall(const PreflightOptions& opt, const Trial& t) {
  PreflightCheck c{"mlockall", CheckStatus::Ok, "", ""};
  if (!opt.lock_memory) {
    c.status = CheckStatus::Warn;
    c.value = "not requested";
    c.advice = "Memory is not locked, so a page fault can stall a scan; lock it with --lock-memory.";
  } else if (t.granted) {
    c.value = "granted";
    c.advice = "Locking memory with mlockall(MCL_CURRENT | MCL_FUTURE) is granted; nothing to do.";
  } else {
    c.status = CheckStatus::Fail;
    c.value = "refused (" + error_text(t.error) + ")";
    c.advice = "Locking memory with mlockall is refused (" + error_text(t.error) + "), so page faults can stall a scan; set " +
               "LimitMEMLOCK=infinity in the systemd unit, raise RLIMIT_MEMLOCK, or grant CAP_IPC_LOCK.";
  }
  return c;
}

PreflightCheck check_timer_slack(const PreflightOptions& opt, long slack, bool fifo_granted) {
  PreflightCheck c{"timer.slack", CheckStatus::Ok, std::to_string(slack) + " ns", ""};
  if (opt.priority > 0 && fifo_granted) {
    // prctl(2), PR_SET_TIMERSLACK: "timer slack is not applied to threads that are scheduled
    // under a real-time scheduling policy".
    c.advice = "Timer slack does not apply to SCHED_FIFO threads, so the scan wakes on its deadline; nothing to do.";
  } else if (slack <= 1) {
    c.advice = "Timer slack is at its minimum; nothing to do.";
  } else {
    c.status = CheckStatus::Warn;
    c.advice = "Without SCHED_FIFO the kernel may defer every wake-up by the timer slack (" + std::to_string(slack) +
               " ns); give the scan a SCHED_FIFO priority, which ignores it.";
  }
  return c;
}

PreflightCheck check_swap(const PreflightOptions& opt, bool locked) {
  PreflightCheck c{"swap", CheckStatus::Ok, "", ""};
  const auto swaps = read_text(opt.proc_root + "/swaps");
  if (!swaps) {
    c.status = CheckStatus::Warn;
    c.value = "unknown";
    c.advice = "Cannot read " + opt.proc_root + "/swaps; check that procfs is mounted.";
    return c;
  }
  // Header line, then one line per area: Filename Type Size Used Priority (sizes in KiB).
  std::istringstream in(*swaps);
  std::string line;
  std::getline(in, line);
  int areas = 0;
  unsigned long long kib = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string name, type;
    unsigned long long size = 0;
    if (f >> name >> type >> size) {
      ++areas;
      kib += size;
    }
  }
  if (areas == 0) {
    c.value = "none";
    c.advice = "No swap is active; nothing to do.";
    return c;
  }
  c.value = std::to_string(areas) + " area(s), " + std::to_string(kib) + " KiB";
  if (locked) {
    c.advice = "Swap is active but the scan's memory is locked, so it is never paged out; nothing to do.";
  } else {
    c.status = CheckStatus::Warn;
    c.advice = "Swap is active and memory is not locked, so the scan's pages can be paged out; lock memory "
               "(--lock-memory) or turn swap off with 'swapoff -a'.";
  }
  return c;
}

}  // namespace

const char* to_string(CheckStatus s) {
  switch (s) {
    case CheckStatus::Ok: return "ok";
    case CheckStatus::Warn: return "warn";
    case CheckStatus::Fail: return "fail";
  }
  return "?";
}

bool PreflightReport::required_ok() const {
  return std::none_of(checks.begin(), checks.end(), [](const PreflightCheck& c) { return c.status == CheckStatus::Fail; });
}

const PreflightCheck* PreflightReport::find(const std::string& name) const {
  for (const auto& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

PreflightReport run_preflight(const PreflightOptions& opt) {
  const auto uname_fn = opt.uname_version ? opt.uname_version : std::function<std::string()>(real_uname_version);
  const auto rlimit_fn = opt.rlimit ? opt.rlimit : std::function<RlimitValue(int)>(real_rlimit);
  const auto fifo_fn = opt.try_fifo ? opt.try_fifo : std::function<Trial(int)>(real_try_fifo);
  const auto mlock_fn = opt.try_mlockall ? opt.try_mlockall : std::function<Trial()>(real_try_mlockall);
  const auto slack_fn = opt.timer_slack_ns ? opt.timer_slack_ns : std::function<long()>(real_timer_slack);

  const auto status = read_text(opt.proc_root + "/self/status");
  const Trial fifo = opt.priority > 0 ? fifo_fn(opt.priority) : Trial{};
  const Trial lock = opt.lock_memory ? mlock_fn() : Trial{};

  PreflightReport r;
  r.checks.push_back(check_preemption(opt, uname_fn()));
  r.checks.push_back(check_clocksource(opt));
  r.checks.push_back(check_governor(opt));
  r.checks.push_back(check_isolated(opt));
  r.checks.push_back(check_rtprio(opt, rlimit_fn(RLIMIT_RTPRIO), has_capability(status, kCapSysNice)));
  r.checks.push_back(check_memlock(opt, rlimit_fn(RLIMIT_MEMLOCK), has_capability(status, kCapIpcLock)));
  r.checks.push_back(check_fifo(opt, fifo));
  r.checks.push_back(check_mlockall(opt, lock));
  r.checks.push_back(check_timer_slack(opt, slack_fn(), fifo.granted));
  r.checks.push_back(check_swap(opt, opt.lock_memory && lock.granted));
  return r;
}

RtReadiness rt_readiness(const PreflightReport& report) {
  RtReadiness out;
  for (const auto& c : report.checks)
    if (c.status != CheckStatus::Ok) out.warnings.push_back(c.advice);
  out.required_ok = report.required_ok();
  return out;
}

RtReadiness check_rt_readiness(int priority, bool lock_memory) {
  PreflightOptions opt;
  opt.priority = priority;
  opt.lock_memory = lock_memory;
  return rt_readiness(run_preflight(opt));
}

}  // namespace plcrt
