// Preflight verdicts on fake /sys and /proc trees and fake system calls (every verdict of every
// check, derived by hand from the kernel documentation each check cites), then the real machine
// (values present, no crash, the process's scheduling left alone) and the CLI.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "env.hpp"
#include "plcrt/runtime/preflight.hpp"

namespace fs = std::filesystem;
using plcrt::CheckStatus;
using plcrt::PreflightOptions;
using plcrt::PreflightReport;

namespace {

// Sanitizer builds map terabytes of shadow memory; a real mlockall(MCL_CURRENT) would try to
// fault all of it in. Those builds replace the mlockall trial (the rest stays real).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizer = true;
#else
constexpr bool kSanitizer = false;
#endif

// A fake machine: a temporary root holding sys/ and proc/, and system calls that answer what the
// test sets. The defaults describe a well-configured real-time PC.
class FakeMachine {
 public:
  FakeMachine() {
    root_ = fs::temp_directory_path() / ("plcrt_preflight_" + std::to_string(::getpid()) + "_" + std::to_string(next_++));
    fs::remove_all(root_);
    write("sys/kernel/realtime", "1\n");
    write("sys/devices/system/clocksource/clocksource0/current_clocksource", "tsc\n");
    write("sys/devices/system/clocksource/clocksource0/available_clocksource", "tsc hpet acpi_pm \n");
    write("sys/devices/system/cpu/cpu0/cpufreq/scaling_governor", "performance\n");
    write("sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "performance\n");
    write("sys/devices/system/cpu/isolated", "1\n");
    write("proc/self/status", "Name:\tplcrt\nCapEff:\t0000000000000000\n");
    write("proc/swaps", "Filename\t\t\t\tType\t\tSize\t\tUsed\t\tPriority\n");
  }
  ~FakeMachine() { fs::remove_all(root_); }
  FakeMachine(const FakeMachine&) = delete;
  FakeMachine& operator=(const FakeMachine&) = delete;

  void write(const std::string& rel, const std::string& text) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  void remove(const std::string& rel) { fs::remove_all(root_ / rel); }

  PreflightOptions options() const {
    PreflightOptions o;
    o.sys_root = (root_ / "sys").string();
    o.proc_root = (root_ / "proc").string();
    o.priority = priority;
    o.lock_memory = lock_memory;
    o.uname_version = [v = uname] { return v; };
    o.rlimit = [rt = rtprio, ml = memlock](int res) { return res == RLIMIT_RTPRIO ? rt : ml; };
    o.try_fifo = [t = fifo](int) { return t; };
    o.try_mlockall = [t = mlock] { return t; };
    o.timer_slack_ns = [s = slack] { return s; };
    return o;
  }
  PreflightReport run() const { return plcrt::run_preflight(options()); }

  int priority = 80;
  bool lock_memory = true;
  std::string uname = "#1 SMP PREEMPT_RT Debian 6.1.0-rt";
  plcrt::RlimitValue rtprio{95, 95};
  plcrt::RlimitValue memlock{std::nullopt, std::nullopt};
  plcrt::Trial fifo{true, 0};
  plcrt::Trial mlock{true, 0};
  long slack = 50000;

 private:
  fs::path root_;
  static inline int next_ = 0;
};

const plcrt::PreflightCheck& get(const PreflightReport& r, const std::string& name) {
  const auto* c = r.find(name);
  if (c == nullptr) throw std::runtime_error("no check " + name);
  return *c;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Every advice is a whole sentence: a capital letter first, a full stop last, no line break.
void expect_sentences(const PreflightReport& r) {
  for (const auto& c : r.checks) {
    ASSERT_FALSE(c.advice.empty()) << c.name;
    EXPECT_TRUE(std::isupper(static_cast<unsigned char>(c.advice.front())) != 0) << c.name << ": " << c.advice;
    EXPECT_EQ(c.advice.back(), '.') << c.name << ": " << c.advice;
    EXPECT_FALSE(contains(c.advice, "\n")) << c.name;
    EXPECT_FALSE(c.value.empty()) << c.name;
  }
}

}  // namespace

TEST(Preflight, WellConfiguredMachineIsAllOk) {
  FakeMachine m;
  const auto r = m.run();
  ASSERT_EQ(r.checks.size(), 10u);
  for (const auto& c : r.checks) EXPECT_EQ(c.status, CheckStatus::Ok) << c.name << ": " << c.advice;
  EXPECT_TRUE(r.required_ok());
  const auto rd = plcrt::rt_readiness(r);
  EXPECT_TRUE(rd.required_ok);
  EXPECT_TRUE(rd.warnings.empty());
  expect_sentences(r);
}

TEST(Preflight, PreemptionModel) {
  FakeMachine m;
  m.remove("sys/kernel/realtime");
  m.uname = "#1 SMP PREEMPT_RT Debian 6.1.0";
  EXPECT_EQ(get(m.run(), "kernel.preemption").status, CheckStatus::Ok);
  m.uname = "#1 SMP PREEMPT_DYNAMIC Debian 6.1.0";
  auto c = get(m.run(), "kernel.preemption");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_TRUE(contains(c.value, "PREEMPT_DYNAMIC"));
  EXPECT_TRUE(contains(c.advice, "linux-image-rt-amd64"));
  m.uname = "#1 SMP PREEMPT Wed Dec 1";
  EXPECT_EQ(get(m.run(), "kernel.preemption").status, CheckStatus::Warn);
  m.uname = "#1 SMP Debian 6.1.0";  // CONFIG_PREEMPT_VOLUNTARY or NONE: no PREEMPT word
  const auto r = m.run();
  EXPECT_EQ(get(r, "kernel.preemption").status, CheckStatus::Fail);
  EXPECT_FALSE(r.required_ok());
  // /sys/kernel/realtime = 1 is the PREEMPT_RT kernel's own mark, whatever uname says.
  m.write("sys/kernel/realtime", "1\n");
  EXPECT_EQ(get(m.run(), "kernel.preemption").status, CheckStatus::Ok);
  expect_sentences(r);
}

TEST(Preflight, Clocksource) {
  FakeMachine m;
  EXPECT_EQ(get(m.run(), "clocksource").value, "tsc");
  m.write("sys/devices/system/clocksource/clocksource0/current_clocksource", "hpet\n");
  auto c = get(m.run(), "clocksource");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "hpet");
  EXPECT_TRUE(contains(c.advice, "tsc hpet acpi_pm"));
  m.write("sys/devices/system/clocksource/clocksource0/current_clocksource", "jiffies\n");
  EXPECT_EQ(get(m.run(), "clocksource").status, CheckStatus::Fail);
  m.remove("sys/devices/system/clocksource");
  c = get(m.run(), "clocksource");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "unknown");
  expect_sentences(m.run());
}

