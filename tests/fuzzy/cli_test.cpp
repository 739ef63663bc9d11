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

#include "env.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/blocks/fuzzy/pid_gains.hpp"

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
  // A .fis file gives MATLAB's answer: the centroid over evalfis' 101 samples of [0, 4096]. For
  // the lone triangle [2048 2688 3328] that is sum(x tri(x)) / sum(tri(x)) over x = 40.96 j,
  // computed here directly (the samples are not symmetric about 2688, so it is not 2688).
  double num = 0, den = 0;
  for (int j = 0; j <= 100; ++j) {
    const double x = 40.96 * j, t = x <= 2048 || x >= 3328 ? 0.0 : x < 2688 ? (x - 2048) / 640 : (3328 - x) / 640;
    num += x * t;
    den += t;
  }
  const double want[] = {2048, num / den, 4096 - num / den};
  for (double w : want) {
    ASSERT_TRUE(std::getline(is, line));
    EXPECT_NEAR(std::stod(line), w, 1e-9) << line;
  }
  EXPECT_GT(std::abs(want[1] - 2688), 0.01);  // the sampling is visible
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
  ASSERT_EQ(cli({"fuzzy", "eval", fis, "--input", write("g.csv", "5\n1\n"), "--defuzz-mode", "exact"}, out, err), 0)
      << err;
  EXPECT_EQ(out, "4\n3\n");
  // MATLAB mode (the default for a .fis): the same mid-range; the symmetric triangle's sampled
  // centroid is 3 to rounding.
  ASSERT_EQ(cli({"fuzzy", "eval", fis, "--input", write("g.csv", "5\n1\n")}, out, err), 0) << err;
  EXPECT_EQ(out.substr(0, 2), "4\n");
  EXPECT_NEAR(std::stod(out.substr(2)), 3.0, 1e-12);
}

TEST(FuzzyCli, EvalBadInputExits2WithLine) {
  std::string out, err;
  EXPECT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("bad.csv", "0,0\n1\n")}, out, err), 2);
  EXPECT_NE(err.find("bad.csv:2: error: found '1'; expected 2 finite numbers (inputs: erropos, varerropos)"),
            std::string::npos) << err;
  EXPECT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("nan.csv", "nan,0\n")}, out, err), 2);
  EXPECT_NE(err.find("nan.csv:1: error: found 'nan,0'; expected 2 finite numbers"), std::string::npos) << err;
  EXPECT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", tmpdir().string()}, out, err), 2);
  EXPECT_NE(err.find("is a directory; expected a CSV file"), std::string::npos) << err;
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
  // The same mode on both (auto would take the .fll exactly and the .fis as MATLAB does).
  for (const char* mode : {"matlab", "exact"}) {
    ASSERT_EQ(cli({"fuzzy", "eval", fll, "--input", csv, "--defuzz-mode", mode}, a, err), 0) << err;
    ASSERT_EQ(cli({"fuzzy", "eval", fis, "--input", csv, "--defuzz-mode", mode}, b, err), 0) << err;
    EXPECT_EQ(a, b) << mode;
  }
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 4);
  ASSERT_EQ(cli({"fuzzy", "export", "/nonexistent.fis"}, out, err), 2);
}

// A header names the inputs: columns are matched by name (any order, extra columns ignored);
// a missing name is an error at the header line.
TEST(FuzzyCli, EvalMatchesHeaderColumnsByName) {
  std::string out, err, ref;
  ASSERT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("o.csv", "0.3,-0.2\n-0.7,0.5\n")}, ref, err), 0) << err;
  ASSERT_EQ(cli({"fuzzy", "eval", kSeed002, "--input",
                 write("h.csv", "time,varerropos,erropos\n1,-0.2,0.3\n2,0.5,-0.7\n")}, out, err), 0) << err;
  EXPECT_EQ(out, "command\n" + ref);
  EXPECT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("m.csv", "erropos,dv\n0,0\n")}, out, err), 2);
  EXPECT_NE(err.find("m.csv:1: error: header has no column 'varerropos'; expected the input names"), std::string::npos)
      << err;
}

// evalfis warns about inputs outside their ranges and evaluates them as given: so does eval.
TEST(FuzzyCli, EvalWarnsAboutInputsOutsideTheirRange) {
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "eval", kSeed002, "--input", write("r.csv", "0,0\n1.5,0\n2,0\n")}, out, err), 0) << err;
  EXPECT_NE(err.find("r.csv:2: warning: input 'erropos' outside its range [-1, 1] in 2 row(s); evaluated as given"),
            std::string::npos) << err;
  EXPECT_EQ(err.find("varerropos"), std::string::npos) << err;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3);
}

// The rule tables of fuzzy.pid_gains export as a .fis (read back: the same system) and draw.
TEST(FuzzyCli, PidGainsTablesExportAndDraw) {
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "export", "fuzzy.pid_gains"}, out, err), 0) << err;
  plcrt::fuzzy::FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(plcrt::fuzzy::read_fis_text(out, "pid.fis", f, d)) << d.str();
  EXPECT_TRUE(f == plcrt::fuzzy::pid_gain_fis());
  const std::string csv = (tmpdir() / "kp.csv").string();
  ASSERT_EQ(cli({"fuzzy", "surface", "fuzzy.pid_gains", "-o", csv, "--points", "7", "--output", "1"}, out, err), 0) << err;
  std::ifstream s(csv);
  std::string line;
  std::getline(s, line);
  EXPECT_EQ(line, "e,de,dkp");
  // On the 7 x 7 term peaks exactly one rule fires: the table cell's triangle centroid, k/3 for
  // the output term with peak k/3 (the end terms are right triangles [-1, -2/3] and [2/3, 1] with
  // the vertical side at the range edge: centroids -+8/9).
  const auto& t = plcrt::fuzzy::dkp_table();
  int n = 0;
  while (std::getline(s, line)) {
    const int i = n / 7, j = n % 7;
    int k = 0;
    while (std::string(plcrt::fuzzy::kPidTerms[static_cast<std::size_t>(k)]) != t[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]) ++k;
    const double want = k == 0 ? -8.0 / 9.0 : k == 6 ? 8.0 / 9.0 : (k - 3) / 3.0;
    EXPECT_NEAR(std::stod(line.substr(line.rfind(',') + 1)), want, 1e-12) << line;
    ++n;
  }
  EXPECT_EQ(n, 49);
}

TEST(FuzzyCli, BenchWithoutFileTimesBothReferenceBases) {
  std::string out, err;
  ASSERT_EQ(cli({"fuzzy", "bench", "--seconds", "0.02"}, out, err), 0) << err;
  EXPECT_TRUE(std::regex_search(out, std::regex("seed 000 dKp \\(49 rules, trimf; exact\\): [0-9.]+ ns/eval\n")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("seed 002 position \\(49 rules, zmf/pimf/smf; exact\\): [0-9.]+ ns/eval\n")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("seed 002 position \\(49 rules, zmf/pimf/smf; matlab, 101 samples\\): "
                                                "[0-9.]+ ns/eval\n")))
      << out;
}
