// plcrt fuzzy eval | bench | surface through run_cli (in-process).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "cli.hpp"

namespace fs = std::filesystem;
using plcrt::cli::run_cli;

namespace {
const std::string kSeed002 = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/fuzzy/seed002_position.fis";
fs::path tmpdir() {
  fs::path p = fs::temp_directory_path() / ("plcrt_fuzzy_cli_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}
std::string write(const std::string& name, const std::string& text) {
  const fs::path p = tmpdir() / name;
  std::ofstream(p) << text;
  return p.string();
}
int cli(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  const int rc = run_cli(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}
}  // namespace

TEST(FuzzyCli, EvalPrintsOneRowPerInputRow) {
  // (0, 0): only (ZR, ZR) -> ZR fires: 2048. (1, 1): only (PL, PL) -> PS = trimf[2048 2688 3328]: 2688.
  // (-1, -1): the mirror, 4096 - 2688 = 1408.
  const std::string csv = write("in.csv", "erropos,varerropos\n0,0\n1,1\n-1,-1\n");
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", csv}, out, err), 0) << err;
  std::istringstream is(out);
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "command");
  const double want[] = {2048, 2688, 1408};
  for (double w : want) {
    ASSERT_TRUE(std::getline(is, line));
    EXPECT_NEAR(std::stod(line), w, 0.01) << line;  // S/Z output terms: sampled centroid (1001 points)
  }
  EXPECT_FALSE(std::getline(is, line));
  // No header in, no header out.
  ASSERT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("in2.csv", "0,0\n")}, out, err), 0) << err;
  EXPECT_NEAR(std::stod(out), 2048, 1e-6);
}

TEST(FuzzyCli, EvalNoRuleFiresGivesMidRange) {
  const std::string fis = write("gap.fis",
                                "[System]\nName='gap'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n"
                                "DefuzzMethod='centroid'\n[Input1]\nName='x'\nRange=[0 10]\nNumMFs=1\n"
                                "MF1='A':'trimf',[0 1 2]\n[Output1]\nName='y'\nRange=[2 6]\nNumMFs=1\n"
                                "MF1='R':'trimf',[2 3 4]\n[Rules]\n1, 1 (1) : 1\n");
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "eval", fis, "--input", write("g.csv", "5\n1\n")}, out, err), 0) << err;
  EXPECT_EQ(out, "4\n3\n");
}

TEST(FuzzyCli, EvalBadInputExits2WithLine) {
  std::string out, err;
  EXPECT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("bad.csv", "0,0\n1\n")}, out, err), 2);
  EXPECT_NE(err.find("bad.csv:2: error: found '1'; expected 2 numbers (inputs in file order: erropos, varerropos)"),
            std::string::npos) << err;
  EXPECT_EQ(cli({"fuzzy", "eval", write("bad.fis", "[System]\nType='mamdanni'\n"), "--input", write("x.csv", "0\n")},
                out, err), 2);
  EXPECT_NE(err.find("bad.fis:2:1: error: unknown system type 'mamdanni'; expected 'mamdani' or 'sugeno'"),
            std::string::npos) << err;
}

TEST(FuzzyCli, BenchPrintsNsPerEval) {
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "bench", kSeed002, "--seconds", "0.02"}, out, err), 0) << err;
  EXPECT_TRUE(std::regex_match(out, std::regex("[0-9]+\\.[0-9] ns/eval\n"))) << out;
}

TEST(FuzzyCli, SurfaceCsvIsAGridAndAntisymmetric) {
  const std::string csv = (tmpdir() / "surf.csv").string();
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "surface", kSeed002, "-o", csv, "--points", "11"}, out, err), 0) << err;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "erropos,varerropos,command");
  std::vector<double> z;
  while (std::getline(f, line)) z.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  ASSERT_EQ(z.size(), 121u);
  for (std::size_t k = 0; k < z.size(); ++k) EXPECT_NEAR(z[k] - 2048, -(z[120 - k] - 2048), 1e-6) << k;
}

TEST(FuzzyCli, SurfacePngNeedsPython) {
  std::string out, err;
  ::setenv("PLCRT_PYTHON", "/nonexistent/python3", 1);
  EXPECT_EQ(cli({"fuzzy", "surface", kSeed002, "-o", (tmpdir() / "s.png").string()}, out, err), 2);
  ::unsetenv("PLCRT_PYTHON");
  EXPECT_NE(err.find("PNG output needs /nonexistent/python3 with matplotlib"), std::string::npos) << err;
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no matplotlib";
  const fs::path png = tmpdir() / "s.png";
  ASSERT_EQ(cli({"fuzzy", "surface", kSeed002, "-o", png.string(), "--points", "15"}, out, err), 0) << err;
  std::ifstream f(png, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

TEST(FuzzyCli, ExportFllToFisEvaluatesTheSame) {
  // fuzzylite file in, MATLAB file out: both must give the same outputs on the same inputs.
  const std::string fll = std::string(PLCRT_SOURCE_DIR) + "/tests/data/fuzzy/tipper.fll";
  const std::string fis = (tmpdir() / "tipper.fis").string();
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "export", fll, "-o", fis}, out, err), 0) << err;
  std::ifstream in(fis);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "[System]");
  const std::string csv = write("tipper_in.csv", "1,2\n5,5\n9.5,0.5\n3,8\n");
  std::string a, b;
  ASSERT_EQ(cli({"fuzzy", "eval", fll, "--input", csv}, a, err), 0) << err;
  ASSERT_EQ(cli({"fuzzy", "eval", fis, "--input", csv}, b, err), 0) << err;
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 4);
  ASSERT_EQ(cli({"fuzzy", "export", "/nonexistent.fis"}, out, err), 2);
}
