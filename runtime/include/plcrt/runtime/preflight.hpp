#pragma once
// Preflight: what this machine gives a real-time scan. Each check reads one property of the
// kernel or the process (preemption model, clocksource, frequency governors, isolated CPUs,
// RLIMIT_RTPRIO / RLIMIT_MEMLOCK, whether SCHED_FIFO and mlockall are granted, timer slack,
// swap) and says ok, warn or fail, with the measured value and a sentence saying what to do.
//
// Everything the checks read goes through PreflightOptions: the roots of /sys and /proc and the
// system calls (uname, getrlimit, the SCHED_FIFO and mlockall trials, prctl), so a test can feed
// a fake machine and check every verdict. The defaults read the real machine.
//
// Not for the scan thread: the checks read files, start a thread and allocate. `plcrt run`
// calls preflight before it locks memory and raises its own priority.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace plcrt {

enum class CheckStatus { Ok, Warn, Fail };

const char* to_string(CheckStatus s);

struct PreflightCheck {
  std::string name;    // stable identifier, e.g. "clocksource"
  CheckStatus status = CheckStatus::Ok;
  std::string value;   // what was measured, as read ("tsc", "50000 ns", "cpu0=powersave")
  std::string advice;  // a whole sentence: what this means and what to do
};

// A resource limit as getrlimit(2) reports it; nullopt = RLIM_INFINITY.
struct RlimitValue {
  std::optional<std::uint64_t> soft;
  std::optional<std::uint64_t> hard;
};

// The result of trying a privileged call: granted, or the errno it failed with.
struct Trial {
  bool granted = false;
  int error = 0;
};

struct PreflightOptions {
  std::string sys_root = "/sys";    // where sysfs is mounted (a fake tree in tests)
  std::string proc_root = "/proc";  // where procfs is mounted (self/status, swaps)
  int priority = 80;                // SCHED_FIFO priority the scan will ask for, 1..99; <= 0: none
  bool lock_memory = true;          // whether the scan will mlockall

  // System calls, replaceable by a test. Empty = the real call (see preflight.cpp).
  std::function<std::string()> uname_version;         // uname(2) .version
  std::function<RlimitValue(int resource)> rlimit;    // getrlimit(2)
  std::function<Trial(int priority)> try_fifo;        // SCHED_FIFO on a short-lived thread
  std::function<Trial()> try_mlockall;                // mlockall, then munlockall
  std::function<long()> timer_slack_ns;               // prctl(PR_GET_TIMERSLACK)
};

struct PreflightReport {
  std::vector<PreflightCheck> checks;
  // True when no check failed: what `plcrt run --require-rt` requires.
  bool required_ok() const;
  const PreflightCheck* find(const std::string& name) const;
};

// Runs every check, in a fixed order. Never throws for what it finds on the machine: an
// unreadable file is a check result (warn, "cannot read ..."), not an error.
PreflightReport run_preflight(const PreflightOptions& opt = {});

// What `plcrt run` calls at start: the advice of every check that is not ok, as whole
// sentences to print, and whether every required check passed (for --require-rt).
struct RtReadiness {
  std::vector<std::string> warnings;
  bool required_ok = true;
};
RtReadiness check_rt_readiness(int priority, bool lock_memory);
RtReadiness rt_readiness(const PreflightReport& report);

}  // namespace plcrt
