// The contract every registered block type and I/O module type keeps (DESIGN.md, issue 2):
// builds from its documented example, ports as declared, no heap allocation in a scan, and
// bitwise-identical results on a rerun. Allocations are counted by the replaced global
// operator new of plcrt_test_alloc.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "alloc_counter.hpp"
#include "harness.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/changeover.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/retain.hpp"
#include "plcrt/runtime/scan_loop.hpp"
#include "plcrt/runtime/tuning.hpp"

using namespace plcrt;

namespace {

const IoRegistry& io_registry() {
  static const IoRegistry r = [] {
    IoRegistry x;
    register_standard_io(x);
    return x;
  }();
  return r;
}

// A diagram holding one instance of each given block type (from its example), every input fed
// by a constant of the right size, and one instance of each I/O module type.
DiagramSpec all_types_spec(const std::vector<std::string>& types, bool with_modules) {
  const Registry& reg = plcrt::testing::standard_registry();
  DiagramSpec spec;
  spec.name = "all_types";
  spec.base_period = 0.001;
  auto file = std::make_shared<const std::string>("<contract>");
  int n = 0;
  for (const auto& tname : types) {
    const BlockType& t = *reg.find(tname);
    Diagnostics diag;
    auto probe = build_example(t, spec.base_period, diag, PLCRT_SOURCE_DIR);
    if (!probe) continue;  // reported by the per-type test
    BlockSpec bs;
    bs.name = "b" + std::to_string(++n);
    bs.type = t.name;
    bs.mark = SourceMark{file, n, 1};
    bs.base_dir = PLCRT_SOURCE_DIR;
    for (const auto& [k, v] : t.example) {
      Node node;
      parse_flow(v, bs.mark, node);
      bs.params.push_back({k, bs.mark, node});
    }
    for (std::size_t i = 0; i < probe->inputs().size(); ++i) {
      BlockSpec c;
      c.name = bs.name + "_in" + std::to_string(i);
      c.type = "math.constant";
      c.mark = bs.mark;
      Node list = Node::list(bs.mark);
      for (int e = 0; e < probe->inputs()[i].size; ++e) {
        double v = 0;
        if (i < t.example_inputs.size() && static_cast<std::size_t>(e) < t.example_inputs[i].size())
          v = t.example_inputs[i][static_cast<std::size_t>(e)];
        list.push(Node::scalar(std::to_string(v), bs.mark));
      }
      c.params.push_back({"value", bs.mark, list});
      spec.blocks.push_back(std::move(c));
      bs.inputs.push_back({probe->inputs()[i].name, -1, PortRef{bs.name + "_in" + std::to_string(i), "y", bs.mark}});
    }
    spec.blocks.push_back(std::move(bs));
  }
  if (with_modules) {
    for (const auto& mname : io_registry().names()) {
      const IoModuleType& t = *io_registry().find(mname);
      Diagnostics diag;
      auto probe = build_example(t, spec.base_period, diag, PLCRT_SOURCE_DIR);
      if (!probe) continue;
      ModuleSpec ms;
      ms.name = "m" + std::to_string(++n);
      ms.type = t.name;
      ms.mark = SourceMark{file, n, 1};
      ms.base_dir = PLCRT_SOURCE_DIR;
      for (const auto& [k, v] : t.example) {
        Node node;
        parse_flow(v, ms.mark, node);
        ms.params.push_back({k, ms.mark, node});
      }
      for (const auto& c : probe->channels()) {
        if (c.dir != Direction::Output) continue;
        BlockSpec src;
        src.name = ms.name + "_" + c.name;
        src.type = "math.constant";
        src.mark = ms.mark;
        Node list = Node::list(ms.mark);
        for (int e = 0; e < c.size; ++e) list.push(Node::scalar(std::to_string(c.safe_value), ms.mark));
        src.params.push_back({"value", ms.mark, list});
        spec.blocks.push_back(std::move(src));
        ms.inputs.push_back({c.name, -1, PortRef{ms.name + "_" + c.name, "y", ms.mark}});
      }
      spec.modules.push_back(std::move(ms));
    }
  }
  return spec;
}

// Bitwise equality; an empty span may have a null data pointer, which memcmp must not see.
bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::unique_ptr<Diagram> compile(const DiagramSpec& spec) {
  Diagnostics diag;
  Compiler c(plcrt::testing::standard_registry(), &io_registry());
  auto d = c.compile(spec, diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

}  // namespace

TEST(Contract, EveryBlockTypeBuildsFromItsExampleWithDeclaredPorts) {
  const Registry& reg = plcrt::testing::standard_registry();
  ASSERT_GE(reg.size(), 20u);
  for (const auto& name : reg.names()) {
    SCOPED_TRACE(name);
    const BlockType& t = *reg.find(name);
    EXPECT_FALSE(t.summary.empty());
    EXPECT_FALSE(t.doc.empty());
    EXPECT_FALSE(t.reference.empty());
    for (const auto& p : t.params) EXPECT_FALSE(p.doc.empty()) << "parameter " << p.name;
    Diagnostics diag;
    auto b = build_example(t, 0.001, diag, PLCRT_SOURCE_DIR);
    if (!b) {
      ADD_FAILURE() << "the example does not build: " << diag.str();
      continue;
    }
    std::set<std::string> seen;
    for (const auto& p : b->inputs()) {
      EXPECT_GT(p.size, 0) << p.name;
      EXPECT_TRUE(seen.insert("in:" + p.name).second) << "duplicate input " << p.name;
    }
    for (const auto& p : b->outputs()) {
      EXPECT_GT(p.size, 0) << p.name;
      EXPECT_TRUE(seen.insert("out:" + p.name).second) << "duplicate output " << p.name;
    }
    EXPECT_GE(b->state_reals(), 0);
    EXPECT_EQ(b->input_index("no such port"), -1);
  }
}

TEST(Contract, EveryModuleTypeBuildsFromItsExample) {
  for (const auto& name : io_registry().names()) {
    SCOPED_TRACE(name);
    const IoModuleType& t = *io_registry().find(name);
    EXPECT_FALSE(t.summary.empty());
    Diagnostics diag;
    auto m = build_example(t, 0.001, diag, PLCRT_SOURCE_DIR);
    if (!m) {
      ADD_FAILURE() << "the example does not build: " << diag.str();
      continue;
    }
    for (const auto& c : m->channels()) EXPECT_GT(c.size, 0) << c.name;
  }
}

TEST(Contract, EveryBlockTypeRunsWithoutAllocationAndRerunsBitIdentically) {
  const Registry& reg = plcrt::testing::standard_registry();
  for (const auto& name : reg.names()) {
    SCOPED_TRACE(name);
    auto spec = all_types_spec({name}, false);
    auto d1 = compile(spec);
    auto d2 = compile(spec);
    if (!d1 || !d2) continue;
    Executor e1(*d1), e2(*d2);
    long long allocs = 0;
    {
      plcrt::testing::CountAllocations count;
      for (int k = 0; k < 10000; ++k) {
        e1.scan();
        e2.scan();
      }
      allocs = count.count();
    }
    EXPECT_EQ(allocs, 0) << "heap allocations during 20000 scans";
    EXPECT_FALSE(e1.fault().active) << e1.fault_message();
    ASSERT_EQ(e1.arena().size(), e2.arena().size());
    EXPECT_TRUE(same_bits(e1.arena(), e2.arena()));
    EXPECT_TRUE(same_bits(e1.state_reals(), e2.state_reals()));
  }
}

TEST(Contract, DiagramWithEveryTypeAndEveryModuleScansWithoutAllocation) {
  auto spec = all_types_spec(plcrt::testing::standard_registry().names(), true);
  auto d = compile(spec);
  ASSERT_TRUE(d);
  plcrt::testing::Rig rig(*d);
  Executor& ex = rig.ex();
  ex.scan();  // first scan outside the count: nothing is lazily allocated, but be fair to caches
  long long allocs = 0;
  {
    plcrt::testing::CountAllocations count;
    for (int k = 0; k < 10000; ++k) ex.scan();
    allocs = count.count();
  }
  EXPECT_EQ(allocs, 0);
  EXPECT_FALSE(ex.fault().active) << ex.fault_message();
  // The count is real: the same counter sees an allocation outside the scan.
  {
    plcrt::testing::CountAllocations count;
    auto* p = new std::vector<double>(10);
    allocs = count.count();
    delete p;
  }
  EXPECT_GE(allocs, 1);
}

namespace {

// Candidate new values for a tunable parameter, in diagram syntax: near the current one, inside
// the declared bounds. The first one the block accepts is used.
std::vector<std::string> candidates(const ParamSpec& ps, const ParamValue& v) {
  auto inside = [&](double x) {
    if (!std::isfinite(x)) return false;
    if (ps.min && (ps.min_exclusive ? x <= *ps.min : x < *ps.min)) return false;
    if (ps.max && x > *ps.max) return false;
    return true;
  };
  auto scalar = [&](double cur) {
    std::vector<double> xs{cur * 1.1, cur * 0.9, cur + 0.1, cur - 0.1, cur + 1, cur - 1};
    if (ps.min && ps.max) xs.push_back(0.5 * (*ps.min + *ps.max));
    std::vector<double> ok;
    for (double x : xs)
      if (x != cur && inside(x)) ok.push_back(x);
    return ok;
  };
  std::vector<std::string> out;
  switch (v.kind) {
    case ParamKind::Real:
      for (double x : scalar(v.real)) out.push_back(ParamValue{.kind = ParamKind::Real, .real = x}.str());
      break;
    case ParamKind::Int:
      for (long long x : {v.integer + 1, v.integer - 1, v.integer * 2})
        if (x != v.integer && inside(static_cast<double>(x))) out.push_back(std::to_string(x));
      break;
    case ParamKind::Bool: out.push_back(v.boolean ? "false" : "true"); break;
    case ParamKind::Enum:
      for (const auto& c : ps.choices)
        if (c != v.text()) out.push_back(c);
      break;
    case ParamKind::Vector:
      for (double f : {1.1, 0.9}) {
        ParamValue w = v;
        for (auto& x : w.vec_mut()) x = x == 0 ? 0.1 : x * f;
        out.push_back(w.str());
      }
      break;
    case ParamKind::Matrix:
      for (double f : {1.1, 0.9}) {
        ParamValue w = v;
        for (auto& x : w.mat_mut().data) x *= f;
        out.push_back(w.str());
      }
      break;
    case ParamKind::String:
    case ParamKind::Tree: break;  // re-posted as they are (the rebuild is what is under test)
  }
  return out;
}

}  // namespace

// Every parameter marked tunable, of every block type, changes during a run: accepted,
// applied at the next scan (not before), with no heap allocation on the scan path, and the
// replaced block handed back to be freed off the scan thread.
TEST(Contract, EveryTunableParameterChangesWhileRunning) {
  const Registry& reg = plcrt::testing::standard_registry();
  auto spec = all_types_spec(reg.names(), false);
  auto d = compile(spec);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager stager(ex);
  ex.scan();
  int changed = 0;
  std::set<std::string> types_with_tunables;
  for (std::size_t b = 0; b < d->blocks().size(); ++b) {
    const auto& cb = d->blocks()[b];
    if (!cb.type_info || cb.name.find("_in") != std::string::npos) continue;
    for (const auto& ps : cb.type_info->params) {
      if (!ps.tunable) continue;
      types_with_tunables.insert(cb.type);
      const ParamValue& cur = stager.params(static_cast<int>(b)).get(ps.name);
      TuneResult r;
      std::string tried;
      if (cur.kind == ParamKind::Tree || cur.kind == ParamKind::String) {
        Node n = cur.kind == ParamKind::Tree ? *cur.tree() : Node::scalar(cur.text(), cur.mark);
        r = stager.set(static_cast<int>(b), ps.name, n);
        tried = "(the same value)";
      } else {
        for (const auto& text : candidates(ps, cur)) {
          r = stager.set(cb.name, ps.name, text);
          tried += " " + text + (r.accepted ? "" : " [" + r.reason + "]");
          if (r.accepted) break;
        }
      }
      ASSERT_TRUE(r.accepted) << cb.type << "." << ps.name << " (now " << cur.str() << "): no value accepted; tried" << tried;
      const Block* before = &ex.active_block(static_cast<int>(b));
      const auto applied = ex.swaps_applied();
      EXPECT_EQ(stager.pending(), 1u);
      long long allocs = 0;
      {
        plcrt::testing::CountAllocations count;
        ex.scan();
        allocs = count.count();
      }
      EXPECT_EQ(allocs, 0) << cb.type << "." << ps.name << ": the scan that swapped it in allocated";
      EXPECT_EQ(ex.swaps_applied(), applied + 1) << cb.type << "." << ps.name;
      EXPECT_NE(&ex.active_block(static_cast<int>(b)), before) << cb.type << "." << ps.name << ": not applied at the next scan";
      EXPECT_EQ(stager.pending(), 0u);
      EXPECT_FALSE(ex.fault().active) << cb.type << "." << ps.name << ": " << ex.fault_message();
      stager.collect();
      ++changed;
    }
  }
  EXPECT_GT(changed, 40);  // the library has dozens of tunables; a lost tunable flag shows here
  EXPECT_GT(types_with_tunables.size(), 20u);
}

// A structural parameter is refused with the reason, and nothing is staged.
TEST(Contract, StructuralParametersAreRefusedWhileRunning) {
  const Registry& reg = plcrt::testing::standard_registry();
  auto spec = all_types_spec({"math.saturation", "control.pid"}, false);
  auto d = compile(spec);
  ASSERT_TRUE(d);
  Executor ex(*d);
  ParamStager stager(ex);
  int sat = -1;
  for (std::size_t b = 0; b < d->blocks().size(); ++b)
    if (d->blocks()[b].type == "math.saturation") sat = static_cast<int>(b);
  ASSERT_GE(sat, 0);
  const auto name = d->blocks()[static_cast<std::size_t>(sat)].name;
  TuneResult r = stager.set(name, "width", "5");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("structural"), std::string::npos) << r.reason;
  r = stager.set(name, "uper", "5");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("did you mean 'upper'"), std::string::npos) << r.reason;
  r = stager.set("nosuch", "upper", "5");
  EXPECT_FALSE(r.accepted);
  r = stager.set(name, "upper", "lots");
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(stager.pending(), 0u);
  (void)reg;
}

