// The PH-LDR star of seed 000 as four runtimes (diagrams/seeds/ph_ldr_star_dds_*.yaml: a
// coordinator with the trajectory, the inverse kinematics and the emulated robot, and one
// runtime per axis), the signals carried by dds.publish / dds.subscribe between processes the
// test starts itself, on a loopback domain of its own.
// - Lockstep (four `plcrt sim`, the subscribers waiting for their partner's scan): the metrics
//   are those of the seed diagram run in one process with one scan of delay on the valve
//   commands (the axes' commands reach the robot a scan later), bit for bit.
// - Real time (four `plcrt run`): the loop closes over DDS and follows the approach.
// - A frozen axis runtime: the coordinator's deadline sees it and faults, outputs safe.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "dds_test_env.hpp"
#include "proc.hpp"

namespace fs = std::filesystem;
using plcrt_service::Proc;

namespace {

std::string src(const std::string& rel) { return std::string(PLCRT_SOURCE_DIR) + "/" + rel; }

std::map<std::string, double> metrics_of(const fs::path& json) {
  std::map<std::string, double> m;
  const std::string text = plcrt_service::slurp(json);
  const std::regex kv("\"(e[0-9a-z_]+)\"\\s*:\\s*([-0-9.eE+]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kv); it != std::sregex_iterator(); ++it) m[(*it)[1]] = std::stod((*it)[2]);
  return m;
}

// --set NAME.domain=D for each module, and NAME.EXTRA for the subscribers.
std::vector<std::string> on_domain(std::vector<std::string> args, const std::vector<std::string>& modules,
                                   const std::vector<std::string>& subscriber_sets = {}) {
  const std::string d = plcrt_dds_test::test_domain();
  for (const auto& m : modules) {
    args.push_back("--set");
    args.push_back(m + ".domain=" + d);
  }
  for (const auto& s : subscriber_sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return args;
}

const std::vector<std::string> kCoordModules = {"to_axes", "v1", "v2", "v3"};
const std::vector<std::string> kAxisModules = {"coord", "to_coord"};

std::vector<std::string> coordinator(const std::string& cmd, std::vector<std::string> extra, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {cmd, src("diagrams/seeds/ph_ldr_star_dds_coordinator.yaml")};
  a.insert(a.end(), extra.begin(), extra.end());
  return on_domain(a, kCoordModules, sets);
}

std::vector<std::string> axis(int i, const std::string& cmd, std::vector<std::string> extra, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {cmd, src("diagrams/seeds/ph_ldr_star_dds_axis" + std::to_string(i) + ".yaml")};
  a.insert(a.end(), extra.begin(), extra.end());
  return on_domain(a, kAxisModules, sets);
}

// Replaces `from` (which must occur) by `to` everywhere in `s`.
void replace(std::string& s, const std::string& from, const std::string& to) {
  ASSERT_NE(s.find(from), std::string::npos) << "the seed diagram no longer has: " << from;
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

class Distributed : public ::testing::Test {
 protected:
  void SetUp() override { plcrt_dds_test::use_loopback(); }
};

}  // namespace

TEST_F(Distributed, FourLockstepRuntimesAreTheSingleProcessLoopWithOneScanOfDelayBitForBit) {
  const fs::path dir = plcrt_service::tmpdir();
  // The single-process reference: the seed diagram, its valve commands one scan late (the
  // subscribers' initial 5 V before the axes' first scan, as the unit delay's initial value).
  std::string y = plcrt_service::slurp(src("diagrams/seeds/ph_ldr_star.yaml"));
  replace(y, "  cmd: {type: signal.mux, sizes: [1, 1, 1], in: [ax1.v, ax2.v, ax3.v]}",
          "  cmd: {type: signal.mux, sizes: [1, 1, 1], in: [ax1.v, ax2.v, ax3.v]}\n"
          "  cmd_late: {type: discrete.unit_delay, width: 3, initial: [5, 5, 5], in: cmd.y}");
  replace(y, "in: {valve_cmd: cmd.y}", "in: {valve_cmd: cmd_late.y}");
  replace(y, "{include: data/", "{include: " + src("diagrams/seeds/data/"));
  const fs::path late = dir / "ph_ldr_star_one_scan_late.yaml";
  std::ofstream(late) << y;
  ::setenv("PLCRT_INCLUDE_PATH", src("diagrams").c_str(), 1);
  Proc ref = plcrt_service::run({"sim", late.string(), "-q", "--metrics-json", (dir / "late.json").string()}, std::chrono::seconds(120));
  Proc one = plcrt_service::run({"sim", src("diagrams/seeds/ph_ldr_star.yaml"), "-q", "--metrics-json", (dir / "one.json").string()},
                                std::chrono::seconds(120));
  ::unsetenv("PLCRT_INCLUDE_PATH");
  ASSERT_EQ(ref.code, 0) << ref.stderr_text;
  ASSERT_EQ(one.code, 0) << one.stderr_text;

  std::vector<Proc> axes;
  for (int i = 1; i <= 3; ++i) axes.push_back(plcrt_service::start(axis(i, "sim", {"-q"}, {"coord.wait=60s"})));
  Proc coord = plcrt_service::run(
      coordinator("sim", {"--metrics-json", (dir / "dds.json").string()}, {"v1.wait=60s", "v2.wait=60s", "v3.wait=60s"}),
      std::chrono::seconds(300));
  for (auto& a : axes) a.wait(std::chrono::seconds(120));
  ASSERT_EQ(coord.code, 0) << coord.stdout_text << coord.stderr_text;
  for (auto& a : axes) EXPECT_EQ(a.code, 0) << a.stdout_text << a.stderr_text;
  // Every scan's sample came: 13000 scans, the first of the coordinator's subscribers takes the
  // initial value.
  for (const char* v : {"v1", "v2", "v3"})
    EXPECT_NE(coord.stdout_text.find(std::string(v) + ": topic ph_ldr_star_" + v + ": 12999 samples received"), std::string::npos)
        << coord.stdout_text;

  const auto expected = metrics_of(dir / "late.json");
  const auto got = metrics_of(dir / "dds.json");
  const auto in_one = metrics_of(dir / "one.json");
  ASSERT_EQ(expected.size(), 5u);
  ASSERT_EQ(got.size(), 5u);
  for (const auto& [name, v] : expected) {
    EXPECT_EQ(got.at(name), v) << name << ": four runtimes in lockstep against one process with one scan of delay";
    // The delay is real: without it the numbers differ.
    EXPECT_NE(in_one.at(name), v) << name;
  }
}

TEST_F(Distributed, FourRealTimeRuntimesCloseTheLoopOverDds) {
  const fs::path dir = plcrt_service::tmpdir();
  // Deadlines generous for a loaded test machine (the shipped 10 ms are for a real-time one):
  // this checks the loop, the next test checks the deadline.
  const std::vector<std::string> slack_coord = {"v1.deadline=500ms", "v2.deadline=500ms", "v3.deadline=500ms", "to_axes.deadline=100ms"};
  // The axes offer 50 ms (DDS matches a reader only to a writer that offers at most the
  // deadline it requests).
  const std::vector<std::string> slack_axis = {"coord.deadline=500ms", "to_coord.deadline=50ms"};
  std::vector<Proc> axes;
  for (int i = 1; i <= 3; ++i) axes.push_back(plcrt_service::start(axis(i, "run", {"--duration", "60 s"}, slack_axis)));
  const fs::path trace = dir / "coord.csv";
  Proc coord = plcrt_service::run(coordinator("run", {"--duration", "4 s", "--trace", trace.string(), "--signals", "e3d.y"}, slack_coord),
                                  std::chrono::seconds(60));
  for (auto& a : axes) kill(a.pid, SIGTERM);
  for (auto& a : axes) a.wait(std::chrono::seconds(30));
  EXPECT_EQ(coord.code, 0) << coord.stdout_text << coord.stderr_text;
  EXPECT_EQ(coord.stdout_text.find("fault:"), std::string::npos) << coord.stdout_text;
  for (auto& a : axes) EXPECT_NE(a.stdout_text.find("samples received"), std::string::npos) << a.stdout_text << a.stderr_text;
  // The approach (home to P1, 11 cm in 3 s) followed over DDS: with the loop open the platform
  // would stay at home, 11 cm from the end of the approach (a mean error over 1..4 s of about
  // 7 cm). On a quiet machine the error stays near the in-process loop's 12 mm (docs/dds.md);
  // with both cores loaded by other work the scans wake late, and the paper's controller, tuned
  // close to its stability edge, was seen oscillating up to 67 mm. So the bounds are what tell
  // a closed loop from an open one: a mean below 30 mm and a maximum below 100 mm.
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "t,e3d.y");
  double worst = 0, sum = 0;
  int rows = 0, in_window = 0;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    const double t = std::stod(line.substr(0, comma)), e = std::stod(line.substr(comma + 1));
    ++rows;
    if (t >= 1.0) {
      worst = std::max(worst, e);
      sum += e;
      ++in_window;
    }
  }
  EXPECT_GT(rows, 3000);
  ASSERT_GT(in_window, 0);
  const double mean = sum / in_window;
  std::cout << "e_3D over 1..4 s: mean " << mean << " m, max " << worst << " m\n";
  EXPECT_LT(mean, 0.03) << "mean e_3D over 1..4 s";
  EXPECT_LT(worst, 0.10) << "max e_3D over 1..4 s";
}

TEST_F(Distributed, AFrozenAxisRuntimeFaultsTheCoordinatorByItsDeadline) {
  // The axes offer 50 ms (DDS matches a reader only to a writer that offers at most the
  // deadline it requests).
  const std::vector<std::string> slack_axis = {"coord.deadline=500ms", "to_coord.deadline=50ms"};
  std::vector<Proc> axes;
  for (int i = 1; i <= 3; ++i) axes.push_back(plcrt_service::start(axis(i, "run", {"--duration", "60 s"}, slack_axis)));
  // v2 watches axis 2 with a 50 ms deadline; the others are generous. Until the deadline the
  // coordinator keeps axis 2's last command, and the rig's 700 l/min valve held off centre
  // moves a carriage out of the workspace within about 150 ms (an FK fault would come first
  // with 200 ms); the deadline is what is under test, so it must be the shorter.
  Proc coord = plcrt_service::start(
      coordinator("run", {"--duration", "30 s"}, {"v1.deadline=5s", "v2.deadline=50ms", "v3.deadline=5s", "to_axes.deadline=100ms"}));
  ASSERT_TRUE(coord.wait_for_output("running"));
  // Let the axes' samples flow, then freeze axis 2 as a hung runtime would be. Early in the
  // approach, while the carriages are still slow: the paper's controller, tuned on the
  // in-process loop, has little margin left for the distributed loop's extra delay and a loaded
  // machine's jitter, and from about 1.5 s on it can leave the workspace by itself.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(axes[1].pid, SIGSTOP);
  const bool faulted = coord.wait_for_output("I/O module 'v2' faulted the diagram", std::chrono::seconds(20));
  kill(axes[1].pid, SIGCONT);
  kill(coord.pid, SIGTERM);
  coord.wait(std::chrono::seconds(30));
  for (auto& a : axes) kill(a.pid, SIGTERM);
  for (auto& a : axes) a.wait(std::chrono::seconds(30));
  ASSERT_TRUE(faulted) << coord.stdout_text << coord.stderr_text;
  EXPECT_NE(coord.stderr_text.find("no sample on plcrt_signal_ph_ldr_star_v2 within its deadline (0.05 s)"), std::string::npos)
      << coord.stderr_text;
  EXPECT_NE(coord.stderr_text.find("outputs driven to their safe values"), std::string::npos) << coord.stderr_text;
  // The axes see the coordinator's safe values and fault in turn: the controller is one.
  EXPECT_NE(axes[0].stderr_text.find("sends its safe values"), std::string::npos) << axes[0].stderr_text;
}
