// `plcrt sim --change-at T:FILE`: the online change on the virtual clock, deterministic, with
// what was carried, re-initialised, added and removed, and the metrics of the combined run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "harness.hpp"

namespace fs = std::filesystem;
using plcrt::testing::cli;

namespace {

std::string src(const std::string& rel) { return std::string(PLCRT_SOURCE_DIR) + "/" + rel; }

fs::path scratch() {
  fs::path p = fs::temp_directory_path() / ("plcrt_online_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kBase = src("diagrams/examples/online_change/cylinder_pid.yaml");
const std::string kKp60 = src("diagrams/examples/online_change/cylinder_pid_kp60.yaml");

}  // namespace

TEST(SimChangeAt, PrintsTheDiffAndIsBitIdenticalOnRerun) {
  const auto t1 = scratch() / "a.csv", t2 = scratch() / "b.csv", m = scratch() / "m.json";
  auto r1 = cli({"sim", kBase, "--change-at", "1 s:" + kKp60, "--trace", t1.string(), "--metrics-json", m.string()});
  ASSERT_EQ(r1.code, 0) << r1.err;
  EXPECT_NE(r1.out.find("t = 1 s: online change to " + kKp60 + ": carried 5 (setpoint, time, pid, centre, cmd), re-initialised 0, added 0, removed 0"),
            std::string::npos)
      << r1.out;
  auto r2 = cli({"sim", kBase, "--change-at", "1 s:" + kKp60, "--trace", t2.string()});
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(slurp(t1), slurp(t2));
  const auto j = nlohmann::json::parse(slurp(m));
  EXPECT_TRUE(j.contains("final_error"));
  // The change made a difference from 1 s on, and none before.
  const auto t3 = scratch() / "c.csv";
  ASSERT_EQ(cli({"sim", kBase, "--trace", t3.string()}).code, 0);
  const std::string a = slurp(t1), c = slurp(t3);
  EXPECT_NE(a, c);
  const auto at_1s = a.find("\n1,");
  ASSERT_NE(at_1s, std::string::npos);
  EXPECT_EQ(a.substr(0, at_1s), c.substr(0, at_1s));
}

TEST(SimChangeAt, ReportsReinitialisedAddedAndRemovedBlocksAndNanForLostColumns) {
  std::string text = slurp(kBase);
  text.replace(text.find("    kd: 0.8\n"), 12, "");  // same elements: still carried
  text.replace(text.find("  centre: {type: math.constant, value: 5}"), 41,
               "  centre: {type: discrete.filter1, tau: 1 ms, initial: 5, in: five.y}\n  five: {type: math.constant, value: 5}");
  // Both files in one folder: a module's parameters include the folder its relative paths
  // resolve against, so a diagram from another folder could not keep the running module.
  const auto base = scratch() / "base.yaml";
  std::ofstream(base) << slurp(kBase);
  const auto f = scratch() / "changed.yaml";
  std::ofstream(f) << text;
  const auto t = scratch() / "changed.csv";
  auto r = cli({"sim", base.string(), "--change-at", "500 ms:" + f.string(), "--trace", t.string(), "--signals", "centre.y,pid.u"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("re-initialised 1 (centre)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("added 1 (five)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("re-initialised centre: was a math.constant, is a discrete.filter1"), std::string::npos) << r.out;
  // Removing a block whose signal the trace records: that column reads nan from the change on.
  std::string removed = slurp(kBase);
  removed.replace(removed.find("  time: {type: signal.ramp, slope: 1}\n"), 38, "  time: {type: signal.ramp, slope: 1}\n  clock: {type: signal.ramp, slope: 1}\n");
  const auto f2 = scratch() / "extra.yaml";
  std::ofstream(f2) << removed;
  const auto t2 = scratch() / "extra.csv";
  auto r2 = cli({"sim", f2.string(), "--change-at", "100 ms:" + base.string(), "--trace", t2.string(), "--signals", "clock.y,pid.u", "--duration",
                 "200 ms"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_NE(r2.out.find("removed 1 (clock)"), std::string::npos) << r2.out;
  const std::string csv = slurp(t2);
  EXPECT_NE(csv.find("\n0.099,0.099,"), std::string::npos) << csv.substr(0, 400);
  EXPECT_NE(csv.find("\n0.1,nan,"), std::string::npos) << csv.substr(0, 400);
}

TEST(SimChangeAt, BadChangesAreRefusedWithTheReason) {
  auto no_colon = cli({"sim", kBase, "--change-at", "1s"});
  EXPECT_EQ(no_colon.code, 2);
  EXPECT_NE(no_colon.err.find("expected TIME:FILE"), std::string::npos) << no_colon.err;
  auto late = cli({"sim", kBase, "--change-at", "9 s:" + kKp60});
  EXPECT_EQ(late.code, 2);
  EXPECT_NE(late.err.find("at or after the end of the run"), std::string::npos) << late.err;
  auto missing = cli({"sim", kBase, "--change-at", "1 s:" + (scratch() / "nope.yaml").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope.yaml"), std::string::npos) << missing.err;
  std::string text = slurp(kBase);
  text.replace(text.find("temperature: 20 degC"), 20, "temperature: 30 degC");
  const auto base = scratch() / "base2.yaml";
  std::ofstream(base) << slurp(kBase);
  const auto f = scratch() / "hot.yaml";
  std::ofstream(f) << text;
  auto module = cli({"sim", base.string(), "--change-at", "1 s:" + f.string()});
  EXPECT_EQ(module.code, 2);
  EXPECT_NE(module.err.find("I/O module 'cyl' changes its parameters"), std::string::npos) << module.err;
  EXPECT_NE(module.err.find("hot.yaml:"), std::string::npos) << module.err;
}

TEST(Inspect, ShowsEachBlocksStateElementsAndWhetherTheyAreRetained) {
  auto r = cli({"inspect", kBase});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("    state integral[1] z[1] y_prev[1] kp_prev[1] kd_prev[1] started[1]  (retained)"), std::string::npos) << r.out;
  auto j = cli({"inspect", kBase, "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  bool seen = false;
  for (const auto& b : doc["blocks"])
    if (b["name"] == "pid") {
      seen = true;
      EXPECT_EQ(b["state"]["elements"][0]["name"], "integral");
      EXPECT_EQ(b["state"]["retained"], true);
    }
  EXPECT_TRUE(seen);
}
