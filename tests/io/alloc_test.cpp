// No heap allocation on the scan path of any module: the global operator new is replaced in
// this test binary and counts while a flag is set; the emulator (both valves) and the cards run
// 5000 scans each, including non-finite commands and write_safe after a fault.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "io_spec.hpp"

// The replaced operators pair malloc with free themselves; GCC cannot see that through the
// inlined operator new and warns (same as tests/contract).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long long> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
    Executor ex(*dia);
    int s = -1;
    for (std::size_t i = 0; i < dia->signals().size(); ++i)
      if (dia->signals()[i].name == "cmd.y") s = static_cast<int>(i);
    ASSERT_GE(s, 0);
    ex.scan();
    g_allocs = 0;
    g_counting = true;
    for (int i = 0; i < 5000; ++i) {
      if (i == 4000) ex.force(s, 0, std::numeric_limits<double>::quiet_NaN());  // -> policy fault, write_safe
      ex.scan();
    }
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0) << valve;
    EXPECT_TRUE(ex.fault().active) << valve;
  }
}
