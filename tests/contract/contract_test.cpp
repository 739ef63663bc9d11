// The contract every registered block type and I/O module type keeps (DESIGN.md, issue 2):
// builds from its documented example, ports as declared, no heap allocation in a scan, and
// bitwise-identical results on a rerun. Allocations are counted by the replaced global
// operator new of plcrt_test_alloc.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "alloc_counter.hpp"
#include "harness.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/executor.hpp"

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
  Executor ex(*d);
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
