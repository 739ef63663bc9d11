// Hostile input through the command line and the readers: every case must end in a clear error
// (exit 2, a location, what was found and what was expected), in bounded time and memory, and
// damage nothing. Expected values come from hand derivations or from the files' construction.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "env.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/units.hpp"

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code;
  std::string out, err;
};

CliRun cli(std::vector<std::string> args) {
  std::ostringstream out, err;
  int code = plcrt::cli::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

fs::path dir() {
  static fs::path p = [] {
    fs::path d = fs::temp_directory_path() / ("plcrt_hostile_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d / "tree" / "sub");
    return d;
  }();
  return p;
}

std::string write(const std::string& rel, const std::string& text) {
  fs::path p = dir() / rel;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kLoop = R"(plcrt: 1
period: 1 ms
duration: 50 ms
blocks:
  setpoint: {type: signal.step, time: 10 ms, final: 1.0}
  plant: {type: plant.fopdt, gain: 1.0, tau: 0.1 s, in: setpoint.y}
)";

std::string loop_with(const std::string& extra, const std::string& name = "loop.yaml") {
  return write(name, std::string(kLoop) + extra);
}

// ---- 1. Resource bombs -------------------------------------------------------------------

TEST(Bombs, IncludeDiamondIsStoppedByTheWholeExpansionBudget) {
  // Nine 1 KB files, each including the next eight times: 8^8 = 16.7 million leaves.
  for (int i = 0; i < 9; ++i) {
    std::string t;
    if (i == 8) {
      t = "[" + std::string(1000, '1').insert(0, "") + "]\n";
      t = "x: '" + std::string(1000, 'a') + "'\n";
    } else {
      for (int k = 0; k < 8; ++k) t += "k" + std::to_string(k) + ": {include: d" + std::to_string(i + 1) + ".yaml}\n";
    }
    write("diamond/d" + std::to_string(i) + ".yaml", t);
  }
  write("diamond/top.yaml", "plcrt: 1\nblocks: {include: d0.yaml}\n");
  auto t0 = std::chrono::steady_clock::now();
  auto r = cli({"check", (dir() / "diamond/top.yaml").string()});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the file and its includes expand to more than"), std::string::npos) << r.err;
  EXPECT_LT(s, 60.0);  // a guard against a hang, not a timing claim
}

TEST(Bombs, AliasBombOfLongStringsIsStoppedByTheByteBudget) {
  // 1 KB string, 10 x 10 x 10 x 10 x 10 aliases: 10^5 nodes (under the node budget), 100 MB text.
  std::string t = "a: &a '" + std::string(1024, 'x') + "'\n";
  t += "b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n";
  t += "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\n";
  t += "d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n";
  t += "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\n";
  t += "f: [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\n";
  plcrt::Node n;
  plcrt::Diagnostics d;
  EXPECT_FALSE(plcrt::read_yaml_text(t, (dir() / "alias.yaml").string(), n, d));
  EXPECT_NE(d.str().find("bytes of text"), std::string::npos) << d.str();
  EXPECT_EQ(d.str().find("bad_alloc"), std::string::npos);
}

TEST(Bombs, SuggestionsForHugeNamesCostNothingAndSmallOnesStillWork) {
  EXPECT_EQ(plcrt::closest_match("math.gian", {"math.gain", "math.sum"}), "math.gain");
  EXPECT_EQ(plcrt::closest_match(std::string(200000, 'g'), {"math.gain", std::string(200000, 'g') + "x"}), "");
  // Many typos among many names: a file like that finishes (bounded work per comparison).
  std::string t = "plcrt: 1\nblocks:\n";
  for (int i = 0; i < 2000; ++i)
    t += "  b" + std::to_string(i) + ": {type: math.gain, k: 1, in: c" + std::to_string(i) + "x.y}\n";
  auto r = cli({"check", write("typos.yaml", t)});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("more diagnostics"), std::string::npos);
}

TEST(Bombs, HugeNetworkIsRefusedWithItsSizeNotBadAlloc) {
  std::string csv;
  for (int i = 0; i < 10; ++i) csv += std::to_string(i) + ",1,2," + std::to_string(2 * i) + "\n";
  auto r = cli({"nn", "train", write("samples.csv", csv), "--layers", "3,3000,3000,1", "-o", (dir() / "w.yaml").string()});
  EXPECT_EQ(r.code, 2);
  // 3000*(3+1) + 3000*(3000+1) + 1*(3000+1) = 9,018,001 weights and biases.
  EXPECT_NE(r.err.find("9018001 weights and biases"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir() / "w.yaml"));
}

// ---- 2. Integer overflow ------------------------------------------------------------------

TEST(Overflow, TaskPeriodThatIsAHugeMultipleIsRefused) {
  auto r = cli({"check", loop_with("tasks: {slow: 1e7 s}\n", "task.yaml")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("at most 2147483647"), std::string::npos) << r.err;
}

// An element index that does not fit an int was cast and wrapped (99999999999 read as
// 1215752191, 4294967299 as 3, which is in range of a 4-element signal); one past LONG_MAX
// became "no index" and a size mismatch. Each is out of range, said with the index as written.
TEST(Overflow, HugeElementIndicesAreOutOfRangeNotWrapped) {
  const std::string blocks = "name: idx\nperiod: 1 ms\nduration: 10 ms\nblocks:\n"
                             "  a: {type: math.constant, value: [1, 2, 3, 4]}\n  g: {type: math.gain, k: 2, in: \"a.y[IDX]\"}\n";
  for (const std::string idx : {"99999999999", "4294967299", "18446744073709551617", "99999999999999999999999999999999"}) {
    std::string y = blocks;
    y.replace(y.find("IDX"), 3, idx);
    auto r = cli({"check", write("idx.yaml", y)});
    EXPECT_EQ(r.code, 2) << idx;
    const std::string shown = idx.size() > 24 ? idx.substr(0, 20) + "..." : idx;
    EXPECT_NE(r.err.find("index " + shown + " out of range"), std::string::npos) << idx << ": " << r.err;
    EXPECT_NE(r.err.find("'a.y' has 4 elements"), std::string::npos) << idx << ": " << r.err;
  }
  for (const std::string idx : {"-1", "0x1", "1e3", "+2"}) {
    std::string y = blocks;
    y.replace(y.find("IDX"), 3, idx);
    auto r = cli({"check", write("idx.yaml", y)});
    EXPECT_EQ(r.code, 2) << idx;
    EXPECT_NE(r.err.find("malformed index"), std::string::npos) << idx << ": " << r.err;
  }
}

TEST(Overflow, HugeDeadTimeIsRefusedInCheckAndSim) {
  const std::string f = write("dead.yaml", "plcrt: 1\nperiod: 1 ms\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n"
                                           "  p: {type: plant.fopdt, tau: 1 s, delay: 1e12 s, in: s.y}\n");
  for (const char* cmd : {"check", "sim"}) {
    auto r = cli({cmd, f});
    EXPECT_EQ(r.code, 2) << cmd;
    EXPECT_NE(r.err.find("dead time is 1e+12 s"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  }
}

TEST(Overflow, WholeScansNeverWraps) {
  std::int64_t n = 0;
  std::string e;
  EXPECT_TRUE(plcrt::whole_scans(0.05, 1e-3, 1000, n, e));
  EXPECT_EQ(n, 50);
  EXPECT_FALSE(plcrt::whole_scans(1e300, 1e-3, plcrt::kMaxRunScans, n, e));
  EXPECT_FALSE(plcrt::whole_scans(-1, 1e-3, 1000, n, e));
  EXPECT_FALSE(plcrt::whole_scans(std::nan(""), 1e-3, 1000, n, e));
  EXPECT_FALSE(plcrt::whole_scans(1.0, 1e-300, plcrt::kMaxRunScans, n, e));
}

// ---- 3. Durations and periods ------------------------------------------------------------

TEST(Durations, SimRefusesRunLengthsThatCannotBeMeant) {
  const std::string f = loop_with("", "dur.yaml");
  for (const char* d : {"-1", "nan", "0", "inf", "1e300", "1e-9"}) {
    auto r = cli({"sim", f, "--duration", d, "-q"});
    EXPECT_EQ(r.code, 2) << d;
    EXPECT_NE(r.err.find("--duration"), std::string::npos) << d << ": " << r.err;
  }
  auto ok = cli({"sim", f, "--duration", "20 ms"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("(20 scans)"), std::string::npos) << ok.out;
}

TEST(Durations, DiagramDurationAndPeriodThatCannotBeMeantAreRefusedByCheck) {
  auto a = cli({"check", write("d1.yaml", "plcrt: 1\nperiod: 1 ms\nduration: 1e300 s\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n")});
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("'duration' is 1e+300 s"), std::string::npos) << a.err;
  auto b = cli({"check", write("d2.yaml", "plcrt: 1\nperiod: 1e-300 s\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n")});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("shorter than 1e-09 s"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("d2.yaml:2:9"), std::string::npos) << b.err;
  // Too long: its nanoseconds would not fit the virtual clock (a mutated diagram with
  // 'period: 1e30 s' overflowed k T in the executor).
  auto c = cli({"check", write("d3.yaml", "plcrt: 1\nperiod: 1e30 s\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n")});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("'period' 1e30 s is longer than 3600 s"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("d3.yaml:2:9"), std::string::npos) << c.err;
  EXPECT_EQ(cli({"check", write("d4.yaml", "plcrt: 1\nperiod: 1 h\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n")}).code, 0);
}

TEST(Durations, TestCaseDurationsAreChecked) {
  const std::string diagram = loop_with("", "tc.yaml");
  const std::string f = write("tc.test.yaml", "diagram: tc.yaml\ncases:\n  - name: a\n    duration: -1 s\n"
                                              "    expect: [{at: 1 ms, signal: plant.y, value: 0, tol: 1}]\n");
  auto r = cli({"check", f});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tc.test.yaml:4:15"), std::string::npos) << r.err;
  // Too long for any run: refused by check (which runs one scan) as well as by test.
  const std::string g = write("tc2.test.yaml", "diagram: tc.yaml\ncases:\n  - name: forever\n    duration: 1e300 s\n"
                                               "    expect: [{at: 1 ms, signal: plant.y, value: 0, tol: 1}]\n");
  for (const char* cmd : {"check", "test"}) {
    auto q = cli({cmd, g});
    EXPECT_EQ(q.code, 2) << cmd;
    EXPECT_NE(q.err.find("test case 'forever': the duration is 1e+300 s"), std::string::npos) << q.err;
  }
}

TEST(Lqr, SampleTimeZeroAndHugeAreRefused) {
  write("lqr/A.csv", "-1\n");
  write("lqr/B.csv", "1\n");
  write("lqr/Q.csv", "1\n");
  write("lqr/R.csv", "1\n");
  const std::string d = (dir() / "lqr").string();
  std::vector<std::string> base = {"lqr", "--A", d + "/A.csv", "--B", d + "/B.csv", "--Q", d + "/Q.csv", "--R", d + "/R.csv"};
  auto zero = base;
  zero.insert(zero.end(), {"--dt", "0"});
  auto r0 = cli(zero);
  EXPECT_EQ(r0.code, 2);
  EXPECT_NE(r0.err.find("--dt 0 is not a sample time"), std::string::npos) << r0.err;
  auto huge = base;
  huge.insert(huge.end(), {"--dt", "1e300"});
  auto r1 = cli(huge);
  EXPECT_EQ(r1.code, 2);
  EXPECT_NE(r1.err.find("lost the dynamics"), std::string::npos) << r1.err;
}

TEST(Lqr, SmallRInSiUnitsIsSolved) {
  // Scalar CARE 2 a P - P^2 b^2 / r + q = 0 gives K = b P / r = (a + sqrt(a^2 + b^2 q / r)) / b.
  // a = -1, b = 1, q = 1, r = 1e-14: K = -1 + sqrt(1 + 1e14).
  write("lqr2/A.csv", "-1\n");
  write("lqr2/B.csv", "1\n");
  write("lqr2/Q.csv", "1\n");
  write("lqr2/R.csv", "1e-14\n");
  const std::string d = (dir() / "lqr2").string();
  auto r = cli({"lqr", "--A", d + "/A.csv", "--B", d + "/B.csv", "--Q", d + "/Q.csv", "--R", d + "/R.csv", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const double K = j["K"][0][0].get<double>();
  const double expect = -1.0 + std::sqrt(1.0 + 1e14);
  // The closed loop is 10^7 times faster than the open loop: the Schur-method solve (SB02OD,
  // balanced) alone loses digits on it (4e-4 relative, measured); the Newton refinement after
  // it brings K to rounding.
  EXPECT_NEAR(K / expect, 1.0, 1e-9) << K;
}

TEST(Lqr, IllConditionedRIsRefusedSayingWhy) {
  write("lqr3/A.csv", "-1,0\n0,-2\n");
  write("lqr3/B.csv", "1,0\n0,1\n");
  write("lqr3/Q.csv", "1,0\n0,1\n");
  write("lqr3/R.csv", "1,0\n0,1e-14\n");
  const std::string d = (dir() / "lqr3").string();
  auto r = cli({"lqr", "--A", d + "/A.csv", "--B", d + "/B.csv", "--Q", d + "/Q.csv", "--R", d + "/R.csv"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("condition number"), std::string::npos) << r.err;
}

// ---- 4. Exit codes and silent acceptance --------------------------------------------------

TEST(Silent, JunitToAnUnwritablePathExitsTwo) {
  const std::string diagram = loop_with("", "ju.yaml");
  const std::string f = write("ju.test.yaml", "diagram: ju.yaml\ncases:\n  - name: a\n"
                                              "    expect: [{at: 1 ms, signal: plant.y, value: 0, tol: 1}]\n");
  const std::string blocker = write("ju_blocker", "a file, not a folder");
  auto r = cli({"test", f, "--junit", blocker + "/report.xml"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
}

TEST(Silent, CheckRefusesMetricsThatSimRefuses) {
  const std::string f = loop_with("metrics:\n  m: {max: nosuch.y}\n", "metric.yaml");
  EXPECT_EQ(cli({"sim", f, "-q"}).code, 2);
  auto r = cli({"check", f});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nosuch"), std::string::npos) << r.err;
}

TEST(Silent, ReversedOrNegativeMetricWindowIsRefused) {
  auto r = cli({"check", loop_with("metrics:\n  m: {max: plant.y, from: 2 s, to: 1 s}\n  n: {max: plant.y, from: -1 s}\n", "win.yaml")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("win.yaml:8:36: error: metric 'm': the window is reversed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metric 'n': 'from' is negative"), std::string::npos) << r.err;
}

TEST(Silent, AHoldOnTheWrongMetricOrANegativeOneIsRefused) {
  auto r = cli({"check", loop_with("metrics:\n  m: {max: plant.y, hold: 1 s}\n"
                                   "  n: {settling_time: plant.y, band: 0.1, hold: -1 s}\n", "hold.yaml")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("metric 'm': 'hold' is for settling_time"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("metric 'n': 'hold' is negative"), std::string::npos) << r.err;
}

TEST(Silent, TestFileBoundsThatCannotPassAreRefusedByCheck) {
  loop_with("", "tb.yaml");
  const std::string f = write("tb.test.yaml", R"(diagram: tb.yaml
cases:
  - name: bad
    stimuli:
      setpoint.y: {steps: [[-1 s, 0], [1 s, 1]]}
    expect:
      - {at: 1 ms, signal: plant.y, value: 0, tol: -0.1}
      - {always: plant.y, min: 2, max: 1}
      - {always: plant.y, min: 0, from: 2 s, to: 1 s}
      - {settles: plant.y, band: -1, by: 1 s}
      - {max_error: plant.y, reference: setpoint.y, max: -1}
)");
  auto r = cli({"check", f});
  EXPECT_EQ(r.code, 2);
  for (const char* m : {"tb.test.yaml:5:29: error: stimulus time: -1 s is negative", "'tol' is negative",
                        "'min' 2 is above 'max' 1", "the window is reversed", "'band' is negative", "'max' is negative"})
    EXPECT_NE(r.err.find(m), std::string::npos) << m << "\n" << r.err;
}

TEST(Silent, ASecondYamlDocumentIsRefused) {
  plcrt::Node n;
  plcrt::Diagnostics d;
  EXPECT_FALSE(plcrt::read_yaml_text("a: 1\n---\nb: 2\n", "two.yaml", n, d));
  EXPECT_NE(d.str().find("two.yaml:2:1: error: a second YAML document"), std::string::npos) << d.str();
  plcrt::Diagnostics d2;
  EXPECT_TRUE(plcrt::read_yaml_text("---\na: 1\n", "one.yaml", n, d2)) << d2.str();
}

TEST(Silent, IllFormedUtf8IsRefusedAndWellFormedAccepted) {
  for (const char* bad : {"a: \xC0\xAF\n", "a: \xE0\x80\xAF\n", "a: \xED\xA0\x80\n", "a: \xF4\x90\x80\x80\n",
                          "a: \xF0\x80\x80\xAF\n", "a: \xC1\xBF\n"}) {
    plcrt::Node n;
    plcrt::Diagnostics d;
    EXPECT_FALSE(plcrt::read_yaml_text(bad, "u.yaml", n, d)) << bad;
    EXPECT_NE(d.str().find("u.yaml:1:4: error: not a text file"), std::string::npos) << d.str();
  }
  plcrt::Node n;
  plcrt::Diagnostics d;
  EXPECT_TRUE(plcrt::read_yaml_text("a: \xC2\xB5m \xE2\x82\xAC \xF0\x9F\x98\x80 \xF4\x8F\xBF\xBF\n", "u.yaml", n, d)) << d.str();
}

TEST(Silent, PassThroughSubsystemWiredToItselfIsACircle) {
  auto r = cli({"check", write("self.yaml", "plcrt: 1\nsubsystems:\n  pass:\n    inputs: [u]\n    outputs: {y: $u}\n"
                                            "    blocks: {}\nblocks:\n  p: {type: pass, in: p.y}\n")});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("refer to each other in a circle"), std::string::npos) << r.err;
}

// ---- 5. Numbers that are not numbers ------------------------------------------------------

TEST(NotNumbers, KinRefusesNanPoints) {
  auto ik = cli({"kin", "ik", "nan", "nan", "nan"});
  EXPECT_EQ(ik.code, 2);
  EXPECT_NE(ik.err.find("not a finite number"), std::string::npos) << ik.err;
  EXPECT_EQ(ik.out.find("nan"), std::string::npos);
  auto j = cli({"kin", "jacobian", "0", "nan", "-0.5"});
  EXPECT_EQ(j.code, 2);
  EXPECT_EQ(j.out.find("nan"), std::string::npos);
}

TEST(NotNumbers, OneRowCsvWithNanIsAnErrorNotAHeader) {
  auto r = cli({"kin", "ik", "--input", write("nan.csv", "0, nan, -0.5\n")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nan.csv:1:4: error: CSV column 2: found 'nan'; expected a finite number"), std::string::npos) << r.err;
  auto h = cli({"kin", "ik", "--input", write("hdr.csv", "x,y,z\n")});
  EXPECT_EQ(h.code, 2);
  EXPECT_NE(h.err.find("no rows of numbers after the header"), std::string::npos) << h.err;
}

TEST(NotNumbers, DirectoryAsInputCsvIsRefused) {
  fs::create_directories(dir() / "adir.csv");
  auto r = cli({"kin", "ik", "--input", (dir() / "adir.csv").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  auto n = cli({"nn", "train", (dir() / "adir.csv").string(), "--layers", "1,2,1", "-o", (dir() / "w2.yaml").string()});
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.err.find("is a directory"), std::string::npos) << n.err;
}

TEST(NotNumbers, CsvTableReaderRules) {
  plcrt::CsvTable t;
  plcrt::Diagnostics d;
  ASSERT_TRUE(plcrt::parse_csv_table("# c\nx, y\n1, 2\n\n3,4\n", "t.csv", t, d)) << d.str();
  EXPECT_EQ(t.header, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(t.header_line, 2);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.lines, (std::vector<int>{3, 5}));
  EXPECT_EQ(t.rows[1][1], 4.0);
  plcrt::Diagnostics e;
  EXPECT_FALSE(plcrt::parse_csv_table("1,2\ninf,3\n", "t.csv", t, e));
  EXPECT_NE(e.str().find("t.csv:2:1:"), std::string::npos) << e.str();
}

// ---- 6. Output files ----------------------------------------------------------------------

TEST(Output, TraceThroughASymlinkReplacesTheTargetAndKeepsTheLink) {
  const std::string f = loop_with("", "out.yaml");
  const std::string target = write("real_trace.csv", "old");
  const fs::path link = dir() / "link_trace.csv";
  fs::remove(link);
  fs::create_symlink(target, link);
  auto r = cli({"sim", f, "--trace", link.string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(slurp(target).rfind("t,", 0), 0u);
}

TEST(Output, TraceIntoAFifoWritesThroughAndKeepsTheFifo) {
  const std::string f = loop_with("", "fifo.yaml");
  const fs::path fifo = dir() / "trace.fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo.string()); });
  auto r = cli({"sim", f, "--trace", fifo.string(), "-q"});
  reader.join();
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_fifo(fs::status(fifo)));
  EXPECT_EQ(got.rfind("t,", 0), 0u);
  // 50 ms at 1 ms: 50 rows and the header.
  EXPECT_EQ(std::count(got.begin(), got.end(), '\n'), 51);
}

TEST(Output, SigintDuringALongTraceLeavesNoTemporaryFile) {
  const fs::path d = dir() / "sigint";
  fs::create_directories(d);
  const std::string f = loop_with("", "sigint/long.yaml");
  const std::string trace = (d / "trace.csv").string();
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // A test runner started in the background may ignore SIGINT; the child must not.
    ::signal(SIGINT, SIG_DFL);
    ::execl(PLCRT_EXE, PLCRT_EXE, "sim", f.c_str(), "--duration", "1e6 s", "--trace", trace.c_str(), "-q",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the temporary trace exists, then interrupt.
  bool seen = false;
  for (int i = 0; i < 600 && !seen; ++i) {
    for (const auto& e : fs::directory_iterator(d))
      seen = seen || e.path().filename().string().find(".tmp") != std::string::npos;
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(seen);
  ::kill(pid, SIGINT);
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 600 && done == 0; ++i) {
    done = ::waitpid(pid, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (done == 0) {  // never hang the suite
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "plcrt sim did not stop on SIGINT";
  }
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Output, FailedOutputLeavesNoTemporaryFile) {
  const fs::path d = dir() / "failed";
  fs::create_directories(d / "target_is_dir");
  auto r = cli({"schema", "-o", (d / "target_is_dir").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

// ---- 7. Locations and wording -------------------------------------------------------------

TEST(Wording, MissingCsvIncludeIsReportedWhereItIsNamed) {
  auto r = cli({"check", loop_with("  t: {type: math.gain, k: {include: missing.csv}, in: plant.y}\n", "csvinc.yaml")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("csvinc.yaml:7:37: error: cannot open"), std::string::npos) << r.err;
}

TEST(Wording, TestFileWithAMissingDiagramPointsAtItsLine) {
  auto r = cli({"check", write("nodiag.test.yaml", "diagram: nowhere.yaml\ncases:\n  - name: a\n"
                                                   "    expect: [{at: 1 ms, signal: x.y, value: 0}]\n")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nodiag.test.yaml:1:10: error: the diagram"), std::string::npos) << r.err;
}

TEST(Wording, MissingSubsystemOutputNamesTheInstance) {
  auto r = cli({"check", write("subout.yaml", R"(plcrt: 1
subsystems:
  s:
    inputs: [u]
    outputs: {y: g.y}
    blocks:
      g: {type: math.gain, k: 2, in: $u}
blocks:
  src: {type: signal.step, time: 0, final: 1}
  x: {type: s, in: src.y}
  r: {type: math.gain, k: 1, in: x.z}
)")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("instance 'x' of subsystem 's' has no output 'z'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unknown block 'x'"), std::string::npos) << r.err;
}

TEST(Wording, AHugeNameIsNotEchoedInFull) {
  // (yaml-cpp refuses a key longer than 1024 characters by itself; a value may be any length.)
  const std::string name(1 << 20, 'q');
  auto r = cli({"check", loop_with("  g: {type: math.gain, k: 1, in: " + name + ".y}\n", "bigname.yaml")});
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 20000u);
  EXPECT_NE(r.err.find("(1048576 bytes)"), std::string::npos) << r.err.substr(0, 2000);
}

TEST(Wording, IntegerTooLargeReadsAsASizeNotAType) {
  plcrt::Diagnostics d;
  plcrt::Node root;
  auto r = cli({"check", write("bigint.yaml", "plcrt: 1\nblocks:\n  m: {type: filter.butterworth, width: 99999999999999999999999}\n")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is too large"), std::string::npos) << r.err;
}

// A count in a .fis above the cap is said to be one (it is an integer), the count that cannot
// be read is not compared with the sections found (no second error), and `plcrt check` reads a
// .fis as a rule base, not as YAML.
TEST(Wording, FisCountsAboveTheCapSaySoOnceAndCheckReadsAFis) {
  std::ifstream in(std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/fuzzy/seed002_position.fis");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string good = ss.str();
  auto ok = cli({"check", write("good.fis", good)});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("ok (Mamdani rule base"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("49 rules"), std::string::npos) << ok.out;
  for (const std::string key : {"NumInputs", "NumRules", "NumMFs"}) {
    std::string bad = good;
    const auto at = bad.find(key + "=");
    ASSERT_NE(at, std::string::npos) << key;
    bad.replace(at, bad.find('\n', at) - at, key + "=1000000000");
    auto r = cli({"check", write("bad.fis", bad)});
    EXPECT_EQ(r.code, 2) << key;
    EXPECT_NE(r.err.find(key + " = '1000000000': above the limit of 1000000"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("expected a non-negative integer"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(" but "), std::string::npos) << "a cascade: " << r.err;
    EXPECT_NE(r.err.find("bad.fis: 1 error"), std::string::npos) << r.err;
  }
}

TEST(Wording, DiagnosticWithoutAFileHasNoUnknownPrefix) {
  plcrt::Diagnostics d;
  d.error({}, "cannot open rule-base file 'x.fis'");
  EXPECT_EQ(d.str(), "error: cannot open rule-base file 'x.fis'\n");
}

// ---- 8. Includes are confined ---------------------------------------------------------------

TEST(Includes, EscapingTheDiagramTreeIsRefusedUnlessAllowed) {
  write("outside.yaml", "{k: 2}\n");
  const std::string f = write("tree/sub/inc.yaml", "plcrt: 1\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n"
                                                   "  g: {type: math.gain, k: {include: ../../outside.yaml}, in: s.y}\n");
  ::unsetenv("PLCRT_INCLUDE_PATH");
  auto r = cli({"check", f});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("inc.yaml:4:37: error: include '../../outside.yaml' resolves to"), std::string::npos) << r.err;
  auto etc = cli({"check", write("tree/etc.yaml", "plcrt: 1\nblocks: {include: ../../../../../../../../etc/passwd}\n")});
  EXPECT_EQ(etc.code, 2);
  EXPECT_NE(etc.err.find("outside the allowed folders"), std::string::npos) << etc.err;
  // Allowed through PLCRT_INCLUDE_PATH: then the include is read (and k: {k: 2} is a mapping,
  // which math.gain refuses as a parameter: a different, later error).
  ::setenv("PLCRT_INCLUDE_PATH", dir().c_str(), 1);
  auto ok = cli({"check", f});
  ::unsetenv("PLCRT_INCLUDE_PATH");
  EXPECT_EQ(ok.err.find("resolves to"), std::string::npos) << ok.err;
  // A symbolic link inside the tree that points out of it is refused too.
  fs::remove(dir() / "tree" / "sub" / "link.yaml");
  fs::create_symlink(dir() / "outside.yaml", dir() / "tree" / "sub" / "link.yaml");
  auto l = cli({"check", write("tree/sub/viasym.yaml", "plcrt: 1\nblocks:\n  s: {type: signal.step, time: 0, final: 1}\n"
                                                        "  g: {type: math.gain, k: {include: link.yaml}, in: s.y}\n")});
  EXPECT_NE(l.err.find("resolves to"), std::string::npos) << l.err;
}

}  // namespace
