// No heap allocation on the scan path of any module: operator new is counted (plcrt_test_alloc)
// while the scans run; the emulator (both valves) and the cards run
// 5000 scans each, including non-finite commands and write_safe after a fault.
#include <gtest/gtest.h>

#include <limits>
#include <thread>

#include "alloc_counter.hpp"
#include "harness.hpp"
#include "io_spec.hpp"

using namespace plcrt;
using namespace plcrt::testing;

TEST(ScanPath, NoAllocationInAnyModule) {
  for (const char* valve : {"mpye", "current5"}) {
    SpecBuilder b;
    b.block("cmd", "signal.sine", {{"amplitude", "2"}, {"frequency", "1 Hz"}, {"bias", std::string(valve) == "mpye" ? "5" : "0.55"}})
        .block("z", "math.constant", {{"value", "[0, 0, 0, 0, 0, 0]"}})
        .block("one", "math.constant", {{"value", "[1]"}})
        .module("cyl", "emulator.cylinder", {{"valve", valve}, {"fault_policy", "fault"}}, {{"valve_cmd", "cmd"}})
        .module("ao", "ni.9263", {}, {{"ao0", "cmd"}, {"ao1", "cmd"}, {"ao2", "cmd"}, {"ao3", "cmd"}})
        .module("ai", "ni.9215", {{"noise", "1 mV"}}, {{"ai0_src", "cmd"}, {"ai1_src", "cmd"}, {"ai2_src", "cmd"}, {"ai3_src", "cmd"}})
        .module("di", "ni.9411", {}, {{"di_src", "z"}, {"enc_src", "one"}});
    Diagnostics d;
    auto dia = b.compile(d);
    ASSERT_TRUE(dia) << d.str();
    plcrt::testing::Rig rig(*dia);
    Executor& ex = rig.ex();
    int s = -1;
    for (std::size_t i = 0; i < dia->signals().size(); ++i)
      if (dia->signals()[i].name == "cmd.y") s = static_cast<int>(i);
    ASSERT_GE(s, 0);
    ex.scan();
    long long allocs = 0;
    {
      CountAllocations count;
      for (int i = 0; i < 5000; ++i) {
        if (i == 4000) ex.force(s, 0, std::numeric_limits<double>::quiet_NaN());  // -> policy fault, write_safe
        ex.scan();
      }
      allocs = count.count();
    }
    EXPECT_EQ(allocs, 0) << valve;
    EXPECT_TRUE(ex.fault().active) << valve;
  }
}

// A threaded task's jobs, inline (sim) and on their own thread: no allocation on either side, and
// a force posted from outside the scan is applied without one too.
TEST(ScanPath, NoAllocationWithAThreadedTask) {
  auto d = plcrt::testing::compile_yaml(R"(
period: 1 ms
tasks: {slow: {period: 5 ms, thread: true}}
blocks:
  wave: {type: signal.sine, amplitude: 1.0, frequency: 3 Hz}
  to_slow: {type: rate.hold, task: slow, in: wave.y}
  f: {type: discrete.filter1, tau: 20 ms, task: slow, in: to_slow.y}
  to_fast: {type: rate.hold, in: f.y}
)");
  ASSERT_TRUE(d);
  int f = -1, e = -1;
  std::string err;
  ASSERT_TRUE(d->resolve_signal("f.y", f, e, err)) << err;
  for (bool threads : {false, true}) {
    Executor ex(*d);
    if (threads) ex.start_task_threads(0);
    ex.scan();
    long long allocs = 0;
    {
      CountAllocations count;
      for (int i = 0; i < 5000; ++i) {
        if (i == 2500) ex.post(Executor::Request{Executor::Request::Kind::Force, f, 0, 0.5});
        // Before a scan that publishes, the job has ended (it would only be late otherwise).
        if (ex.tick() % 5 == 0)
          while (!ex.at_hand_over_point()) std::this_thread::yield();
        ex.scan();
      }
      allocs = count.count();
    }
    EXPECT_EQ(allocs, 0) << (threads ? "threads" : "inline");
    EXPECT_EQ(ex.task_late(1), 0u);
    EXPECT_EQ(ex.value(f), 0.5);
  }
}