// An online change and a retain capture on the scan thread: the swap (state, signals and forces
// copied by Executor::adopt, the profile swapped), a rollback, and the capture allocate nothing.
TEST(Contract, OnlineChangeAndRetainCaptureDoNotAllocateOnTheScanThread) {
  const char* a_text = R"(
period: 1 ms
retain: [i, pid]
blocks:
  t: {type: signal.ramp, slope: 1}
  i: {type: discrete.integrator, gain: 1, method: forward_euler, in: t.y}
  pid: {type: control.pid, kp: 1, ki: 1, in: {r: t.y, y: i.y}}
)";
  const std::string b_text = std::string(a_text) + "  late: {type: signal.step, time: 60 ms, initial: 0, final: 1e308}\n"
                                                   "  boom: {type: math.gain, k: 1e10, in: late.y}\n";
  Diagnostics diag;
  auto a = plcrt::testing::compile_yaml(a_text, diag);
  auto b = plcrt::testing::compile_yaml(b_text, diag);
  ASSERT_TRUE(a && b) << diag.str();
  Executor ea(*a), eb(*b), ec(*b);
  const StateDiff d = diff_diagrams(*a, *b);
  const RetainPlan plan(*a);
  RetainCapture cap(plan);
  struct Hooks final : ScanHooks {
    std::atomic<Changeover*>* slot = nullptr;
    Changeover* c = nullptr;
    RetainCapture* cap = nullptr;
    void after_scan(Executor& ex, std::int64_t, ScanResult) override {
      if (ex.tick() == 20 && c->status.load() == Changeover::Pending) slot->store(c);
      if (ex.tick() == 10) cap->request();
      cap->capture(ex);
    }
  };
  std::atomic<Changeover*> slot{nullptr};
  Changeover commit, rollback;
  commit.next = &eb;
  commit.diff = &d;
  commit.watch_scans = 10;
  commit.profile = std::make_unique<ScanStats::Profile>(b->blocks().size(), 0);
  Hooks h;
  h.slot = &slot;
  h.c = &commit;
  h.cap = &cap;
  commit.hooks = &h;
  ScanStats stats(a->blocks().size(), 0);
  FakeClock clock;
  LoopOptions opt;
  opt.max_scans = 100;
  std::atomic<bool> stop{false};
  long long allocs = 0;
  LoopResult r;
  {
    plcrt::testing::CountAllocations count;
    r = run_scan_loop(ea, clock, opt, &stats, &h, stop, nullptr, &slot);
    allocs = count.count();
  }
  EXPECT_EQ(allocs, 0) << "heap allocations in 100 scans with a swap and a capture";
  EXPECT_EQ(commit.status.load(), Changeover::Committed);
  EXPECT_TRUE(cap.ready());
  // eb faults at t = 60 ms: as a change from a fresh copy of a it is rolled back, allocation-free.
  Executor ea2(*a);
  const StateDiff d2 = diff_diagrams(*a, *b);
  rollback.next = &ec;
  rollback.diff = &d2;
  rollback.watch_scans = 1000;
  rollback.profile = std::make_unique<ScanStats::Profile>(b->blocks().size(), 0);
  rollback.hooks = &h;
  h.c = &rollback;
  opt.max_scans = 200;
  {
    plcrt::testing::CountAllocations count;
    r = run_scan_loop(ea2, clock, opt, &stats, &h, stop, nullptr, &slot);
    allocs = count.count();
  }
  EXPECT_EQ(allocs, 0) << "heap allocations in 200 scans with a swap and a rollback";
  EXPECT_EQ(rollback.status.load(), Changeover::RolledBack);
  EXPECT_EQ(r.current, &ea2);
}
