// The plain-subset reader (yaml_reader.cpp, PlainReader) gives the tree yaml-cpp gives: every
// YAML file of the repository and a set of edge cases are read both ways and compared node by
// node (kind, text, quoting, file:line:col of every node and key) with the same diagnostics.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "plcrt/diagrams/yaml_reader.hpp"

using namespace plcrt;
namespace fs = std::filesystem;

namespace {

std::string dump(const Node& n, int depth = 0) {
  std::ostringstream os;
  os << std::string(static_cast<std::size_t>(depth) * 2, ' ') << n.kind_name() << " @" << n.mark().str();
  if (n.is_scalar()) os << (n.quoted() ? " quoted" : "") << " [" << n.text() << "]";
  os << "\n";
  for (const auto& i : n.items()) os << dump(i, depth + 1);
  for (const auto& e : n.entries()) {
    os << std::string(static_cast<std::size_t>(depth + 1) * 2, ' ') << "key [" << e.key << "] @" << e.key_mark.str() << "\n";
    os << dump(e.value, depth + 2);
  }
  return os.str();
}

// The tree and the diagnostics of one text, read with or without the plain subset.
std::string read_both_ways(const std::string& text, bool plain) {
  ReadLimits lim;
  lim.plain_subset = plain;
  lim.include_roots = {"/nonexistent-root"};  // includes are refused alike both ways
  Node n;
  Diagnostics diag;
  const bool ok = read_yaml_text(text, "t.yaml", n, diag, lim);
  return std::string(ok ? "ok\n" : "failed\n") + diag.str() + dump(n);
}

TEST(PlainYaml, EveryYamlFileOfTheRepositoryReadsAsWithYamlCpp) {
  const fs::path src = PLCRT_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const char* dir : {"diagrams", "tests/data", "docs", "packaging"}) {
    if (!fs::exists(src / dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(src / dir))
      if (e.is_regular_file() && (e.path().extension() == ".yaml" || e.path().extension() == ".yml")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 20u);
  std::size_t plain = 0;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    if (in_plain_subset(text)) ++plain;
    EXPECT_EQ(read_both_ways(text, true), read_both_ways(text, false)) << f;
  }
  // The comparison means something only when the subset reader read a good part of them.
  EXPECT_GT(plain * 4, files.size()) << plain << " of " << files.size() << " files in the plain subset";
}

TEST(PlainYaml, EdgeCasesReadAsWithYamlCpp) {
  const std::vector<std::string> texts = {
      "a: 1\n",
      "a: 1",
      "# only a comment\n",
      "",
      "\n\n",
      "a: 1\nb:\n  c: 2\n  d: {x: 1, y: [1, 2, [3]], z: {}}\ne: []\n",
      "a:   spaced value   # a comment\n",
      "a: value#not a comment\n",
      "a: 'single' # c\nb: \"double\"\nc: 'it''s'\nd: \"esc\\n\"\n",
      "a: {k: 'q', l: \"r\"}\n",
      "a:\n",
      "a:\nb: 1\n",
      "a: ~\nb: null\nc: Null\nd: NULL\ne: nullx\n",
      "a: {b: ~}\n",
      "a: 1\na: 2\n",
      "a: {b: 1, b: 2}\n",
      "a: 1\n  b: 2\n",
      "a:\n  b: 1\n c: 2\n",
      "a:\n    b: 1\n    c:\n      d: 1\n    e: 2\nf: 3\n",
      "a: multi\n  line\n",
      "a: [1, 2,\n  3]\n",
      "a: {b: 1,}\n",
      "a: [1, , 2]\n",
      "a: -1\nb: -x\nc: - x\n",
      "a: &anchor 1\nb: *anchor\n",
      "a: !tag 1\n",
      "a: |\n  text\n",
      "a: >\n  text\n",
      "- 1\n- 2\n",
      "a:\n  - 1\n  - 2\n",
      "a:\tb\n",
      "a: 1\r\nb: 2\r\n",
      "\xEF\xBB\xBF" "a: 1\n",
      "  a: 1\n",
      "a : 1\n",
      "a:1\n",
      "? a\n: 1\n",
      "a: b: c\n",
      "a: http://x\n",
      "a: 1 ms\nb: 2.5e-3 s\nc: +3\nd: .5\ne: (1)\nf: $p\ng: a/b\n",
      "a: {type: math.gain, k: 1.0000001, in: g0.y}\n",
      "a: [x, 'y', \"z\"]\n",
      "a: yes\nb: on\nc: true\n",
      "a: 'unterminated\n",
      "a: \"unterminated\n",
      "a: {b: 1\n",
      "a: [1, 2]]\n",
      "a: {b: 1} c\n",
      "a: 'x' y\n",
      "a: [1]# c\n",
      "%YAML 1.2\n---\na: 1\n",
      "a: \xC3\xA9\n",
      "a: 1 # \xC3\xA9 in a comment\n",
      "a: 1\n# \xC3\xA9\nb: 2\n",
      "a: {b: {c: {d: [[[]]]}}}\n",
      "a: [{b: 1}, {c: [2, 3]}]\n",
      "a: {include: x.yaml}\n",
      "a: {b: x, include: y}\n",
      "1: one\n_x: 2\n$y: 3\nz-w.v/u: 4\n",
      "a: {b: [1, 2], c: 3}   \n",
      "a: ,x\n",
      "a: x,y\n",
      "a: [x y, z]\n",
      "a: x  y\n",
      "a: \"\"\nb: ''\n",
      "a: {}\nb: []\n",
      "a: [ ]\nb: { }\n",
      "a: [ 1 , 2 ]\n",
      "a: {b : 1}\n",
      "a: {b:1}\n",
      "a: {'b': 1}\n",
  };
  for (const auto& t : texts) EXPECT_EQ(read_both_ways(t, true), read_both_ways(t, false)) << "text: " << t;
}

TEST(PlainYaml, AGeneratedChainIsInTheSubset) {
  std::string text = "plcrt: 1\nname: chain\nperiod: 1 ms\nblocks:\n  c: {type: math.constant, value: 1}\n";
  for (int i = 0; i < 100; ++i)
    text += "  g" + std::to_string(i) + ": {type: math.gain, k: 1.0000001, in: " + (i ? "g" + std::to_string(i - 1) : std::string("c")) + ".y}\n";
  EXPECT_TRUE(in_plain_subset(text));
  EXPECT_EQ(read_both_ways(text, true), read_both_ways(text, false));
}

}  // namespace
