// Threaded tasks as a diagram declares them: the long task form and its errors, and the
// deterministic transfer checked against the same diagram with the task on the scan thread,
// delayed by one period of the task (executor.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "harness.hpp"
#include "plcrt/runtime/executor.hpp"

using namespace plcrt;

namespace {

int sig(const Diagram& d, const std::string& ref) {
  int s, e;
  std::string err;
  EXPECT_TRUE(d.resolve_signal(ref, s, e, err)) << err;
  return s;
}

// A sine sampled into a 5 ms task, filtered and integrated there (state, dt), held back into the
// 1 ms task and filtered again; `TASK` is replaced by the task's declaration.
std::string multirate(const std::string& task) {
  return "period: 1 ms\ntasks:\n  slow: " + task + R"(
blocks:
  wave: {type: signal.sine, amplitude: 1.0, frequency: 3 Hz}
  to_slow: {type: rate.hold, task: slow, in: wave.y}
  f: {type: discrete.filter1, tau: 20 ms, task: slow, in: to_slow.y}
  sum: {type: discrete.integrator, gain: 2, task: slow, in: f.y}
  to_fast: {type: rate.hold, in: sum.y}
  out: {type: discrete.filter1, tau: 5 ms, in: to_fast.y}
)";
}

}  // namespace

TEST(ThreadedTask, TheLongFormDeclaresAThreadAndItsSettings) {
  auto d = plcrt::testing::compile_yaml(multirate("{period: 5 ms, thread: true, priority: 20, cpu: 1}"));
  ASSERT_TRUE(d);
  ASSERT_EQ(d->tasks().size(), 2u);
  const TaskInfo& t = d->tasks()[1];
  EXPECT_EQ(t.name, "slow");
  EXPECT_EQ(t.divisor, 5);
  EXPECT_TRUE(t.threaded);
  EXPECT_EQ(t.priority, 20);
  EXPECT_EQ(t.cpu, 1);
  EXPECT_FALSE(d->tasks()[0].threaded);
  auto plain = plcrt::testing::compile_yaml(multirate("{period: 5 ms}"));
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->tasks()[1].threaded);
}

TEST(ThreadedTask, BadTaskDeclarationsSayWhereAndWhat) {
  struct Case {
    const char* task;
    const char* message;
  } cases[] = {
      {"{period: 5 ms, thraed: true}", "d.yaml:3:24: error: unknown key 'thraed' in task 'slow'; did you mean 'thread'?"},
      {"{thread: true}", "d.yaml:3:9: error: task 'slow': 'period' is missing"},
      {"{period: 5 ms, thread: maybe}", "task 'slow': 'thread' expects true or false, found 'maybe'"},
      {"{period: 5 ms, priority: 20}", "task 'slow': 'priority' is a setting of the task's own thread; add 'thread: true'"},
      {"{period: 5 ms, thread: true, priority: 0}", "task 'slow': 'priority' expects an integer in 1..99, found '0'"},
      {"{period: 5 ms, thread: true, cpu: -1}", "task 'slow': 'cpu' expects an integer in 0..4095, found '-1'"},
      {"{period: 5 kg, thread: true}", "period of task 'slow'"},
  };
  for (const auto& c : cases) {
    Diagnostics diag;
    auto d = plcrt::testing::compile_yaml(multirate(c.task), diag);
    EXPECT_FALSE(d) << c.task;
    EXPECT_NE(diag.str().find(c.message), std::string::npos) << c.task << "\n" << diag.str();
  }
}

// The oracle is the executor without threads, on the same diagram with the task on the scan
// thread: the slow task sees the same inputs at the same ticks either way, so the threaded
// diagram's fast side must read exactly the plain one's values one slow period later.
TEST(ThreadedTask, ItsOutputsAreThePlainTasksOnePeriodLateBitForBit) {
  auto plain = plcrt::testing::compile_yaml(multirate("5 ms"));
  auto thr = plcrt::testing::compile_yaml(multirate("{period: 5 ms, thread: true}"));
  ASSERT_TRUE(plain && thr);
  Executor ep(*plain), et(*thr);
  const int hp = sig(*plain, "to_fast.y"), ht = sig(*thr, "to_fast.y");
  const int sp = sig(*plain, "sum.y"), st = sig(*thr, "sum.y");
  std::vector<double> held, sums;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_EQ(ep.scan(), ScanResult::Ok);
    ASSERT_EQ(et.scan(), ScanResult::Ok);
    held.push_back(ep.value(hp));
    sums.push_back(ep.value(sp));
    if (k < 5) {
      // Nothing published yet: the threaded task's outputs are 0.
      ASSERT_EQ(et.value(ht), 0.0) << k;
      ASSERT_EQ(et.value(st), 0.0) << k;
    } else {
      ASSERT_EQ(et.value(ht), held[static_cast<std::size_t>(k - 5)]) << k;
      ASSERT_EQ(et.value(st), sums[static_cast<std::size_t>(k - 5)]) << k;
    }
  }
  // The transfer is not a no-op: the two differ while the sine moves.
  EXPECT_NE(et.value(ht), ep.value(hp));
}

