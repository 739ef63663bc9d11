// `plcrt set --repeat N`, the command round trip tools/bench_dds.sh measures, against a `plcrt
// run` started by the test: the summary's fields are there and in order. No timing is checked
// (a shared machine's latency is not a property of the code). Apart from tests running beside
// it as dds_cli_test.cpp is (dds_test_env.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dds_test_env.hpp"
#include "proc.hpp"

namespace fs = std::filesystem;
using namespace plcrt_service;
using namespace plcrt_dds_test;

namespace {

class DdsBench : public RuntimeTest {
 protected:
};

}  // namespace

TEST_F(DdsBench, RepeatedSetPrintsAnOrderedSummaryAndEveryCommandIsAudited) {
  // A rate limit above the default 20 a second: the warm-up and 20 commands come at once.
  const std::string diagram = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/pid_fopdt.yaml";
  const fs::path st = write(station_ + ".station.yaml", "station: " + station_ + "\ndiagram: " + diagram + "\ndds:\n  domain: " +
                                                            domain_ + "\n  writable: [pid.kp]\n  rate_limit: 1000\n");
  runtime_ = start({"run", st.string(), "--duration", "60 s"});
  ASSERT_TRUE(runtime_.wait_for_output("running")) << slurp(runtime_.err);
  const std::vector<std::string> target = {"--domain", domain_, "--station", station_, "--timeout", "10 s"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), target.begin(), target.end());
    return a;
  };

  Proc j = run(with({"set", "--repeat", "20", "--json", "pid.kp=1.5"}));
  ASSERT_EQ(j.code, 0) << j.stdout_text << j.stderr_text;
  // One line, and it is the JSON object (nothing else on stdout for a script to skip).
  ASSERT_EQ(std::count(j.stdout_text.begin(), j.stdout_text.end(), '\n'), 1) << j.stdout_text;
  const auto s = nlohmann::json::parse(j.stdout_text, nullptr, false);
  ASSERT_TRUE(s.is_object()) << j.stdout_text;
  EXPECT_EQ(s["station"], station_);
  EXPECT_EQ(s["command"], "set");
  EXPECT_EQ(s["target"], "pid.kp");
  EXPECT_EQ(s["value"], "1.5");
  EXPECT_EQ(s["warmup"], 1);
  EXPECT_EQ(s["n"], 20);
  EXPECT_EQ(s["accepted"], 20);
  EXPECT_EQ(s["refused"], 0);
  for (const char* k : {"min_us", "p50_us", "p90_us", "p99_us", "max_us", "mean_us"})
    ASSERT_TRUE(s.contains(k) && s[k].is_number()) << k << ": " << s.dump();
  const double mn = s["min_us"], p50 = s["p50_us"], p90 = s["p90_us"], p99 = s["p99_us"], mx = s["max_us"], mean = s["mean_us"];
  EXPECT_GT(mn, 0) << s.dump();
  EXPECT_LE(mn, p50) << s.dump();
  EXPECT_LE(p50, p90) << s.dump();
  EXPECT_LE(p90, p99) << s.dump();
  EXPECT_LE(p99, mx) << s.dump();
  EXPECT_LE(mn, mean) << s.dump();
  EXPECT_LE(mean, mx) << s.dump();

  // The text form says what was counted.
  Proc t = run(with({"set", "--repeat", "3", "pid.kp=1.4"}));
  ASSERT_EQ(t.code, 0) << t.stderr_text;
  EXPECT_NE(t.stdout_text.find("3 times one after another"), std::string::npos) << t.stdout_text;
  EXPECT_NE(t.stdout_text.find("1 warm-up command, not counted"), std::string::npos) << t.stdout_text;
  EXPECT_NE(t.stdout_text.find("3 accepted, 0 refused"), std::string::npos) << t.stdout_text;
  EXPECT_NE(t.stdout_text.find("round trip [us]: n 3, min "), std::string::npos) << t.stdout_text;

  // A refused warm-up measures nothing: exit 1 with the station's reason.
  Proc ro = run(with({"set", "--repeat", "5", "pid.ki=2"}));
  EXPECT_EQ(ro.code, 1) << ro.stdout_text;
  EXPECT_NE(ro.stderr_text.find("is read-only remotely"), std::string::npos) << ro.stderr_text;
  EXPECT_NE(ro.stderr_text.find("nothing measured"), std::string::npos) << ro.stderr_text;
  EXPECT_TRUE(ro.stdout_text.empty()) << ro.stdout_text;

  kill(runtime_.pid, SIGTERM);
  runtime_.wait(std::chrono::seconds(30));
  EXPECT_EQ(runtime_.code, 0) << runtime_.stderr_text;
  // Every command reached the runtime: the warm-up and 20, then the warm-up and 3.
  std::istringstream in(runtime_.stderr_text);
  std::string line;
  int to_15 = 0, to_14 = 0;
  while (std::getline(in, line)) {
    if (line.find("set pid.kp") == std::string::npos || line.find(": accepted") == std::string::npos) continue;
    if (line.find("-> 1.5:") != std::string::npos) ++to_15;
    if (line.find("-> 1.4:") != std::string::npos) ++to_14;
  }
  EXPECT_EQ(to_15, 21) << runtime_.stderr_text;
  EXPECT_EQ(to_14, 4) << runtime_.stderr_text;
}

TEST_F(DdsBench, ABadRepeatCountIsRefusedBeforeAnythingIsSent) {
  // No station runs: each is refused by the command line itself, at once.
  for (const std::string bad : {"0", "abc", "-3", "1.5", "2000000"}) {
    Proc p = run({"set", "--repeat", bad, "pid.kp=1.5", "--domain", domain_, "--timeout", "1 s"});
    EXPECT_EQ(p.code, 2) << bad;
    EXPECT_NE(p.stderr_text.find("--repeat: expected a whole number of commands from 1 to 1000000; found '" + bad + "'"),
              std::string::npos)
        << bad << ": " << p.stderr_text;
    EXPECT_TRUE(p.stdout_text.empty()) << p.stdout_text;
  }
  Proc two = run({"set", "--repeat", "5", "pid.kp=1.5", "pid.ki=1", "--domain", domain_, "--timeout", "1 s"});
  EXPECT_EQ(two.code, 2);
  EXPECT_NE(two.stderr_text.find("--repeat sends one assignment; found 2"), std::string::npos) << two.stderr_text;
  Proc json = run({"set", "--json", "pid.kp=1.5", "--domain", domain_, "--timeout", "1 s"});
  EXPECT_EQ(json.code, 2);
  EXPECT_NE(json.stderr_text.find("--json requires --repeat"), std::string::npos) << json.stderr_text;
}
