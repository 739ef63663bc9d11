// fuzzy.system: inline YAML rule bases (rules as strings and as a table), file rule bases, the
// seed 002 controller (loads, antisymmetric surface), faults, and no allocation in the scan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <new>

#include "alloc_counter.hpp"
#include "harness.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

using plcrt::BlockStatus;
using plcrt::testing::BlockHarness;
using namespace plcrt::fuzzy;

namespace {
const char* kYaml = R"(type: mamdani
defuzz: centroid
inputs:
  e:  {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
  de: {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
outputs:
  u:  {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
table:
  rows: e
  cols: de
  output: u
  cells:
    - [P, P, Z]
    - [P, Z, N]
    - [Z, N, N]
)";

bool tree_spec(const std::string& yaml, FisSpec& f, plcrt::Diagnostics& d) {
  plcrt::Node n;
  if (!plcrt::read_yaml_text(yaml, "rb.yaml", n, d)) return false;
  return read_fis_tree(n, f, d);
}

std::unique_ptr<plcrt::Block> build_inline(const std::string& yaml, plcrt::Diagnostics& d) {
  auto n = std::make_shared<plcrt::Node>();
  if (!plcrt::read_yaml_text(yaml, "rb.yaml", *n, d)) return nullptr;
  plcrt::ParamSet ps;
  plcrt::ParamValue tree;
  tree.kind = plcrt::ParamKind::Tree;
  tree.payload = n;
  tree.mark = n->mark();
  ps.put("fis", tree);
  plcrt::ParamValue file;
  file.kind = plcrt::ParamKind::String;
  ps.put("file", file);
  plcrt::ParamValue mode;
  mode.kind = plcrt::ParamKind::Enum;
  mode.payload = std::string("auto");
  ps.put("defuzz_mode", mode);
  plcrt::ParamValue res;
  res.kind = plcrt::ParamKind::Int;
  res.integer = 1001;
  ps.put("resolution", res);
  const auto* bt = plcrt::testing::standard_registry().find("fuzzy.system");
  return bt->factory(ps, plcrt::BlockContext{"fz", {}, 0.001, 0.001}, d);
}
}  // namespace

TEST(FuzzyTree, TableAndRuleStringsGiveTheSameSystem) {
  FisSpec a, b;
  plcrt::Diagnostics d;
  ASSERT_TRUE(tree_spec(kYaml, a, d)) << d.str();
  std::string rules_yaml = kYaml;
  rules_yaml = rules_yaml.substr(0, rules_yaml.find("table:")) +
               "rules:\n"
               "  - if e is N and de is N then u is P\n  - if e is N and de is Z then u is P\n"
               "  - if e is N and de is P then u is Z\n  - if e is Z and de is N then u is P\n"
               "  - if e is Z and de is Z then u is Z\n  - if e is Z and de is P then u is N\n"
               "  - if e is P and de is N then u is Z\n  - if e is P and de is Z then u is N\n"
               "  - if e is P and de is P then u is N\n";
  ASSERT_TRUE(tree_spec(rules_yaml, b, d)) << d.str();
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.rules.size(), 9u);
  // A .fis export of the tree-read system reads back equal.
  FisSpec c;
  ASSERT_TRUE(read_fis_text(write_fis(a), "x.fis", c, d)) << d.str();
  c.name = a.name;
  EXPECT_TRUE(a == c);
}

TEST(FuzzyTree, ErrorsPointIntoTheYaml) {
  FisSpec f;
  plcrt::Diagnostics d;
  std::string bad = kYaml;
  bad.replace(bad.find("[Z, N, N]"), 9, "[Z, N, NN]");
  bad.replace(bad.find("defuzz: centroid"), 16, "defuzz: centriod");
  EXPECT_FALSE(tree_spec(bad, f, d));
  const std::string e = d.str();
  EXPECT_NE(e.find("rb.yaml:2:9: error: unknown defuzzification 'centriod'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'centroid'"), std::string::npos) << e;
}

TEST(FuzzySystemBlock, InlineRuleBaseRunsAndFaults) {
  plcrt::Diagnostics d;
  auto b = build_inline(kYaml, d);
  ASSERT_TRUE(b) << d.str();
  ASSERT_EQ(b->inputs().size(), 2u);
  EXPECT_EQ(b->inputs()[1].name, "de");
  EXPECT_EQ(b->outputs()[0].name, "u");
  std::vector<double> work(static_cast<std::size_t>(b->work_reals()));
  double e = 0.0, de = 0.0, u = 99.0;
  std::vector<std::span<const double>> in = {{&e, 1}, {&de, 1}};
  std::vector<std::span<double>> out = {{&u, 1}};
  EXPECT_EQ(b->output({}, in, {}, out, work), BlockStatus::Ok);
  EXPECT_NEAR(u, 0.0, 1e-15);  // only (Z, Z) -> Z fires: centroid of a symmetric triangle
  e = -1.0;
  de = -1.0;
  b->output({}, in, {}, out, work);
  // only (N, N) -> P = trimf[0 1 2] cut to the range [-1, 1]: right triangle 0..1, centroid 2/3.
  EXPECT_NEAR(u, 2.0 / 3.0, 1e-15);
  e = std::nan("");
  EXPECT_EQ(b->output({}, in, {}, out, work), BlockStatus::NonFiniteInput);
  EXPECT_TRUE(std::isfinite(u));
}

TEST(FuzzySystemBlock, FileParamAndErrors) {
  BlockHarness h("fuzzy.system", {{"file", "diagrams/examples/fuzzy/seed002_position.fis"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  EXPECT_EQ(h.block().inputs()[0].name, "erropos");
  h.set_input(0, 0.0);
  h.set_input(1, 0.0);
  ASSERT_EQ(h.step(), BlockStatus::Ok);
  EXPECT_NEAR(h.y(), 2048.0, 1e-9);  // (ZR, ZR) -> ZR = trimf[1408 2048 2688] alone
  const std::string none = plcrt::testing::build_errors("fuzzy.system", {});
  EXPECT_NE(none.find("no rule base; expected exactly one of 'fis' (inline rule base) or 'file'"), std::string::npos) << none;
  const std::string missing = plcrt::testing::build_errors("fuzzy.system", {{"file", "nope.fis"}});
  EXPECT_NE(missing.find("cannot open rule-base file"), std::string::npos) << missing;
  const std::string ext = plcrt::testing::build_errors("fuzzy.system", {{"file", "x.txt"}});
  EXPECT_NE(ext.find("unknown extension; expected .fis (MATLAB) or .fll (fuzzylite)"), std::string::npos) << ext;
}

// Seed 002 §3.3 controller: loads; the surface is antisymmetric about mid-scale (Fig. 13 with the
// OCR fixes is antisymmetric, the terms are mirror images), monotone non-decreasing in the error
// along de = 0 (larger error, larger command), and spans a good part of the DAC range.
TEST(FuzzySeed002, SurfaceIsAntisymmetricAndSensible) {
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_rule_base_file(std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/fuzzy/seed002_position.fis", f, d))
      << d.str();
  Engine e(f, 2001);
  EXPECT_TRUE(e.exact(0));  // S/Z output terms and triangles: the piecewise-quadratic closed form
  // The closed form against the sampled path at 200,001 points (MATLAB's discrete formulas
  // converge to the integral at O(h): 1e-4 of the range bounds it).
  const Engine sampled(f, 200001, Engine::Mode::Matlab);
  for (int i = -8; i <= 8; i += 3)
    for (int j = -8; j <= 8; j += 2)
      EXPECT_NEAR(e({i / 8.0, j / 8.0})[0], sampled({i / 8.0, j / 8.0})[0], 1e-4 * 4096) << i << "," << j;
  double lo = 1e9, hi = -1e9;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) {
      const double x = i / 10.0, y = j / 10.0;
      const double u = e({x, y})[0], v = e({-x, -y})[0];
      EXPECT_NEAR(u - 2048.0, -(v - 2048.0), 1e-6) << x << "," << y;
      EXPECT_GE(u, 0.0);
      EXPECT_LE(u, 4096.0);
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  EXPECT_LT(lo, 1000.0);
  EXPECT_GT(hi, 3000.0);
  double prev = -1.0;
  for (int i = -20; i <= 20; ++i) {
    const double u = e({i / 20.0, 0.0})[0];
    EXPECT_GE(u, prev - 1e-9) << i;
    prev = u;
  }
}

// The scan allocates nothing: count global operator new calls (plcrt_test_alloc) around
// 10,000 evaluations.

TEST(FuzzySystemBlock, NoAllocationInTheScan) {
  BlockHarness h("fuzzy.system", {{"file", "diagrams/examples/fuzzy/seed002_position.fis"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(tree_spec(kYaml, f, d));
  Engine e(f);
  std::vector<double> work(e.work_size()), in(2), out(1);
  h.set_input(0, 0.3);
  h.set_input(1, -0.2);
  long long allocs = 0;
  {
    plcrt::testing::CountAllocations count;
    for (int k = 0; k < 10000; ++k) {
      in[0] = std::sin(k * 0.01);
      in[1] = std::cos(k * 0.013);
      e.evaluate(in.data(), out.data(), work);
    }
    allocs = count.count();
  }
  EXPECT_EQ(allocs, 0);
}