// A reset between runs (plcrt test runs several cases on one executor) starts the threaded task
// again from nothing, and the second run repeats the first bit for bit.
TEST(ThreadedTask, ResetReplaysBitIdentically) {
  auto d = plcrt::testing::compile_yaml(multirate("{period: 5 ms, thread: true}"));
  ASSERT_TRUE(d);
  Executor ex(*d);
  const int o = sig(*d, "out.y");
  std::vector<double> first;
  for (int k = 0; k < 500; ++k) {
    ex.scan();
    first.push_back(ex.value(o));
  }
  ex.reset();
  for (int k = 0; k < 500; ++k) {
    ex.scan();
    ASSERT_EQ(ex.value(o), first[static_cast<std::size_t>(k)]) << k;
  }
}

// A block of the threaded task that faults: the fault is raised when its job is published, names
// the block, and the outputs go safe as for any other fault.
TEST(ThreadedTask, AFaultInAJobIsRaisedAtItsPublication) {
  auto d = plcrt::testing::compile_yaml(R"(
period: 1 ms
tasks: {slow: {period: 4 ms, thread: true}}
blocks:
  r: {type: signal.ramp, slope: 1}
  to_slow: {type: rate.hold, task: slow, in: r.y}
  root: {type: math.sqrt, task: slow, in: to_slow.y}
  back: {type: rate.hold, in: root.y}
)");
  ASSERT_TRUE(d);
  Executor ex(*d);
  const int r = sig(*d, "r.y");
  ex.force(r, 0, -1.0);  // sqrt of a negative number: a domain error in the job released at 0
  ScanResult res = ScanResult::Ok;
  int k = 0;
  for (; k < 20 && res == ScanResult::Ok; ++k) res = ex.scan();
  EXPECT_EQ(res, ScanResult::Faulted);
  EXPECT_EQ(k, 5);  // released at tick 0, published at tick 4 (the fifth scan)
  ASSERT_TRUE(ex.fault().active);
  EXPECT_EQ(d->blocks()[static_cast<std::size_t>(ex.fault().block)].name, "root");
  EXPECT_NE(ex.fault_message().find("block 'root' (math.sqrt) faulted at t = 0.004"), std::string::npos) << ex.fault_message();
}

// A station (or --set) gives a threaded task its thread's settings per machine; a task on the scan
// thread takes none, and a misspelt setting is named.
TEST(ThreadedTask, OverridesSetTheThreadAndItsSettings) {
  const std::string yaml = multirate("5 ms");
  // The command line on the diagram written to a file of its own.
  auto cli_on = [](const std::string& text, std::vector<std::string> args) {
    const auto path = std::filesystem::temp_directory_path() / ("plcrt_threaded_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(path) << text;
    args.insert(args.begin() + 1, path.string());
    auto r = plcrt::testing::cli(args);
    std::filesystem::remove(path);
    return r;
  };
  plcrt::testing::CliRun r = cli_on(yaml, {"inspect", "--json", "--set", "tasks.slow.thread=true", "--set",
                                                             "tasks.slow.priority=30", "--set", "tasks.slow.cpu=1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"threaded\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"priority\": 30"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"cpu\": 1"), std::string::npos) << r.out;
  plcrt::testing::CliRun plain = cli_on(yaml, {"inspect", "--set", "tasks.slow.priority=30"});
  EXPECT_EQ(plain.code, 2);
  EXPECT_NE(plain.err.find("priority and cpu are settings of a task's own thread"), std::string::npos) << plain.err;
  plcrt::testing::CliRun typo = cli_on(yaml, {"inspect", "--set", "tasks.slow.priorty=30"});
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("a task has no setting 'priorty'; did you mean 'priority'?"), std::string::npos) << typo.err;
  plcrt::testing::CliRun range = cli_on(yaml, {"inspect", "--set", "tasks.slow.thread=true", "--set", "tasks.slow.priority=120"});
  EXPECT_EQ(range.code, 2);
  EXPECT_NE(range.err.find("expected an integer in 1..99, found '120'"), std::string::npos) << range.err;
}
