// Seeded mutation fuzzing of the diagram path: every example diagram, mutated (bytes flipped,
// lines dropped or duplicated, text truncated, numbers blown up), must load, compile and run a
// few scans or be refused with diagnostics: never crash, hang or throw. A short run here; the
// long one with PLCRT_FUZZ_ITERATIONS (registered by PLCRT_SOAK=ON).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/executor.hpp"

namespace fs = std::filesystem;
using namespace plcrt;

namespace {

std::uint64_t next(std::uint64_t& s) {  // SplitMix64
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::string mutate(const std::string& in, std::uint64_t& rng) {
  std::string s = in;
  const int edits = 1 + static_cast<int>(next(rng) % 4);
  static const char* tokens[] = {"[", "]", "{", "}", ":", "- ", "\n", "  ", "&a ", "*a", "!!binary ", "1e308",
                                 "-1", "99999999999", "nan", "\t", "\"", "'", "#", "{include: x.yaml}", "$x"};
  for (int i = 0; i < edits && !s.empty(); ++i) {
    const std::size_t pos = next(rng) % s.size();
    switch (next(rng) % 6) {
      case 0: s[pos] = static_cast<char>(next(rng) % 256); break;
      case 1: s.erase(pos, 1 + next(rng) % 20); break;
      case 2: s.insert(pos, tokens[next(rng) % (sizeof tokens / sizeof *tokens)]); break;
      case 3: s.resize(pos); break;
      case 4: {  // duplicate a line
        auto b = s.rfind('\n', pos);
        auto e = s.find('\n', pos);
        b = b == std::string::npos ? 0 : b + 1;
        e = e == std::string::npos ? s.size() : e;
        s.insert(b, s.substr(b, e - b) + "\n");
        break;
      }
      default: {  // replace a number by a large one
        auto p = s.find_first_of("0123456789", pos);
        if (p != std::string::npos) s.insert(p, "9999999");
        break;
      }
    }
  }
  return s;
}

}  // namespace

TEST(Fuzz, MutatedDiagramsNeverCrash) {
  IoRegistry io;
  register_standard_io(io);
  std::vector<std::pair<std::string, std::string>> seeds;
  for (const auto& e : fs::recursive_directory_iterator(std::string(PLCRT_SOURCE_DIR) + "/diagrams")) {
    const std::string p = e.path().string();
    if (e.path().extension() != ".yaml" || p.find(".test.yaml") != std::string::npos) continue;
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    seeds.emplace_back(p, ss.str());
  }
  ASSERT_FALSE(seeds.empty());
  const char* env = std::getenv("PLCRT_FUZZ_ITERATIONS");
  const long iterations = env ? std::atol(env) : 2000;
  std::uint64_t rng = 20261214;
  long refused = 0, ran = 0;
  for (long i = 0; i < iterations; ++i) {
    const auto& [path, text] = seeds[static_cast<std::size_t>(next(rng) % seeds.size())];
    const std::string m = mutate(text, rng);
    Diagnostics diag;
    Node root;
    DiagramDoc doc;
    std::unique_ptr<Diagram> d;
    if (read_yaml_text(m, path, root, diag) && load_diagram_node(root, path, plcrt::testing::standard_registry(), doc, diag))
      d = build_diagram(doc, plcrt::testing::standard_registry(), &io, diag);
    if (!d) {
      ++refused;
      EXPECT_TRUE(diag.has_errors()) << "refused without a diagnostic:\n" << m;
      for (const auto& item : diag.items()) EXPECT_FALSE(item.message.empty());
      continue;
    }
    plcrt::testing::Rig rig(*d);
    Executor& ex = rig.ex();
    for (int k = 0; k < 20; ++k) ex.scan();
    ++ran;
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(ran, 0);
  RecordProperty("refused", static_cast<int>(refused));
  RecordProperty("ran", static_cast<int>(ran));
}
