// Compiler rules, each with its diagnostic text pinned. Diagrams are written as YAML text and
// go through the real loader, as a user's file would.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/executor.hpp"

using namespace plcrt;

namespace {

std::string compile_errors(const std::string& yaml) {
  Diagnostics diag;
  Node root;
  if (!read_yaml_text(yaml, "d.yaml", root, diag)) return diag.str();
  DiagramDoc doc;
  if (!load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) return diag.str();
  auto d = build_diagram(doc, plcrt::testing::standard_registry(), nullptr, diag);
  return diag.str();
}

std::unique_ptr<Diagram> compile_ok(const std::string& yaml) {
  Diagnostics diag;
  Node root;
  DiagramDoc doc;
  EXPECT_TRUE(read_yaml_text(yaml, "d.yaml", root, diag)) << diag.str();
  EXPECT_TRUE(load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) << diag.str();
  auto d = build_diagram(doc, plcrt::testing::standard_registry(), nullptr, diag);
  EXPECT_TRUE(d) << diag.str();
  return d;
}

}  // namespace

TEST(Compiler, AlgebraicLoopPrintsTheWholeCycle) {
  EXPECT_EQ(compile_errors(R"(
blocks:
  a: {type: math.gain, k: 1, in: c.y}
  b: {type: math.gain, k: 2, in: a.y}
  c: {type: math.sum, signs: "+-", in: [b.y, src.y]}
  src: {type: math.constant, value: 1}
)"),
            "d.yaml:3:3: error: algebraic loop through 3 blocks: 'a' (math.gain) --a.y--> b.u, 'b' (math.gain) --b.y--> c.u1, "
            "'c' (math.sum) --c.y--> a.u; every block on it feeds its input straight through: break the loop with a block "
            "that holds state (discrete.unit_delay, discrete.integrator, or a plant)\n");
}

TEST(Compiler, LoopThroughAStateBlockIsFine) {
  auto d = compile_ok(R"(
blocks:
  sum: {type: math.sum, signs: "+-", in: [src.y, z.y]}
  z: {type: discrete.unit_delay, in: sum.y}
  src: {type: math.constant, value: 1}
)");
  ASSERT_TRUE(d);
  // z has no feedthrough, so it runs first; then src (file order) feeds sum.
  std::vector<std::string> order;
  for (int b : d->order()) order.push_back(d->blocks()[static_cast<std::size_t>(b)].name);
  EXPECT_EQ(order, (std::vector<std::string>{"z", "src", "sum"}));
  Executor ex(*d);
  // x_{k+1} = 1 - x_k from x_0 = 0: 0, 1, 0, 1 ...
  std::vector<double> seen;
  for (int k = 0; k < 4; ++k) {
    ex.scan();
    seen.push_back(ex.value(d->blocks()[static_cast<std::size_t>(d->find_block("z"))].output_signal[0]));
  }
  EXPECT_EQ(seen, (std::vector<double>{0, 1, 0, 1}));
}

// Every block's ports are views of one array, reserved for a port in and a port out of each
// block; blocks with more move it while they are added, and the views of those before must move
// with it (here at t: 12 ports for 4 blocks).
TEST(Compiler, BlocksWithMorePortsThanReservedAreWiredAsWritten) {
  auto d = compile_ok(R"(
blocks:
  a: {type: math.constant, value: 1}
  b: {type: math.constant, value: 2}
  s: {type: math.sum, signs: "++++", in: [a.y, b.y, a.y, b.y]}
  t: {type: math.sum, signs: "+-++", in: [s.y, a.y, b.y, s.y]}
)");
  ASSERT_TRUE(d);
  std::vector<std::string> from;
  for (const auto& cb : d->blocks())
    for (int sig : cb.input_signal) from.push_back(cb.name + "<-" + d->signals()[static_cast<std::size_t>(sig)].name);
  EXPECT_EQ(from, (std::vector<std::string>{"s<-a.y", "s<-b.y", "s<-a.y", "s<-b.y", "t<-s.y", "t<-a.y", "t<-b.y", "t<-s.y"}));
  Executor ex(*d);
  ex.scan();
  const auto& t = d->blocks()[static_cast<std::size_t>(d->find_block("t"))];
  EXPECT_EQ(ex.value(t.output_signal[0]), 6.0 - 1.0 + 2.0 + 6.0);
}

