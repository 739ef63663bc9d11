// The diagram reader and loader: strictness, marks, includes, sub-diagrams, hostile input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

using namespace plcrt;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path p;
  TempDir() {
    p = fs::temp_directory_path() / ("plcrt_loader_" + std::to_string(::getpid()) + "_" +
                                     std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::create_directories(p);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(p / name, std::ios::binary) << text;
    return (p / name).string();
  }
};

std::string load_errors(const std::string& path) {
  Diagnostics diag;
  DiagramDoc doc;
  if (load_diagram(path, plcrt::testing::standard_registry(), doc, diag)) build_diagram(doc, plcrt::testing::standard_registry(), nullptr, diag);
  return diag.str();
}

std::string text_errors(const std::string& yaml) {
  TempDir t;
  std::string p = t.write("d.yaml", yaml);
  std::string e = load_errors(p);
  // Make the message independent of the temporary directory.
  std::string::size_type pos;
  while ((pos = e.find(p)) != std::string::npos) e.replace(pos, p.size(), "d.yaml");
  return e;
}

}  // namespace

TEST(Loader, UnknownAndDuplicateKeys) {
  EXPECT_EQ(text_errors("blocks:\n  a: {type: math.constant, value: 1}\nblcks: {}\nperiod: 1 ms\nperiod: 2 ms\n"),
            "d.yaml:5:1: error: duplicate key 'period' (first at d.yaml:4:1); every key may appear once in a mapping\n");
  EXPECT_EQ(text_errors("blocks:\n  a: {type: math.constant, value: 1}\nblcks: {}\n"),
            "d.yaml:3:1: error: unknown key 'blcks' in the diagram; did you mean 'blocks'? (expected 'plcrt', 'name', 'doc', "
            "'period', 'duration', 'tasks', 'subsystems', 'blocks', 'io', 'metrics', 'plots' or 'retain')\n");
}

TEST(Loader, MissingBlocksAndWrongShapes) {
  EXPECT_EQ(text_errors("period: 1 ms\n"),
            "d.yaml:1:1: error: missing 'blocks': a diagram is a mapping with a 'blocks' key (block name -> {type: ..., in: ..., "
            "parameters})\n");
  EXPECT_EQ(text_errors("- a\n- b\n"), "d.yaml:1:1: error: expected a mapping with a 'blocks' key at the top level, found a list\n");
  EXPECT_EQ(text_errors("blocks:\n  a: 3\n"),
            "d.yaml:2:6: error: block 'a' must be a mapping like {type: math.gain, k: 2, in: src.y}, found a scalar\n");
  EXPECT_EQ(text_errors("blocks:\n  a: {k: 3}\n"),
            "d.yaml:2:3: error: block 'a' needs a 'type' (a block type like 'math.gain', or a subsystem)\n");
  EXPECT_EQ(text_errors("period: fast\nblocks:\n  a: {type: math.constant, value: 1}\n"),
            "d.yaml:1:9: error: 'period': expected a number with unit s, found 'fast'\n");
}

TEST(Loader, YamlSyntaxErrorHasAPosition) {
  EXPECT_EQ(text_errors("blocks:\n  a: {type: math.constant, value: [1, 2}\n"),
            "d.yaml:2:40: error: YAML syntax error: illegal flow end\n");
}

TEST(Loader, HostileFiles) {
  TempDir t;
  EXPECT_EQ(load_errors((t.p / "nope.yaml").string()), (t.p / "nope.yaml").string() + ": error: cannot open '" +
                                                           (t.p / "nope.yaml").string() + "': no such file\n");
  EXPECT_EQ(load_errors(t.p.string()), t.p.string() + ": error: '" + t.p.string() + "' is a directory; expected a file\n");
  std::string empty = t.write("empty.yaml", "");
  EXPECT_EQ(load_errors(empty), empty + ":1:1: error: the file is empty; expected a mapping with a 'blocks' key\n");
  std::string bin = t.write("bin.yaml", std::string("blocks:\n\x00\x01\x02", 11));
  EXPECT_EQ(load_errors(bin), bin + ":2:1: error: not a text file: byte 8 is not valid UTF-8 text; expected a YAML document\n");
  // Deep nesting: 100000 '[' would overflow a naive recursive parser.
  std::string deep = t.write("deep.yaml", "blocks: " + std::string(100000, '['));
  std::string e = load_errors(deep);
  EXPECT_NE(e.find("error: "), std::string::npos);
  EXPECT_NE(e.find("deep"), std::string::npos) << e;
  // A billion-laughs alias bomb must be refused, not expanded.
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  char prev = 'a';
  for (char c = 'b'; c <= 'k'; ++c, ++prev)
    bomb += std::string(1, c) + ": &" + c + " [*" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev +
            ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + "]\n";
  bomb += "blocks: {}\n";
  std::string bp = t.write("bomb.yaml", bomb);
  e = load_errors(bp);
  EXPECT_NE(e.find("expand to more than"), std::string::npos) << e;
  // A huge file is refused before it is read.
  ReadLimits lim;
  lim.max_file_bytes = 1000;
  std::string big = t.write("big.yaml", std::string(2000, '#'));
  Diagnostics diag;
  Node n;
  EXPECT_FALSE(read_yaml_file(big, n, diag, lim));
  EXPECT_EQ(diag.str(), big + ": error: '" + big + "' is 2000 bytes; files larger than 1000 bytes are refused\n");
}

