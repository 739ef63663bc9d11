// Golden traces of the example diagrams: a rerun must reproduce the committed trace (to 1e-12
// relative, which allows for a last-bit difference of a libm function between machines; on one
// machine reruns are byte-identical, as Cli.SimTraceMetricsAndBitIdenticalReruns checks).
// Regenerate after an intended change: PLCRT_UPDATE_GOLDEN=1 ./build/tests/plcrt_test_golden
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "env.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(std::move(cells));
  }
  return rows;
}

void check_golden(const std::string& name) {
  const std::string src = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/" + name + ".yaml";
  const std::string golden = std::string(PLCRT_SOURCE_DIR) + "/tests/data/golden/" + name + ".csv";
  const fs::path out = fs::temp_directory_path() / ("plcrt_golden_" + name + "_" + std::to_string(::getpid()) + ".csv");
  std::ostringstream o, e;
  ASSERT_EQ(plcrt::cli::run_cli({"sim", src, "--trace", out.string(), "-q"}, o, e), 0) << e.str();
  if (std::getenv("PLCRT_UPDATE_GOLDEN")) {
    fs::copy_file(out, golden, fs::copy_options::overwrite_existing);
    GTEST_SKIP() << "golden trace written: " << golden;
  }
  auto want = read_csv(golden);
  auto got = read_csv(out.string());
  fs::remove(out);
  ASSERT_FALSE(want.empty()) << "missing golden trace " << golden;
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(got[0], want[0]) << "header changed";
  for (std::size_t r = 1; r < want.size(); ++r) {
    ASSERT_EQ(got[r].size(), want[r].size()) << "row " << r;
    for (std::size_t c = 0; c < want[r].size(); ++c) {
      const double a = std::stod(got[r][c]), b = std::stod(want[r][c]);
      ASSERT_LE(std::abs(a - b), 1e-12 * std::max(1.0, std::abs(b)))
          << name << " row " << r << " column " << want[0][c] << ": " << got[r][c] << " vs golden " << want[r][c];
    }
  }
}

}  // namespace

TEST(Golden, PidFopdt) { check_golden("pid_fopdt"); }
TEST(Golden, ThreeAxes) { check_golden("three_axes"); }
TEST(Golden, Multirate) { check_golden("multirate"); }
TEST(Golden, NoiseFilter) { check_golden("noise_filter"); }
