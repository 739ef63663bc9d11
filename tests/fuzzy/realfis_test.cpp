// Real MATLAB .fis files (../shared/realfis beside the repository: 67 files from public
// repositories, sources in its MANIFEST.tsv; never copied into the repository): every one loads,
// and evaluates in MATLAB mode (evalfis, 101 samples) to the values of an independent evalfis
// written in numpy (tools/oracles/evalfis_ref.py, its own parser and membership functions). The
// expected values were made once by that script and are committed as test data
// (tests/fuzzy/data/realfis_expected.tsv; the command is in the script's header).
// Tolerance: both sides sum the same samples with the same formulas in a different order, so the
// results agree to rounding: 1e-9 of the output range (or of the value, when larger).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"

namespace fs = std::filesystem;
using namespace plcrt::fuzzy;

namespace {
fs::path realfis_dir() {
  if (const char* e = std::getenv("PLCRT_REALFIS_DIR")) return e;
  return fs::path(PLCRT_SOURCE_DIR) / ".." / "shared" / "realfis";
}

struct Row {
  int index = 0;
  std::vector<double> in, out;
};

std::vector<double> numbers(const std::string& s) {
  std::istringstream is(s);
  std::vector<double> v;
  std::string w;
  while (is >> w) v.push_back(std::strtod(w.c_str(), nullptr));
  return v;
}

std::map<std::string, std::vector<Row>> expected() {
  std::ifstream f(fs::path(PLCRT_SOURCE_DIR) / "tests/fuzzy/data/realfis_expected.tsv");
  std::map<std::string, std::vector<Row>> m;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cols;
    std::istringstream is(line);
    std::string c;
    while (std::getline(is, c, '\t')) cols.push_back(c);
    if (cols.size() != 4) continue;
    m[cols[0]].push_back(Row{std::atoi(cols[1].c_str()), numbers(cols[2]), numbers(cols[3])});
  }
  return m;
}
}  // namespace

TEST(FuzzyRealFis, EveryFileLoadsAndMatchesTheIndependentEvalfis) {
  const fs::path dir = realfis_dir();
  if (!fs::is_directory(dir))
    GTEST_SKIP() << "real MATLAB .fis files not found at " << dir.string()
                 << " (expected ../shared/realfis beside the repository, or set PLCRT_REALFIS_DIR)";
  const auto want = expected();
  ASSERT_GE(want.size(), 67u) << "tests/fuzzy/data/realfis_expected.tsv is missing or short";
  // Every .fis in the folder has expected values (a new file is not silently skipped).
  std::set<std::string> present;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".fis") present.insert(e.path().filename().string());
  for (const auto& name : present) EXPECT_TRUE(want.count(name)) << name << " has no expected values";
  int compared = 0;
  for (const auto& [name, rows] : want) {
    if (!present.count(name)) {
      ADD_FAILURE() << name << " is in the expected values but not in " << dir.string();
      continue;
    }
    FisSpec spec;
    plcrt::Diagnostics d;
    if (!read_rule_base_file((dir / name).string(), spec, d)) {
      ADD_FAILURE() << name << " is refused:\n" << d.str();
      continue;
    }
    const Engine e(spec, Engine::kMatlabSamples, Engine::Mode::Matlab);
    for (const auto& r : rows) {
      ASSERT_EQ(r.in.size(), spec.inputs.size()) << name;
      ASSERT_EQ(r.out.size(), spec.outputs.size()) << name;
      const auto y = e(r.in);
      for (std::size_t o = 0; o < y.size(); ++o) {
        const double range = spec.outputs[o].hi - spec.outputs[o].lo;
        // Sugeno outputs (trained ANFIS systems) can lie far outside their ranges: relative to the
        // larger of the range and the value.
        EXPECT_NEAR(y[o], r.out[o], 1e-9 * std::max(range, std::abs(r.out[o])))
            << name << " row " << r.index << " output " << o + 1 << " ('" << spec.outputs[o].name << "')";
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1500);
}