TEST(Loader, IncludesAreRelativeAndCyclesAreErrors) {
  TempDir t;
  fs::create_directories(t.p / "tables");
  t.write("tables/k.yaml", "[[1, 2], [3, 4]]\n");
  t.write("tables/k.csv", "a,b\n1,2\n3,4\n");
  std::string d = t.write("d.yaml",
                          "blocks:\n  src: {type: math.constant, value: [1, 1]}\n"
                          "  g: {type: math.gain, k: {include: tables/k.yaml}, in: src.y}\n"
                          "  h: {type: math.gain, k: {include: tables/k.csv}, in: src.y}\n");
  EXPECT_EQ(load_errors(d), "");
  t.write("a.yaml", "{include: b.yaml}\n");
  t.write("b.yaml", "{include: a.yaml}\n");
  std::string c = t.write("c.yaml", "blocks: {include: a.yaml}\n");
  std::string e = load_errors(c);
  EXPECT_EQ(e, (t.p / "b.yaml").string() + ":1:11: error: include cycle: 'a.yaml' is already being read\n");
  std::string m = t.write("m.yaml", "blocks: {include: missing.yaml}\n");
  EXPECT_EQ(load_errors(m), m + ":1:19: error: cannot open '" + (t.p / "missing.yaml").string() + "': no such file\n");
}

TEST(Loader, SubsystemsFlattenWithPrefixes) {
  Diagnostics diag;
  DiagramDoc doc;
  ASSERT_TRUE(load_diagram(std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/three_axes.yaml", plcrt::testing::standard_registry(), doc, diag))
      << diag.str();
  std::vector<std::string> names;
  for (const auto& b : doc.spec.blocks) names.push_back(b.name);
  EXPECT_EQ(names.size(), 1u + 3u * 5u);
  EXPECT_EQ(names[1], "x/err");
  EXPECT_EQ(names.back(), "z/plant");
  // The instance's output 'pos' resolved to its inner signal in the metrics.
  EXPECT_EQ(doc.metrics[0].signal, "x/plant.y");
  // $kp substituted with the instance value (3.0) for y, the default (2.0) for x.
  for (const auto& b : doc.spec.blocks) {
    if (b.name == "y/p") { EXPECT_EQ(b.params[0].value.text(), "3.0"); }
    if (b.name == "x/p") { EXPECT_EQ(b.params[0].value.text(), "2.0"); }
  }
}

TEST(Loader, SubsystemErrors) {
  EXPECT_EQ(text_errors(R"(
subsystems:
  ax:
    inputs: [ref]
    params: {tau: ~}
    outputs: {y: p.y}
    blocks:
      p: {type: plant.fopdt, tau: $tau, in: $reff}
blocks:
  a: {type: ax, in: {reff: a.y}, tauu: 1}
)"),
            "d.yaml:10:34: error: unknown parameter 'tauu' for subsystem 'ax'; did you mean 'tau'? (parameters: 'tau')\n"
            "d.yaml:10:3: error: instance 'a' of subsystem 'ax' is missing parameter 'tau'\n"
            "d.yaml:10:28: error: subsystem 'ax' has no input 'reff'; did you mean 'ref'?; inputs: 'ref'\n"
            "d.yaml:10:3: error: input 'ref' of instance 'a' (subsystem 'ax') is not connected\n"
            "d.yaml:8:45: error: unknown input '$reff' of subsystem 'ax'; inputs: '$ref'\n");
}

TEST(Loader, OverridesReplaceParameters) {
  Diagnostics diag;
  DiagramDoc doc;
  ASSERT_TRUE(load_diagram(std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/three_axes.yaml", plcrt::testing::standard_registry(), doc, diag));
  std::pair<std::string, Node> o;
  auto file = std::make_shared<const std::string>("--set");
  ASSERT_TRUE(parse_override("x/p.k=7.5", SourceMark{file, 1, 1}, o, diag));
  ASSERT_TRUE(parse_override("nope.k=1", SourceMark{file, 1, 2}, o, diag));
  std::vector<std::pair<std::string, Node>> sets;
  parse_override("x/p.k=7.5", SourceMark{file, 1, 1}, o, diag);
  sets.push_back(o);
  parse_override("x/pp.k=1", SourceMark{file, 1, 2}, o, diag);
  sets.push_back(o);
  EXPECT_FALSE(apply_overrides(doc.spec, sets, diag));
  EXPECT_EQ(diag.str(), "--set:1:2: error: override 'x/pp.k': no block or module named 'x/pp'; did you mean 'x/p'?\n");
  for (const auto& b : doc.spec.blocks)
    if (b.name == "x/p") { EXPECT_EQ(b.params[0].value.text(), "7.5"); }
  Diagnostics d2;
  EXPECT_FALSE(parse_override("novalue", SourceMark{file, 1, 3}, o, d2));
  EXPECT_EQ(d2.str(), "--set:1:3: error: malformed override 'novalue'; expected block.param=value, like pid.kp=2.5\n");
}
