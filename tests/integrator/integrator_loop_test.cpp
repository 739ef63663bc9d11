// The integrator's daily loop, through the command line in-process: units where users write
// them, overrides, wiring messages, inspect/graph/check agreement, subsystem files, assertion
// times, plots with units. Expected values are written by hand from the inputs (a step's final
// value, a task's period, the standard atmosphere), never computed with the code under test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "env.hpp"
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

std::string src(const std::string& rel) { return std::string(PLCRT_SOURCE_DIR) + "/" + rel; }

fs::path tmpdir() {
  fs::path p = fs::temp_directory_path() / ("plcrt_integrator_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

std::string write(const std::string& name, const std::string& text) {
  fs::path p = tmpdir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (auto p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

bool have_matplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0; }

}  // namespace

// ---- 12: units where users write them ----

TEST(Units, GaugeAndAbsolutePressures) {
  using plcrt::parse_quantity;
  double v = 0;
  std::string err;
  ASSERT_TRUE(parse_quantity("6 bar", "Pa(g)", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 600000.0);  // no reference written: the parameter's (gauge)
  ASSERT_TRUE(parse_quantity("6 barg", "Pa(g)", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 600000.0);
  ASSERT_TRUE(parse_quantity("7.01325 bara", "Pa(g)", v, err)) << err;
  EXPECT_NEAR(v, 600000.0, 1e-6);  // 701325 Pa absolute - 101325 Pa
  ASSERT_TRUE(parse_quantity("6 barg", "Pa(a)", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 701325.0);
  ASSERT_TRUE(parse_quantity("100 kPa(a)", "Pa(g)", v, err)) << err;
  EXPECT_NEAR(v, -1325.0, 1e-9);
  ASSERT_TRUE(parse_quantity("14.5 psig", "Pa(g)", v, err)) << err;
  EXPECT_NEAR(v, 14.5 * 6894.757293168, 1e-6);
  // A reference on a difference, or inside a compound unit, is refused.
  EXPECT_FALSE(parse_quantity("6 barg", "Pa", v, err));
  EXPECT_NE(err.find("difference"), std::string::npos) << err;
  EXPECT_FALSE(parse_quantity("6 barg/s", "Pa/s", v, err));
  EXPECT_NE(err.find("compound"), std::string::npos) << err;
}

TEST(Units, SignalUnitAcceptsAnyDimension) {
  using plcrt::parse_quantity;
  double v = 0;
  std::string err;
  ASSERT_TRUE(parse_quantity("300 mm", "any", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 0.3);
  ASSERT_TRUE(parse_quantity("6 bar", "any", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 600000.0);
  ASSERT_TRUE(parse_quantity("2", "any", v, err)) << err;
  EXPECT_DOUBLE_EQ(v, 2.0);
  EXPECT_FALSE(parse_quantity("3 furlongs", "any", v, err));
  EXPECT_EQ(plcrt::quantity_si_unit("300 mm"), "m");
  EXPECT_EQ(plcrt::quantity_si_unit("6 bar"), "Pa");
  EXPECT_EQ(plcrt::quantity_si_unit("50 mm/s"), "m/s");
  EXPECT_EQ(plcrt::quantity_si_unit("2"), "");
}

TEST(Units, StepSetpointInMillimetres) {
  const std::string d = write("step_mm.yaml",
                              "period: 1 ms\nduration: 100 ms\n"
                              "blocks:\n  sp: {type: signal.step, time: 10 ms, final: 300 mm}\n"
                              "metrics:\n  last: {final: sp.y}\n");
  CliRun r = cli({"sim", d});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("last = 0.3\n"), std::string::npos) << r.out;
  // The output takes the unit its values were written in.
  CliRun j = cli({"inspect", d, "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  auto js = nlohmann::json::parse(j.out);
  EXPECT_EQ(js["blocks"][0]["outputs"]["y"]["unit"], "m");
  EXPECT_DOUBLE_EQ(js["blocks"][0]["params"]["final"]["value"].get<double>(), 0.3);
  // Values of one signal share one dimension.
  const std::string bad = write("step_mixed.yaml",
                                "blocks:\n  sp: {type: signal.step, initial: 1 bar, final: 300 mm}\n");
  CliRun b = cli({"check", bad});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("step_mixed.yaml:2:50: error: parameter 'final'"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("share one unit"), std::string::npos) << b.err;
}

TEST(Units, EveryEmulatorTakesGaugeSupplyPressure) {
  // 6 bar, 6 barg and 87.0226 psig (6 bar in psi, rounded) drive the same cylinder; the old
  // absolute parameter name is refused with the new one suggested.
  auto diagram = [](const std::string& name, const std::string& supply) {
    return write(name, "period: 1 ms\nduration: 200 ms\nblocks:\n  cmd: {type: signal.step, time: 20 ms, initial: 5, final: 8}\n"
                       "io:\n  cyl: {type: emulator.cylinder, " + supply + ", noise: false, in: {valve_cmd: cmd.y}}\n"
                       "metrics:\n  p: {max: cyl.true_p_max}\n  x: {final: cyl.true_position}\n");
  };
  auto metrics = [](const std::string& d) {
    const std::string out = (tmpdir() / (fs::path(d).stem().string() + ".json")).string();
    CliRun r = cli({"sim", d, "--metrics-json", out, "-q"});
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(slurp(out));
  };
  auto a = metrics(diagram("p_bar.yaml", "supply_pressure_gauge: 6 bar"));
  auto b = metrics(diagram("p_barg.yaml", "supply_pressure_gauge: 6 barg"));
  EXPECT_EQ(a.dump(), b.dump());  // bit-identical: the same SI value
  auto c = metrics(diagram("p_bara.yaml", "supply_pressure_gauge: 7.01325 bara"));
  EXPECT_NEAR(c["x"].get<double>(), a["x"].get<double>(), 1e-9);
  CliRun old = cli({"check", diagram("p_old.yaml", "supply_pressure: 701325 Pa")});
  EXPECT_EQ(old.code, 2);
  EXPECT_NE(old.err.find("unknown parameter 'supply_pressure'"), std::string::npos) << old.err;
  EXPECT_NE(old.err.find("'supply_pressure_gauge'"), std::string::npos) << old.err;
}

TEST(Units, TestFileTolerancesWithUnits) {
  write("tol.yaml", "period: 1 ms\nduration: 100 ms\nblocks:\n  sp: {type: signal.step, time: 10 ms, final: 300 mm}\n"
                    "  raw: {type: signal.step, final: 1}\n");
  const std::string ok = write("tol_ok.test.yaml",
                               "diagram: tol.yaml\ncases:\n  - name: in mm\n    expect:\n"
                               "      - {at: 50 ms, signal: sp.y, value: 300.4 mm, tol: 0.5 mm}\n"
                               "      - {always: sp.y, min: 0 mm, max: 30 cm}\n"
                               "      - {settles: sp.y, target: 300 mm, band: 1 mm, by: 90 ms}\n");
  CliRun r = cli({"test", ok});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  const std::string fail = write("tol_fail.test.yaml",
                                 "diagram: tol.yaml\ncases:\n  - name: too tight\n    expect:\n"
                                 "      - {at: 50 ms, signal: sp.y, value: 300.6 mm, tol: 0.5 mm}\n");
  CliRun f = cli({"test", fail});
  EXPECT_EQ(f.code, 1) << f.out << f.err;
  const std::string nounit = write("tol_nounit.test.yaml",
                                   "diagram: tol.yaml\ncases:\n  - name: raw\n    expect:\n"
                                   "      - {at: 50 ms, signal: raw.y, value: 1, tol: 1 mm}\n");
  CliRun n = cli({"check", nounit});
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.err.find("tol_nounit.test.yaml:5:51: error: 'tol': '1 mm' has a unit, but 'raw.y' declares none"), std::string::npos)
      << n.err;
  const std::string wrongdim = write("tol_dim.test.yaml",
                                     "diagram: tol.yaml\ncases:\n  - name: dim\n    expect:\n"
                                     "      - {at: 50 ms, signal: sp.y, value: 0.3, tol: 1 bar}\n");
  CliRun w = cli({"check", wrongdim});
  EXPECT_EQ(w.code, 2);
  EXPECT_NE(w.err.find("does not fit"), std::string::npos) << w.err;
}

// ---- 13: --set ----

TEST(Overrides, ErrorsNameTheirArgument) {
  CliRun r = cli({"sim", src("diagrams/examples/three_axes.yaml"), "--set", "x/p.k=1", "--set", "x/p.kk=1", "-q"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--set #2 (x/p.kk=1): error: unknown parameter 'kk'"), std::string::npos) << r.err;
  CliRun m = cli({"sim", src("diagrams/examples/three_axes.yaml"), "--set", "novalue", "-q"});
  EXPECT_NE(m.err.find("--set #1 (novalue): error: malformed override"), std::string::npos) << m.err;
}

TEST(Overrides, TaskPeriods) {
  const std::string d = write("tasks.yaml",
                              "period: 1 ms\ntasks: {slow: 10 ms}\nblocks:\n"
                              "  s: {type: signal.step, final: 1, task: slow}\n  g: {type: math.gain, k: 2, in: s.y, task: slow}\n");
  CliRun r = cli({"inspect", d, "--json", "--set", "tasks.slow=20ms"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["tasks"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["tasks"][1]["period"].get<double>(), 0.02);
  EXPECT_EQ(j["tasks"][1]["divisor"], 20);
  CliRun typo = cli({"inspect", d, "--set", "tasks.slo=20ms"});
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("no task named 'slo'; did you mean 'slow'?"), std::string::npos) << typo.err;
  CliRun bad = cli({"inspect", d, "--set", "tasks.slow=2 V"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--set #1 (tasks.slow=2 V)"), std::string::npos) << bad.err;
}

TEST(Overrides, OneBadTaskPeriodOneError) {
  const std::string d = write("badtask.yaml",
                              "period: 1 ms\ntasks: {slow: 1.5 ms}\nblocks:\n"
                              "  a: {type: signal.step, task: slow}\n  b: {type: math.gain, k: 2, in: a.y, task: slow}\n"
                              "  c: {type: math.gain, k: 2, in: b.y, task: slow}\n");
  CliRun r = cli({"check", d});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count(r.err, "error:"), 1) << r.err;
  EXPECT_EQ(r.err.find("unknown task"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": 1 error\n"), std::string::npos) << r.err;
}

// ---- 14: wiring messages ----

TEST(Wiring, PortSuggestionAndElementIndex) {
  const std::string d = write("ports.yaml",
                              "blocks:\n  s: {type: signal.step}\n  g: {type: math.gain, k: 2, in: s.yy}\n");
  CliRun r = cli({"check", d});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("ports.yaml:3:34: error: input 'u' of block 'g': block 's' (signal.step) has no output 'yy'; did you mean 'y'?"),
            std::string::npos)
      << r.err;
  const std::string e = write("elem.yaml",
                              "blocks:\n  v: {type: math.constant, value: [1, 2, 3, 4]}\n  g: {type: math.gain, k: 2, in: \"v.y[3]\"}\n");
  CliRun x = cli({"check", e});
  EXPECT_EQ(x.code, 2);
  EXPECT_EQ(x.err.find("size mismatch"), std::string::npos) << x.err;
  EXPECT_NE(x.err.find("picks element 3 of the 4-element 'v.y'"), std::string::npos) << x.err;
  EXPECT_NE(x.err.find("signal.selector"), std::string::npos) << x.err;
}

// ---- 15: inspect, graph, check agree ----

TEST(Inspect, UnitsTunableAndNumbers) {
  CliRun r = cli({"inspect", src("diagrams/examples/three_axes.yaml"), "--json", "--block", "x/plant"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  const auto& p = j["blocks"][0]["params"];
  ASSERT_TRUE(p["tau"]["value"].is_number()) << p.dump();
  EXPECT_DOUBLE_EQ(p["tau"]["value"].get<double>(), 0.2);
  EXPECT_EQ(p["tau"]["unit"], "s");
  EXPECT_TRUE(p["tau"]["tunable"].is_boolean());
  EXPECT_TRUE(j["blocks"][0]["derived"]["delay_scans"].is_number());
  CliRun t = cli({"inspect", src("diagrams/examples/pid_fopdt.yaml")});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("    kp = "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("(tunable)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("    tau = 0.5 s\n"), std::string::npos) << t.out;
}

TEST(Inspect, GraphInspectCheckAgree) {
  const std::string f = src("diagrams/emulator/cylinder_step.yaml");
  CliRun c = cli({"check", f});
  CliRun i = cli({"inspect", f});
  CliRun g = cli({"graph", f});
  ASSERT_EQ(c.code, 0) << c.err;
  ASSERT_EQ(i.code, 0) << i.err;
  ASSERT_EQ(g.code, 0) << g.err;
  // One block and one module, counted alike.
  EXPECT_NE(c.out.find("ok (1 block, 1 I/O module,"), std::string::npos) << c.out;
  EXPECT_NE(i.out.find("1 block, 1 I/O module,"), std::string::npos) << i.out;
  // Positions 1-based in both: inspect's "#1 name" is the block graph labels "#1".
  auto pos = i.out.find("\n#1 ");
  ASSERT_NE(pos, std::string::npos) << i.out;
  const std::string first = i.out.substr(pos + 4, i.out.find(' ', pos + 4) - pos - 4);
  const auto line = g.out.find("  \"" + first + "\" [label=");
  ASSERT_NE(line, std::string::npos) << g.out;
  EXPECT_NE(g.out.substr(line, g.out.find('\n', line) - line).find("\\n#1"), std::string::npos) << g.out;
  EXPECT_EQ(g.out.find("\\n#0"), std::string::npos) << g.out;
}

TEST(Graph, ShowsChosenParameters) {
  CliRun g = cli({"graph", src("diagrams/examples/pid_fopdt.yaml"), "--params", "kp,plant.tau", "--set", "pid.kp=3.5"});
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("kp\\ =\\ 3.5"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("tau\\ =\\ 0.5"), std::string::npos) << g.out;
  CliRun bad = cli({"graph", src("diagrams/examples/pid_fopdt.yaml"), "--params", "kpp"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("did you mean 'kp'?"), std::string::npos) << bad.err;
}

// ---- 16: subsystem files ----

TEST(Check, SubsystemFileAsSubsystem) {
  CliRun r = cli({"check", src("diagrams/seeds/data/ph_ldr_axis.yaml")});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ok (subsystem 'ph_ldr_axis'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'net' has no default"), std::string::npos) << r.out;
  const std::string bad = write("axis_bad.yaml",
                                "inputs: [ref]\noutputs: {y: g.y}\nparams: {k: 2}\nblocks:\n"
                                "  g: {type: math.gainn, k: $k, in: $ref}\n");
  CliRun b = cli({"check", bad});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("axis_bad.yaml:5:13: error: unknown block type 'math.gainn'; did you mean 'math.gain'?"), std::string::npos)
      << b.err;
  EXPECT_EQ(b.err.find("unknown key 'inputs'"), std::string::npos) << b.err;
  const std::string bad2 = write("axis_bad2.yaml", "inputs: [ref]\nblocks:\n  h: {type: math.gain, k: $kk, in: $ref}\n");
  CliRun b2 = cli({"check", bad2});
  EXPECT_EQ(b2.code, 2);
  EXPECT_NE(b2.err.find("axis_bad2.yaml:3:27: error: unknown parameter '$kk' in subsystem 'axis_bad2'"), std::string::npos) << b2.err;
  EXPECT_EQ(b.err.find("unknown key 'inputs'"), std::string::npos) << b.err;
}

// ---- 18: assertion times and windows ----

TEST(Check, AssertionBeyondDurationAndWindowAtStep) {
  write("short.yaml", "period: 1 ms\nduration: 1 s\nblocks:\n  sp: {type: signal.step, time: 500 ms, final: 1}\n"
                      "metrics:\n  before: {max: sp.y, to: 500 ms}\n");
  CliRun w = cli({"check", (tmpdir() / "short.yaml").string()});
  EXPECT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.err.find("short.yaml:6:17: warning: the window of 'before' ends at t=0.5 s, where 'sp' (signal.step) steps"),
            std::string::npos)
      << w.err;
  const std::string t = write("short.test.yaml",
                              "diagram: short.yaml\ncases:\n  - name: late\n    expect:\n"
                              "      - {at: 2 s, signal: sp.y, value: 1}\n");
  CliRun c = cli({"check", t});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("short.test.yaml:5:9: error: 'at' at t=2 s lies beyond the end of the run (1 s)"), std::string::npos) << c.err;
}

// ---- 19: null on the console ----

TEST(Sim, MissingValuePrintsNull) {
  const std::string d = write("never.yaml",
                              "period: 1 ms\nduration: 50 ms\nblocks:\n  s: {type: signal.step, final: 1}\n"
                              "metrics:\n  settle: {settling_time: s.y, target: 5, band: 0.1}\n");
  const std::string mj = (tmpdir() / "never.json").string();
  CliRun r = cli({"sim", d, "--metrics-json", mj});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("  settle = null\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
  EXPECT_TRUE(nlohmann::json::parse(slurp(mj))["settle"].is_null());
}

// ---- 11: plots ----

TEST(Plots, SectionIsValidated) {
  // Shape errors at load time, signal and unit errors once the diagram is compiled.
  const std::string s = write("plots_shape.yaml",
                              "blocks:\n  sp: {type: signal.step, final: 300 mm}\nplots:\n  shape: {signal: [sp.y]}\n  empty: []\n"
                              "  unit: {signals: [sp.y], unit: furlong}\n");
  CliRun r0 = cli({"check", s});
  EXPECT_EQ(r0.code, 2);
  EXPECT_NE(r0.err.find("plots_shape.yaml:4:11: error: unknown key 'signal' in plot 'shape'; did you mean 'signals'?"), std::string::npos)
      << r0.err;
  EXPECT_NE(r0.err.find("plots_shape.yaml:5:10: error: plot 'empty' must list its signals"), std::string::npos) << r0.err;
  EXPECT_NE(r0.err.find("plots_shape.yaml:6:33: error: plot 'unit': unknown unit 'furlong'"), std::string::npos) << r0.err;
  const std::string d = write("plots_bad.yaml",
                              "blocks:\n  sp: {type: signal.step, final: 300 mm}\n  p: {type: signal.step, final: 6 bar}\n"
                              "plots:\n  mixed: [sp.y, p.y]\n  wrong: {signals: [sp.y], unit: bar}\n  typo: [sp.yy]\n");
  CliRun r = cli({"check", d});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("plots_bad.yaml:5:17: error: plot 'mixed': 'p.y' is in Pa but 'sp.y' is in m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plots_bad.yaml:6:34: error: plot 'wrong': unit 'bar'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plots_bad.yaml:7:10: error: plot 'typo': block 'sp' (signal.step) has no output 'yy'; did you mean 'y'?"),
            std::string::npos)
      << r.err;
}

TEST(Plots, SidecarUnitsAndEveryTracedSignal) {
  // 20 signals of three units: the trace keeps its plain CSV, the sidecar names each unit.
  std::string text = "period: 1 ms\nduration: 20 ms\nblocks:\n";
  for (int i = 0; i < 12; ++i) text += "  x" + std::to_string(i) + ": {type: signal.step, final: " + std::to_string(i) + " mm}\n";
  for (int i = 0; i < 6; ++i) text += "  p" + std::to_string(i) + ": {type: signal.step, final: " + std::to_string(i) + " bar}\n";
  text += "  u0: {type: signal.step, final: 1}\n  u1: {type: signal.step, final: 2}\n";
  text += "plots:\n  pair: {signals: [x1.y, x2.y], unit: mm}\n";
  const std::string d = write("many.yaml", text);
  const std::string trace = (tmpdir() / "many.csv").string();
  CliRun r = cli({"sim", d, "--trace", trace, "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(trace);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x0.y,x1.y,x2.y,x3.y,x4.y,x5.y,x6.y,x7.y,x8.y,x9.y,x10.y,x11.y,p0.y,p1.y,p2.y,p3.y,p4.y,p5.y,u0.y,u1.y");
  auto meta = nlohmann::json::parse(slurp(trace + ".meta.json"));
  EXPECT_EQ(meta["units"]["t"], "s");
  EXPECT_EQ(meta["units"]["x3.y"], "m");
  EXPECT_EQ(meta["units"]["p1.y"], "Pa");
  EXPECT_EQ(meta["units"]["u0.y"], "");
  ASSERT_EQ(meta["panels"].size(), 1u);
  EXPECT_EQ(meta["panels"][0]["unit"], "mm");
  EXPECT_DOUBLE_EQ(meta["panels"][0]["scale"].get<double>(), 1000.0);
  if (!have_matplotlib()) GTEST_SKIP() << "no /usr/bin/python3 with matplotlib";
  // Panels: pair (2), m (10 -> 8 + 2), Pa (6), no unit (2): five panels, one figure.
  const std::string png = (tmpdir() / "many.png").string();
  CliRun p = cli({"sim", d, "--plot", png});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_FALSE(fs::exists(tmpdir() / "many-2.png"));
  EXPECT_NE(p.out.find("  plot " + png + "\n"), std::string::npos) << p.out;
  // The script alone says what it drew: every signal, once.
  const std::string cmd = "/usr/bin/python3 " + src("tools/plot_trace.py") + " " + trace + " -o " + (tmpdir() / "alone.png").string() +
                          " > " + (tmpdir() / "alone.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp((tmpdir() / "alone.txt").string()), "plot_trace: 20 lines in 5 panels: " + (tmpdir() / "alone.png").string() + "\n");
}

TEST(Plots, MoreFiguresWhenNeeded) {
  if (!have_matplotlib()) GTEST_SKIP() << "no /usr/bin/python3 with matplotlib";
  // 60 unit-less signals: 8 lines a panel -> 8 panels, 6 panels a figure -> 2 figures.
  std::string text = "period: 1 ms\nduration: 5 ms\nblocks:\n";
  for (int i = 0; i < 60; ++i) text += "  s" + std::to_string(i) + ": {type: signal.step, final: " + std::to_string(i) + "}\n";
  const std::string d = write("sixty.yaml", text);
  const std::string png = (tmpdir() / "sixty.png").string();
  std::ofstream(tmpdir() / "sixty-3.png") << "stale";  // from an earlier run: removed
  CliRun p = cli({"sim", d, "--plot", png});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_TRUE(fs::exists(tmpdir() / "sixty-2.png"));
  EXPECT_FALSE(fs::exists(tmpdir() / "sixty-3.png"));
  EXPECT_NE(p.out.find("plot " + png + " and 1 more figure (" + (tmpdir() / "sixty-2.png").string() + ")"), std::string::npos) << p.out;
}