TEST(Preflight, GovernorPerCpuInNumericOrder) {
  FakeMachine m;
  m.write("sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "powersave\n");
  m.write("sys/devices/system/cpu/cpu10/cpufreq/scaling_governor", "performance\n");
  m.write("sys/devices/system/cpu/cpufreq/policy0/scaling_governor", "schedutil\n");  // not a cpuN folder
  auto c = get(m.run(), "cpu.governor");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "cpu0=performance cpu1=powersave cpu10=performance");
  EXPECT_TRUE(contains(c.advice, "cpu1 "));
  EXPECT_FALSE(contains(c.advice, "cpu0"));
  m.remove("sys/devices/system/cpu/cpu0");
  m.remove("sys/devices/system/cpu/cpu1");
  m.remove("sys/devices/system/cpu/cpu10");
  c = get(m.run(), "cpu.governor");
  EXPECT_EQ(c.status, CheckStatus::Ok);
  EXPECT_EQ(c.value, "no cpufreq interface");
}

TEST(Preflight, IsolatedCpus) {
  FakeMachine m;
  m.write("sys/devices/system/cpu/isolated", "2-3\n");
  EXPECT_EQ(get(m.run(), "cpu.isolated").value, "2-3");
  EXPECT_EQ(get(m.run(), "cpu.isolated").status, CheckStatus::Ok);
  m.write("sys/devices/system/cpu/isolated", "\n");
  const auto c = get(m.run(), "cpu.isolated");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "none");
  EXPECT_TRUE(contains(c.advice, "isolcpus="));
}

