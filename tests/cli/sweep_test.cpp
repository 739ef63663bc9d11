// `plcrt sweep`, in-process through run_cli (each sample in a forked process): the grid and the
// Monte Carlo draws, the metrics against values worked out by hand and against `plcrt sim` of
// the same parameters, reruns, failed samples, and every kind of bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "harness.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using plcrt::testing::cli;
using plcrt::testing::CliRun;

namespace {

std::string src(const std::string& rel) { return std::string(PLCRT_SOURCE_DIR) + "/" + rel; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path dir() {
  fs::path p = fs::temp_directory_path() / ("plcrt_sweep_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

// y = k c and sqrt(c) on an NI 9263 output that faults on a non-finite command: c < 0 makes the
// run fault at its first scan, every other run ends with final_y = k c exactly.
fs::path product_diagram() {
  const fs::path f = dir() / "product.yaml";
  std::ofstream(f) << "plcrt: 1\nname: product\nperiod: 1 ms\nduration: 20 ms\n"
                      "blocks:\n"
                      "  c: {type: math.constant, value: 1}\n"
                      "  k: {type: math.constant, value: 2}\n"
                      "  y: {type: math.product, ops: '**', in: [c.y, k.y]}\n"
                      "  r: {type: math.sqrt, in: c.y}\n"
                      "io:\n"
                      "  ao: {type: ni.9263, fault_policy: fault, in: {ao0: r.y, ao1: r.y, ao2: r.y, ao3: r.y}}\n"
                      "metrics:\n"
                      "  final_y: {final: y.y}\n"
                      "  final_c: {final: c.y}\n";
  return f;
}

}  // namespace

TEST(Sweep, GridVisitsEveryPointOnceAndItsMetricsAreTheHandValues) {
  const fs::path f = product_diagram(), csv = dir() / "grid.csv", js = dir() / "grid.json";
  CliRun r = cli({"sweep", f.string(), "--set-range", "k.value=1:3:3", "--set-range", "c.value=0.5:2:4", "--jobs", "3", "--csv",
               csv.string(), "--json", js.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("12 samples (grid 3 x 4)"), std::string::npos) << r.out;
  const json j = json::parse(slurp(js));
  ASSERT_EQ(j["samples"].size(), 12u);
  std::set<std::pair<double, double>> seen;
  for (const auto& s : j["samples"]) {
    EXPECT_EQ(s["status"], "ok");
    const double k = s["values"]["k.value"], c = s["values"]["c.value"];
    seen.insert({k, c});
    EXPECT_EQ(s["metrics"]["final_y"].get<double>(), k * c);
    EXPECT_EQ(s["metrics"]["final_c"].get<double>(), c);
  }
  // The grid: k in {1, 2, 3}, c in {0.5, 1, 1.5, 2}, each pair once.
  std::set<std::pair<double, double>> want;
  for (double k : {1.0, 2.0, 3.0})
    for (double c : {0.5, 1.0, 1.5, 2.0}) want.insert({k, c});
  EXPECT_EQ(seen, want);
  // Worst (highest) final_y is k = 3, c = 2; the median of the 12 products
  // {0.5,1,1,1.5,1.5,2,2,3,3,4,4.5,6} is (2 + 2) / 2; the nominal run is the diagram's 1 * 2.
  const auto& sm = j["summary"]["final_y"];
  EXPECT_EQ(sm["worst"].get<double>(), 6.0);
  EXPECT_EQ(sm["median"].get<double>(), 2.0);
  EXPECT_EQ(sm["nominal"].get<double>(), 2.0);
  EXPECT_EQ(j["samples"][sm["worst_sample"].get<int>() - 1]["values"]["c.value"].get<double>(), 2.0);
  // The CSV: a header, the nominal row, one row per sample.
  std::istringstream lines(slurp(csv));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "index,status,\"k.value\",\"c.value\",final_y,final_c");
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 13);
  // --markdown: the same table for docs.
  CliRun md = cli({"sweep", f.string(), "--set-range", "k.value=1:3:3", "--set-range", "c.value=0.5:2:4", "--markdown"});
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("| metric | nominal | median | worst | worst sample |"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("| final_y | 2 | 2 | 6 | #12 k.value=3, c.value=2 |"), std::string::npos) << md.out;
}

TEST(Sweep, ASampleEqualsPlcrtSimWithTheSameOverridesBitForBit) {
  // The PH-LDR star over its friction, as a sweep and as plain sim runs.
  const std::string star = src("diagrams/seeds/ph_ldr_star.yaml");
  const fs::path js = dir() / "star.json";
  CliRun r = cli({"sweep", star, "--scale-range", "friction=robot.static_friction,robot.coulomb_friction=0.8:1.2:2", "--set-range",
               "robot.temperature=28 degC:28 degC", "--json", js.string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const json j = json::parse(slurp(js));
  ASSERT_EQ(j["samples"].size(), 2u);
  const double fs0[] = {50.0, 35.0};  // the module's static and Coulomb friction the diagram runs on [N]
  for (const auto& s : j["samples"]) {
    const double f = s["values"]["friction"];
    const fs::path m = dir() / "star_sim.json";
    char a[64], b[64];
    std::snprintf(a, sizeof a, "robot.static_friction=%.17g", fs0[0] * f);
    std::snprintf(b, sizeof b, "robot.coulomb_friction=%.17g", fs0[1] * f);
    CliRun sim = cli({"sim", star, "-q", "--set", a, "--set", b, "--set", "robot.temperature=28 degC", "--metrics-json", m.string()});
    ASSERT_EQ(sim.code, 0) << sim.err;
    EXPECT_EQ(json::parse(slurp(m)), s["metrics"]) << "friction factor " << f;
  }
  // The nominal run is the diagram as it is.
  const fs::path m = dir() / "star_nominal.json";
  ASSERT_EQ(cli({"sim", star, "-q", "--metrics-json", m.string()}).code, 0);
  EXPECT_EQ(json::parse(slurp(m)), j["nominal"]["metrics"]);
}

TEST(Sweep, MonteCarloIsSeededStaysInItsRangesAndDoesNotDependOnTheJobs) {
  const fs::path f = product_diagram(), a = dir() / "mc_a.csv", b = dir() / "mc_b.csv", c = dir() / "mc_c.csv",
                 js = dir() / "mc.json";
  ASSERT_EQ(cli({"sweep", f.string(), "--set-range", "k.value=1:3", "--set-range", "c.value=0.5:2", "--samples", "20", "--seed", "7",
                 "--jobs", "1", "--csv", a.string(), "-q"}).code, 0);
  ASSERT_EQ(cli({"sweep", f.string(), "--set-range", "k.value=1:3", "--set-range", "c.value=0.5:2", "--samples", "20", "--seed", "7",
                 "--jobs", "4", "--csv", b.string(), "--json", js.string(), "-q"}).code, 0);
  ASSERT_EQ(cli({"sweep", f.string(), "--set-range", "k.value=1:3", "--set-range", "c.value=0.5:2", "--samples", "20", "--seed", "8",
                 "--csv", c.string(), "-q"}).code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_NE(slurp(a), slurp(c));
  const json j = json::parse(slurp(js));
  ASSERT_EQ(j["samples"].size(), 20u);
  EXPECT_EQ(j["mode"], "monte_carlo");
  std::set<double> ks;
  for (const auto& s : j["samples"]) {
    const double k = s["values"]["k.value"], cv = s["values"]["c.value"];
    EXPECT_GE(k, 1.0);
    EXPECT_LT(k, 3.0);
    EXPECT_GE(cv, 0.5);
    EXPECT_LT(cv, 2.0);
    EXPECT_EQ(s["metrics"]["final_y"].get<double>(), k * cv);
    ks.insert(k);
  }
  EXPECT_EQ(ks.size(), 20u);  // drawn, not repeated
}

TEST(Sweep, IntegerParametersTakeEveryValueByDefault) {
  const std::string star = src("diagrams/seeds/ph_ldr_star.yaml");
  const fs::path js = dir() / "seeds.json";
  CliRun r = cli({"sweep", star, "--set-range", "robot.seed=1:4", "--duration", "4 s", "--json", js.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(js));
  ASSERT_EQ(j["samples"].size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(j["samples"][i]["sets"].back(), "robot.seed=" + std::to_string(i + 1));
}

TEST(Sweep, MatrixParametersScaleElementByElementAndOneByOneIsANumber) {
  // math.gain's k is a matrix parameter: a 2 x 2 gain scaled by one factor, and a 1 x 1 gain
  // set like a number.
  const fs::path f = dir() / "gain.yaml", js = dir() / "gain.json";
  std::ofstream(f) << "plcrt: 1\nname: gain\nperiod: 1 ms\nduration: 5 ms\n"
                      "blocks:\n"
                      "  c: {type: math.constant, value: [1, 2]}\n"
                      "  g: {type: math.gain, k: [[1, 2], [3, 4]], in: c.y}\n"
                      "  h: {type: math.gain, k: 5, in: c.y, width: 2}\n"
                      "metrics:\n"
                      "  g0: {final: \"g.y[0]\"}\n"
                      "  g1: {final: \"g.y[1]\"}\n"
                      "  h0: {final: \"h.y[0]\"}\n";
  CliRun r = cli({"sweep", f.string(), "--scale-range", "g.k=1:3:3", "--set-range", "h.k=2:4:2", "--json", js.string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(js));
  ASSERT_EQ(j["samples"].size(), 6u);
  for (const auto& s : j["samples"]) {
    const double a = s["values"]["x(g.k)"], h = s["values"]["h.k"];
    // [[a, 2a], [3a, 4a]] [1, 2]' = [5a, 11a]; h [1, 2]' = [h, 2h].
    EXPECT_EQ(s["metrics"]["g0"].get<double>(), 5.0 * a);
    EXPECT_EQ(s["metrics"]["g1"].get<double>(), 11.0 * a);
    EXPECT_EQ(s["metrics"]["h0"].get<double>(), h);
  }
  CliRun bad = cli({"sweep", f.string(), "--set-range", "g.k=1:2"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("'g.k' is a matrix of 4 elements; --set-range takes one number"), std::string::npos) << bad.err;
}

TEST(Sweep, AFaultingSampleIsReportedWithItsParametersAndTheExitCodeIsOne) {
  const fs::path f = product_diagram(), js = dir() / "fault.json";
  CliRun r = cli({"sweep", f.string(), "--set-range", "c.value=-1:1:3", "--json", js.string()});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("2 ran to the end, 1 did not"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#1 faulted (c.value=-1)"), std::string::npos) << r.out;
  const json j = json::parse(slurp(js));
  EXPECT_EQ(j["failed"], 1);
  EXPECT_EQ(j["samples"][0]["status"], "faulted");
  EXPECT_FALSE(j["samples"][0]["message"].get<std::string>().empty());
  // The statistics are over the runs that ended: c = 0 and c = 1.
  EXPECT_EQ(j["summary"]["final_c"]["samples"], 2);
  EXPECT_EQ(j["summary"]["final_c"]["worst"].get<double>(), 1.0);
  // --worst-low: the lowest value is the worst.
  CliRun low = cli({"sweep", f.string(), "--set-range", "c.value=0:1:3", "--worst-low", "final_c", "--json", js.string(), "-q"});
  EXPECT_EQ(low.code, 0) << low.err;
  EXPECT_EQ(json::parse(slurp(js))["summary"]["final_c"]["worst"].get<double>(), 0.0);
}

TEST(Sweep, BadInputIsRefusedWithWhatWasFoundAndWhatWasExpected) {
  const std::string f = product_diagram().string();
  const std::string star = src("diagrams/seeds/ph_ldr_star.yaml");
  struct Case {
    std::vector<std::string> args;
    std::string want;
  };
  const std::vector<Case> cases = {
      {{"sweep", f}, "nothing to sweep"},
      {{"sweep", f, "--set-range", "k.value"}, "--set-range #1 (k.value): expected NAME=LO:HI[:N]"},
      {{"sweep", f, "--set-range", "k.value=1"}, "expected LO:HI or LO:HI:N after '=', found '1'"},
      {{"sweep", f, "--set-range", "k.value=1:2:0"}, "the point count '0' is not a whole number"},
      {{"sweep", f, "--set-range", "k.value=3:1"}, "LO (3) is above HI (1)"},
      {{"sweep", f, "--set-range", "k.valu=1:2"}, "'k' (math.constant) has no parameter 'valu'; did you mean 'value'?"},
      {{"sweep", f, "--set-range", "kk.value=1:2"}, "no block or module named 'kk'"},
      {{"sweep", f, "--set-range", "k.value=1:2:3", "--samples", "5"}, "with --samples the values are drawn at random"},
      {{"sweep", f, "--set-range", "k.value=1:2", "--samples", "-1"}, "--samples -1: expected a count"},
      {{"sweep", f, "--set-range", "a.b,c.d=1:2"}, "--set-range takes one parameter"},
      {{"sweep", star, "--set-range", "robot.temperature=20 m:30 m"}, "robot.temperature"},
      {{"sweep", star, "--set-range", "robot.temperature=-20 degC:30 degC"}, "below the parameter's lower bound"},
      {{"sweep", star, "--set-range", "robot.polytropic=1:2"}, "not a number parameter"},
      {{"sweep", star, "--scale-range", "robot.seed=1:2"}, "a factor scales real values only"},
      {{"sweep", star, "--scale-range", "robot.static_friction=-1:2"}, "the factor -1 is negative"},
      {{"sweep", star, "--scale-range", "a.b=robot.static_friction=1:2"}, "must be a plain word"},
      {{"sweep", f, "--set-range", "k.value=1:2:400", "--set-range", "c.value=1:2:400"}, "more than 100000 points"},
      {{"sweep", f, "--set-range", "k.value=1:2", "--worst-low", "nope"}, "--worst-low nope: "},
  };
  for (const auto& c : cases) {
    CliRun r = cli(c.args);
    EXPECT_EQ(r.code, 2) << c.want << "\n" << r.out;
    EXPECT_NE(r.err.find(c.want), std::string::npos) << "expected '" << c.want << "' in:\n" << r.err;
  }
}