TEST(Compiler, StableOrderTiesBrokenByFileOrder) {
  auto d = compile_ok(R"(
blocks:
  c: {type: math.constant, value: 3}
  a: {type: math.constant, value: 1}
  g2: {type: math.gain, k: 2, in: a.y}
  b: {type: math.constant, value: 2}
  g1: {type: math.gain, k: 2, in: c.y}
)");
  ASSERT_TRUE(d);
  std::vector<std::string> order;
  for (int b : d->order()) order.push_back(d->blocks()[static_cast<std::size_t>(b)].name);
  EXPECT_EQ(order, (std::vector<std::string>{"c", "a", "g2", "b", "g1"}));
}

TEST(Compiler, WiringErrorsAllReportedInOneRun) {
  EXPECT_EQ(compile_errors(R"(
blocks:
  src: {type: math.constant, value: [1, 2]}
  g: {type: math.gain, k: 2, in: src.y}
  s: {type: math.sum, in: {u1: g.y, u1x: g.y}}
  t: {type: math.gain, k: 1, in: nosuch.y}
  w: {type: math.gain, k: 1, in: src.out}
)"),
            "d.yaml:4:34: error: size mismatch: 'src.y' has 2 elements but input 'u' of block 'g' (math.gain) takes 1\n"
            "d.yaml:5:42: error: block 's' (math.sum) has no input 'u1x'; did you mean 'u1'?; inputs: 'u1' and 'u2'\n"
            "d.yaml:5:3: error: input 'u2' of block 's' (math.sum) is not connected (size 1)\n"
            "d.yaml:6:34: error: input 'u' of block 't' refers to unknown block 'nosuch'\n"
            "d.yaml:7:34: error: input 'u' of block 'w': block 'src' (math.constant) has no output 'out'; outputs: 'y'\n");
}

TEST(Compiler, DoubleDrivenInput) {
  EXPECT_EQ(compile_errors(R"(
blocks:
  a: {type: math.constant, value: 1}
  g: {type: math.gain, k: 2, in: [a.y, a.y]}
)"),
            "d.yaml:4:40: error: block 'g' (math.gain) has 1 input ('u'); input #2 is one too many\n");
  EXPECT_EQ(compile_errors(R"(
blocks:
  a: {type: math.constant, value: 1}
  s: {type: math.sum}
  g: {type: math.gain, k: 2, in: {u: a.y}}
  h: {type: math.gain, k: 2, in: [a.y]}
  x: {type: math.sum, in: {u1: a.y, u2: a.y}}
)"),
            "d.yaml:4:3: error: input 'u1' of block 's' (math.sum) is not connected (size 1)\n"
            "d.yaml:4:3: error: input 'u2' of block 's' (math.sum) is not connected (size 1)\n");
}

TEST(Compiler, UnknownTypeSuggestsAndUnknownParameterLists) {
  EXPECT_EQ(compile_errors(R"(
blocks:
  a: {type: math.gian, k: 1}
  b: {type: math.gain, kk: 1}
)"),
            "d.yaml:3:13: error: unknown block type 'math.gian'; did you mean 'math.gain'? (`plcrt blocks` lists all " +
                std::to_string(plcrt::testing::standard_registry().size()) +
                " types)\n"
                "d.yaml:4:24: error: unknown parameter 'kk' for block 'b' (math.gain); did you mean 'k'? (parameters: 'k', 'width' "
                "and 'mode')\n"
                "d.yaml:4:3: error: missing parameter 'k' (matrix) for block 'b' (math.gain): gain: number, row, or matrix (list of rows)\n");
}

TEST(Compiler, ParameterKindsAndUnitsChecked) {
  EXPECT_EQ(compile_errors(R"(
blocks:
  p: {type: plant.fopdt, tau: 5 mm, delay: -1 s}
)"),
            "d.yaml:3:31: error: parameter 'tau': unit 'mm' (m) does not fit; expected s (s), e.g. '1 ms', '20 us', '2 s'\n"
            "d.yaml:3:44: error: parameter 'delay': -1 is out of range; expected >= 0 s\n");
}

TEST(Compiler, RateCrossingNeedsATransition) {
  EXPECT_EQ(compile_errors(R"(
tasks: {slow: 10 ms}
blocks:
  a: {type: math.constant, value: 1}
  g: {type: math.gain, k: 2, task: slow, in: a.y}
)"),
            "d.yaml:5:46: error: rate crossing without a rate transition: 'a.y' (task 'base') drives block 'g' (task 'slow'); "
            "put a rate.hold or rate.delay block between them\n");
  EXPECT_EQ(compile_errors(R"(
period: 1 ms
tasks: {slow: 2.5 ms}
blocks:
  a: {type: math.constant, value: 1}
)"),
            "d.yaml:3:9: error: task 'slow': period 0.002500 s is not a positive integer multiple of the base period 0.001000 s\n");
}