TEST(Preflight, RtprioLimitAndCapability) {
  FakeMachine m;
  m.rtprio = {0, 0};
  auto r = m.run();
  EXPECT_EQ(get(r, "rlimit.rtprio").status, CheckStatus::Fail);
  EXPECT_EQ(get(r, "rlimit.rtprio").value, "soft 0, hard 0");
  EXPECT_TRUE(contains(get(r, "rlimit.rtprio").advice, "LimitRTPRIO=80"));
  EXPECT_FALSE(r.required_ok());
  m.rtprio = {80, 80};  // equal to the priority: allowed (sched_setscheduler(2))
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Ok);
  m.rtprio = {79, 99};  // the soft limit is the one the kernel checks
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Fail);
  m.rtprio = {std::nullopt, std::nullopt};
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").value, "soft unlimited, hard unlimited");
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Ok);
  // CAP_SYS_NICE is bit 23 of CapEff: 0x800000.
  m.rtprio = {0, 0};
  m.write("proc/self/status", "Name:\tplcrt\nCapEff:\t0000000000800000\n");
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Ok);
  EXPECT_TRUE(contains(get(m.run(), "rlimit.rtprio").value, "CAP_SYS_NICE"));
  m.write("proc/self/status", "Name:\tplcrt\nCapEff:\t0000000000400000\n");  // bit 22 only
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Fail);
  m.priority = 0;
  EXPECT_EQ(get(m.run(), "rlimit.rtprio").status, CheckStatus::Ok);
}

TEST(Preflight, MemlockLimitAndCapability) {
  FakeMachine m;
  m.memlock = {8388608, 8388608};
  auto c = get(m.run(), "rlimit.memlock");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "soft 8388608, hard 8388608");
  EXPECT_TRUE(contains(c.advice, "LimitMEMLOCK=infinity"));
  m.write("proc/self/status", "Name:\tplcrt\nCapEff:\t0000000000004000\n");  // CAP_IPC_LOCK = bit 14
  EXPECT_EQ(get(m.run(), "rlimit.memlock").status, CheckStatus::Ok);
  m.write("proc/self/status", "Name:\tplcrt\nCapEff:\t0000000000000000\n");
  m.lock_memory = false;
  EXPECT_EQ(get(m.run(), "rlimit.memlock").status, CheckStatus::Ok);
}

TEST(Preflight, SchedFifoTrial) {
  FakeMachine m;
  EXPECT_EQ(get(m.run(), "sched.fifo").value, "granted at priority 80");
  m.fifo = {false, EPERM};
  auto r = m.run();
  const auto& c = get(r, "sched.fifo");
  EXPECT_EQ(c.status, CheckStatus::Fail);
  EXPECT_TRUE(contains(c.value, "Operation not permitted"));
  EXPECT_FALSE(r.required_ok());
  const auto rd = plcrt::rt_readiness(r);
  EXPECT_FALSE(rd.required_ok);
  ASSERT_FALSE(rd.warnings.empty());
  EXPECT_TRUE(std::find(rd.warnings.begin(), rd.warnings.end(), c.advice) != rd.warnings.end());
  m.priority = 0;  // not asked for: a warning, not a failure
  EXPECT_EQ(get(m.run(), "sched.fifo").status, CheckStatus::Warn);
  EXPECT_TRUE(m.run().required_ok());
}

TEST(Preflight, MlockallTrial) {
  FakeMachine m;
  m.mlock = {false, ENOMEM};
  auto c = get(m.run(), "mlockall");
  EXPECT_EQ(c.status, CheckStatus::Fail);
  EXPECT_TRUE(contains(c.value, "Cannot allocate memory"));
  m.lock_memory = false;
  c = get(m.run(), "mlockall");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.value, "not requested");
}

TEST(Preflight, TimerSlackMattersOnlyWithoutFifo) {
  FakeMachine m;
  EXPECT_EQ(get(m.run(), "timer.slack").status, CheckStatus::Ok);
  EXPECT_EQ(get(m.run(), "timer.slack").value, "50000 ns");
  m.fifo = {false, EPERM};
  auto c = get(m.run(), "timer.slack");
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_TRUE(contains(c.advice, "50000 ns"));
  m.slack = 1;
  EXPECT_EQ(get(m.run(), "timer.slack").status, CheckStatus::Ok);
}

