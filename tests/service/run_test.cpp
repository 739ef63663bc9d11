// `plcrt run` as a process, the way systemd or an integrator starts it: durations, signals, the
// overrun policies, the watchdog, station files, statistics and the trace. Each test starts the
// executable itself and bounds its own waiting; none asserts on a timing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "proc.hpp"

namespace fs = std::filesystem;
using namespace plcrt_service;

namespace {

const char* kSmall = R"(
period: 1 ms
blocks:
  r: {type: signal.ramp, slope: 1}
  g: {type: math.gain, k: 2, in: r.y}
)";

}  // namespace

TEST(Run, RunsForTheWallTimeItIsGivenAndWritesStatistics) {
  const auto d = write("small.yaml", kSmall);
  const auto stats = tmpdir() / "small.stats.json";
  Proc p = run({"run", d.string(), "--duration", "300 ms", "--stats-json", stats.string()});
  ASSERT_EQ(p.code, 0) << p.stderr_text << p.stdout_text;
  EXPECT_NE(p.stdout_text.find("(the duration ran out)"), std::string::npos) << p.stdout_text;
  EXPECT_NE(p.stdout_text.find("wake-up latency [us]"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(stats));
  // Every deadline of the 300 ms is either scanned or skipped (an overrun in the last period
  // may skip deadlines past the end, hence >=).
  EXPECT_GE(j["scans"].get<std::uint64_t>() + j["skipped_deadlines"].get<std::uint64_t>(), 300u) << j.dump();
  EXPECT_LE(j["scans"].get<std::uint64_t>(), 300u);
  for (const char* k : {"scans", "overruns", "skipped_deadlines", "latency_ns", "scan_ns", "blocks", "faults"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"min", "p50", "p99", "p999", "max", "mean"}) {
    EXPECT_TRUE(j["latency_ns"].contains(k)) << k;
    EXPECT_TRUE(j["scan_ns"].contains(k)) << k;
  }
  EXPECT_LE(j["latency_ns"]["p50"].get<std::int64_t>(), j["latency_ns"]["p99"].get<std::int64_t>());
  EXPECT_LE(j["latency_ns"]["p99"].get<std::int64_t>(), j["latency_ns"]["max"].get<std::int64_t>());
  ASSERT_EQ(j["blocks"].size(), 2u);
  EXPECT_EQ(j["blocks"][0]["name"], "r");
  EXPECT_EQ(j["blocks"][0]["type"], "signal.ramp");
  EXPECT_TRUE(j["blocks"][0].contains("mean_ns"));
  EXPECT_TRUE(j["blocks"][0].contains("max_ns"));
  EXPECT_TRUE(j["faults"].empty());
  EXPECT_TRUE(j["final"].get<bool>());
}

TEST(Run, DurationsThatCannotBeMeantAreRefused) {
  const auto d = write("small.yaml", kSmall);
  for (const char* bad : {"0", "-1", "0 s", "nan", "inf", "2 parsecs", "1e300"}) {
    Proc p = run({"run", d.string(), "--duration", bad});
    EXPECT_EQ(p.code, 2) << bad << ": " << p.stderr_text;
    EXPECT_NE(p.stderr_text.find("--duration"), std::string::npos) << bad << ": " << p.stderr_text;
  }
  Proc p = run({"run", d.string(), "--duration", "0.05"});  // a bare number is seconds
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  Proc q = run({"run", d.string(), "--priority", "200"});
  EXPECT_EQ(q.code, 2);
  EXPECT_NE(q.stderr_text.find("--priority"), std::string::npos) << q.stderr_text;
}

TEST(Run, SigtermStopsCleanlyWithASummary) {
  const auto d = write("small.yaml", kSmall);
  const auto stats = tmpdir() / "term.stats.json";
  Proc p = start({"run", d.string(), "--stats-json", stats.string()});
  ASSERT_TRUE(p.wait_for_output("running"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(p.pid, SIGUSR1);  // a statistics line, not a death
  ASSERT_TRUE(p.wait_for_output("statistics:"));
  kill(p.pid, SIGHUP);
  ASSERT_TRUE(p.wait_for_output("SIGHUP"));
  kill(p.pid, SIGUSR2);
  ASSERT_TRUE(p.wait_for_output("ignored"));
  kill(p.pid, SIGTERM);
  p.wait();
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_NE(p.stdout_text.find("(SIGTERM"), std::string::npos) << p.stdout_text;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_GT(j["scans"].get<std::uint64_t>(), 100u);
  Proc q = start({"run", d.string()});
  ASSERT_TRUE(q.wait_for_output("running"));
  kill(q.pid, SIGINT);
  q.wait();
  EXPECT_EQ(q.code, 0) << q.stderr_text;
  EXPECT_NE(q.stdout_text.find("(SIGINT"), std::string::npos) << q.stdout_text;
}

TEST(Run, OverrunFaultPolicyStopsWithSafeOutputsExitOneAndNamesTheBlock) {
  // About 3 ms of work in a 1 ms period from the first scan on: every scan overruns, and its
  // scan outlasts the period. (It started at 50 ms once; on a loaded CI machine three late
  // wake-ups in a row before then, 3-4.6 ms late, tripped the policy before 'heavy' ran.)
  const auto d = write("heavy.yaml", R"(
period: 1 ms
blocks:
  r: {type: signal.ramp, slope: 1}
  heavy: {type: debug.load, work: 3000000, from: 0 ms, in: r.y}
)");
  const auto stats = tmpdir() / "heavy.stats.json";
  Proc p = run({"run", d.string(), "--duration", "20 s", "--overrun", "fault", "--fault-after", "3", "--stats-json", stats.string()});
  EXPECT_EQ(p.code, 1) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("3 overruns in a row (policy fault)"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("block 'heavy' ran longest"), std::string::npos) << p.stderr_text;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_GE(j["overruns"].get<std::uint64_t>(), 3u);
  ASSERT_FALSE(j["faults"].empty());
  EXPECT_EQ(j["faults"].back()["source"], "overrun");
  ASSERT_FALSE(j["recent_overruns"].empty());
  EXPECT_EQ(j["recent_overruns"].back()["longest_block"], "heavy");
  // On a loaded machine a late wake-up before t = 50 ms can overrun too, with a scan that fit:
  // that one is charged to nobody. Every overrun whose scan outlasted the period is heavy's.
  int long_scans = 0;
  for (const auto& r : j["recent_overruns"]) {
    if (r["scan_ns"].get<std::int64_t>() > j["period_ns"].get<std::int64_t>()) {
      ++long_scans;
      EXPECT_EQ(r["longest_block"], "heavy") << r.dump();
    } else {
      EXPECT_TRUE(r["longest_block"].is_null()) << r.dump();
    }
  }
  EXPECT_GE(long_scans, 1);
  for (const auto& b : j["blocks"])
    if (b["name"] == "heavy") {
      EXPECT_EQ(b["longest_in_overrun"].get<int>(), long_scans);
    }
}

TEST(Run, LogPolicyRunsThroughOverrunsAndReportsThem) {
  const auto d = write("heavy_log.yaml", R"(
period: 1 ms
blocks:
  r: {type: signal.ramp, slope: 1}
  heavy: {type: debug.load, work: 2000000, from: 50 ms, until: 150 ms, in: r.y}
)");
  const auto stats = tmpdir() / "heavy_log.stats.json";
  Proc p = run({"run", d.string(), "--duration", "400 ms", "--stats-json", stats.string()});
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("overrun"), std::string::npos) << p.stderr_text;
  // The report names who the last overrun is charged to: a block, or the scheduler when only
  // the wake-up was late (which on a loaded machine it may be).
  EXPECT_TRUE(p.stderr_text.find("ran longest") != std::string::npos ||
              p.stderr_text.find("scheduling, not the diagram") != std::string::npos)
      << p.stderr_text;
  // Every overrun whose scan itself outlasted the period is charged to the loaded block (on a
  // loaded machine a late wake-up can also overrun, with a short scan: those name whatever ran).
  const auto j = nlohmann::json::parse(slurp(stats));
  int long_scans = 0;
  for (const auto& r : j["recent_overruns"]) {
    if (r["scan_ns"].get<std::int64_t>() <= j["period_ns"].get<std::int64_t>()) {
      EXPECT_TRUE(r["longest_block"].is_null()) << r.dump();
      continue;
    }
    ++long_scans;
    EXPECT_EQ(r["longest_block"], "heavy") << r.dump();
  }
  EXPECT_GT(long_scans, 0) << j.dump();
}

TEST(Run, WatchdogDrivesSafeOutputsWhenAScanHangs) {
  // From t = 100 ms one scan takes many seconds; the watchdog allows 50 periods (50 ms).
  const auto d = write("hang.yaml", R"(
period: 1 ms
blocks:
  r: {type: signal.ramp, slope: 1}
  hang: {type: debug.load, work: 100000000000, from: 100 ms, in: r.y}
)");
  const auto stats = tmpdir() / "hang.stats.json";
  Proc p = run({"run", d.string(), "--watchdog", "50", "--stats-json", stats.string()}, std::chrono::seconds(30));
  EXPECT_EQ(p.code, 1) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("watchdog: no scan completed"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("every output module was driven to its safe values"), std::string::npos) << p.stderr_text;
  const auto j = nlohmann::json::parse(slurp(stats));
  ASSERT_FALSE(j["faults"].empty());
  EXPECT_EQ(j["faults"].back()["source"], "watchdog");
}

TEST(Run, ABlockFaultLatchesSafeOutputsAndExitsOne) {
  const auto d = write("fault.yaml", R"(
period: 1 ms
blocks:
  r: {type: signal.ramp, slope: 1}
  bad: {type: math.gain, k: 1e308, in: r.y}
  worse: {type: math.gain, k: 1e308, in: bad.y}
)");
  Proc p = run({"run", d.string(), "--duration", "200 ms"});
  EXPECT_EQ(p.code, 1) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("block 'worse' (math.gain) faulted"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stdout_text.find("fault:"), std::string::npos) << p.stdout_text;
}

TEST(Run, AStationFileBindsTheDiagramAndItsSettings) {
  write("station_diagram.yaml", R"(
period: 1 ms
blocks:
  cmd: {type: math.constant, value: 5}
  g: {type: math.gain, k: 1, in: cyl.position}
io:
  cyl: {type: emulator.cylinder, in: {valve_cmd: cmd.y}}
)");
  const auto trace = tmpdir() / "station.csv";
  const auto st = write("lab.station.yaml", R"(
station: lab
diagram: station_diagram.yaml
set: {g.k: 3}
io:
  cyl: {type: emulator.cylinder, valve: current5}
realtime: {overrun: log, watchdog_periods: 500}
trace: {file: station.csv, signals: [g.y, cmd.y], decimate: 10}
)");
  const auto stats = tmpdir() / "station.stats.json";
  Proc p = run({"run", st.string(), "--duration", "300 ms", "--stats-json", stats.string()});
  ASSERT_EQ(p.code, 0) << p.stderr_text;
  const std::string csv = slurp(trace);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,g.y,cmd.y");
  const auto rows = static_cast<std::uint64_t>(std::count(csv.begin(), csv.end(), '\n') - 1);
  // Every 10th scan of a real-time run: judged against the scans that ran (a loaded CI
  // machine skips deadlines: one run had 15 rows of 300 ms), not against the wall time.
  const auto j = nlohmann::json::parse(slurp(stats));
  const auto scans = j["scans"].get<std::uint64_t>(), deadlines = scans + j["skipped_deadlines"].get<std::uint64_t>();
  EXPECT_GE(rows, 1u);
  EXPECT_GE(rows * 20, scans) << rows << " rows of " << scans << " scans";  // decimated by about 10, not by 20 or more
  EXPECT_LE(rows * 10, deadlines + 10) << rows << " rows of " << deadlines << " deadlines";  // not every scan
  EXPECT_LE(rows, 31u);
  // The station's override of the gain is in force: cmd is 5, g.y = 3 * position.
  EXPECT_NE(csv.find(",5\n"), std::string::npos);
  // Errors in a station file: located, listed, nothing started.
  const auto bad = write("bad.station.yaml", R"(
diagram: station_diagram.yaml
realtime: {priority: 300, overun: log}
io:
  cyll: {type: emulator.cylinder}
)");
  Proc b = run({"run", bad.string(), "--duration", "100 ms"});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.stderr_text.find("bad.station.yaml:3:27: error: unknown key 'overun'"), std::string::npos) << b.stderr_text;
  EXPECT_NE(b.stderr_text.find("'realtime.priority': 300 is outside 0..99"), std::string::npos) << b.stderr_text;
  Proc c = run({"run", write("bad2.station.yaml", "diagram: station_diagram.yaml\nio:\n  cyll: {type: emulator.cylinder}\n").string(),
                "--duration", "100 ms"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.stderr_text.find("module 'cyll', which the diagram does not declare; did you mean 'cyl'?"), std::string::npos)
      << c.stderr_text;
}

TEST(Run, RequireRtRefusesToStartWhenSchedFifoIsRefused) {
  const auto d = write("small.yaml", kSmall);
  Proc p = run({"run", d.string(), "--duration", "100 ms", "--priority", "10", "--require-rt"});
  if (p.stderr_text.find("SCHED_FIFO priority 10 was refused") != std::string::npos) {
    EXPECT_EQ(p.code, 2) << p.stderr_text;
    EXPECT_NE(p.stderr_text.find("--require-rt: refusing to start"), std::string::npos);
  } else {
    EXPECT_EQ(p.code, 0) << p.stderr_text;  // this machine grants SCHED_FIFO
  }
  // Without --require-rt a refusal is a whole-sentence warning and the run goes on.
  Proc q = run({"run", d.string(), "--duration", "100 ms", "--priority", "10"});
  EXPECT_EQ(q.code, 0) << q.stderr_text;
}

TEST(Run, TheShippedStationChecksAndRuns) {
  const std::string st = std::string(PLCRT_SOURCE_DIR) + "/diagrams/stations/ph_ldr_star.station.yaml";
  Proc c = run({"check", st});
  EXPECT_EQ(c.code, 0) << c.stderr_text;
  EXPECT_NE(c.stdout_text.find("ok (station 'ph_ldr_star'"), std::string::npos) << c.stdout_text;
  const auto stats = tmpdir() / "station.stats.json";
  // The station's 20-period watchdog is for the real machine; a test host shared with other
  // tests can stall a scan that long, so the command line (which overrides the station) gives
  // it a second here. The watchdog itself is tested in WatchdogDrivesSafeOutputsWhenAScanHangs.
  Proc p = run({"run", st, "--duration", "300 ms", "--watchdog", "1000", "--stats-json", stats.string()});
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  const auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_FALSE(j["diagram"].get<std::string>().empty());
  bool robot = false;
  for (const auto& m : j["modules"]) robot = robot || m["name"] == "robot";
  EXPECT_TRUE(robot) << j.dump();
}

TEST(Run, ATraceThatCannotBeOpenedRunsWithoutItAndSaysSo) {
  // The ring is dropped before the scan thread starts pushing into it (under AddressSanitizer
  // this run would fault if it were freed under the scan).
  const auto d = write("notrace.yaml", kSmall);
  Proc p = run({"run", d.string(), "--duration", "200 ms", "--trace", "/proc/plcrt-no-such-dir/t.csv"});
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("running without the trace"), std::string::npos) << p.stderr_text;
}

// A diagram with a threaded task under `plcrt run`: its jobs on their own thread, the statistics
// list the task with the deadlines it missed, and as long as nothing was late or skipped the
// trace is the one `plcrt sim` writes, row for row.
TEST(Run, AThreadedTaskRunsOnItsOwnThreadAndTracesAsSimDoes) {
  const fs::path diagram = fs::path(PLCRT_SOURCE_DIR) / "diagrams/examples/threaded_planner.yaml";
  const auto dir = tmpdir();
  const auto stats = dir / "threaded.stats.json", rtrace = dir / "run.csv", strace = dir / "sim.csv";
  Proc p = run({"run", diagram.string(), "--duration", "400 ms", "--stats-json", stats.string(), "--trace", rtrace.string(),
                "--signals", "ref.y,plant.y"});
  ASSERT_EQ(p.code, 0) << p.stderr_text << p.stdout_text;
  EXPECT_NE(p.stdout_text.find("threaded task planner (20 ms, own thread): "), std::string::npos) << p.stdout_text;
  const auto j = nlohmann::json::parse(slurp(stats));
  ASSERT_EQ(j["tasks"].size(), 2u) << j.dump();
  EXPECT_EQ(j["tasks"][1]["name"], "planner");
  EXPECT_TRUE(j["tasks"][1]["threaded"].get<bool>());
  ASSERT_TRUE(j["tasks"][1].contains("late"));
  EXPECT_FALSE(j["tasks"][0]["threaded"].get<bool>());
  Proc s = run({"sim", diagram.string(), "--duration", "400 ms", "--trace", strace.string(), "--signals", "ref.y,plant.y"});
  ASSERT_EQ(s.code, 0) << s.stderr_text;
  std::istringstream rs(slurp(rtrace)), ss(slurp(strace));
  std::string rl, sl;
  int rows = 0;
  const bool undisturbed = j["skipped_deadlines"].get<std::uint64_t>() == 0 && j["tasks"][1]["late"].get<std::uint64_t>() == 0;
  while (std::getline(rs, rl) && std::getline(ss, sl)) {
    if (undisturbed) {
      ASSERT_EQ(rl, sl) << "row " << rows;
    }
    ++rows;
  }
  EXPECT_GE(rows, 300);
  if (!undisturbed) std::cout << "the run was disturbed (skipped deadlines or a late job): rows not compared\n";
}