TEST(Preflight, Swap) {
  FakeMachine m;
  EXPECT_EQ(get(m.run(), "swap").value, "none");
  m.write("proc/swaps",
          "Filename\t\t\t\tType\t\tSize\t\tUsed\t\tPriority\n"
          "/dev/sda3                               partition\t2048\t\t0\t\t-2\n"
          "/swapfile                               file\t\t1024\t\t0\t\t-3\n");
  auto c = get(m.run(), "swap");
  EXPECT_EQ(c.status, CheckStatus::Ok);  // memory locked
  EXPECT_EQ(c.value, "2 area(s), 3072 KiB");
  m.mlock = {false, EPERM};
  EXPECT_EQ(get(m.run(), "swap").status, CheckStatus::Warn);
  m.mlock = {true, 0};
  m.lock_memory = false;
  EXPECT_EQ(get(m.run(), "swap").status, CheckStatus::Warn);
  m.remove("proc/swaps");
  EXPECT_EQ(get(m.run(), "swap").value, "unknown");
}

TEST(Preflight, EmptyTreeIsReadableVerdictsNotACrash) {
  FakeMachine m;
  m.remove("sys");
  m.remove("proc");
  const auto r = m.run();
  EXPECT_EQ(r.checks.size(), 10u);
  expect_sentences(r);
}

TEST(Preflight, RealMachine) {
  const int policy_before = sched_getscheduler(0);
  PreflightOptions o;
  o.priority = 10;
  if (kSanitizer) o.try_mlockall = [] { return plcrt::Trial{true, 0}; };
  const auto r = plcrt::run_preflight(o);
  ASSERT_EQ(r.checks.size(), 10u);
  expect_sentences(r);
  // The SCHED_FIFO trial ran on its own thread and the mlockall trial was undone.
  EXPECT_EQ(sched_getscheduler(0), policy_before);
  std::ifstream st("/proc/self/status");
  std::string line;
  while (std::getline(st, line))
    if (line.rfind("VmLck:", 0) == 0) {
      EXPECT_EQ(std::atoll(line.c_str() + 6), 0) << line;
    }
  // What the kernel says directly must be what the check reports.
  std::ifstream cs("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  std::string clock;
  if (cs >> clock) {
    EXPECT_EQ(get(r, "clocksource").value, clock);
  }
  if (!kSanitizer) {
    const auto rd = plcrt::check_rt_readiness(10, true);
    EXPECT_EQ(rd.required_ok, r.required_ok());
  }
}

namespace {
struct CliRun {
  int code;
  std::string out, err;
};
CliRun cli(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = plcrt::cli::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}
}  // namespace

TEST(PreflightCli, JsonMatchesTheLibraryAndExitCode) {
  if (kSanitizer) GTEST_SKIP() << "the command's mlockall trial cannot run under a sanitizer's shadow memory";
  const auto run = cli({"preflight", "--json", "--priority", "10"});
  const auto doc = nlohmann::json::parse(run.out);
  ASSERT_EQ(doc["checks"].size(), 10u);
  bool failed = false;
  for (const auto& c : doc["checks"]) {
    const std::string s = c["status"];
    EXPECT_TRUE(s == "ok" || s == "warn" || s == "fail") << s;
    failed = failed || s == "fail";
    EXPECT_FALSE(c["advice"].get<std::string>().empty());
  }
  EXPECT_EQ(doc["required_ok"].get<bool>(), !failed);
  EXPECT_EQ(doc["priority"], 10);
  EXPECT_EQ(run.code, failed ? 1 : 0);
}

TEST(PreflightCli, TextHasOneLinePerCheckAndASummary) {
  if (kSanitizer) GTEST_SKIP() << "the command's mlockall trial cannot run under a sanitizer's shadow memory";
  const auto run = cli({"preflight"});
  for (const char* name : {"kernel.preemption", "clocksource", "cpu.governor", "cpu.isolated", "rlimit.rtprio",
                           "rlimit.memlock", "sched.fifo", "mlockall", "timer.slack", "swap"})
    EXPECT_TRUE(contains(run.out, name)) << name;
  EXPECT_TRUE(contains(run.out, "preflight: ")) << run.out;
  EXPECT_TRUE(run.code == 0 || run.code == 1);
}

TEST(PreflightCli, PriorityOutOfRangeIsAUsageError) {
  EXPECT_EQ(cli({"preflight", "--priority", "0"}).code, 2);
  EXPECT_EQ(cli({"preflight", "--priority", "100"}).code, 2);
  EXPECT_EQ(cli({"preflight", "--priority", "high"}).code, 2);
}
