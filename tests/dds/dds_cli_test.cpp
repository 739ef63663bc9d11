// A station on a DDS domain and its clients, as processes on this machine: `plcrt run` started
// by the test, `plcrt monitor`, `set`, `force`, `unforce`, `ack`, `reload` and `record` against
// it, each apart from tests running beside it (dds_test_env.hpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dds_test_env.hpp"
#include "proc.hpp"

namespace fs = std::filesystem;
using namespace plcrt_service;
using namespace plcrt_dds_test;

namespace {

class Dds : public RuntimeTest {
 protected:
  // Starts `plcrt run` on the PID example with the given dds: section (domain and station added).
  void start_station(const std::string& dds_body, const std::string& duration = "60 s") {
    const std::string diagram = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/pid_fopdt.yaml";
    const fs::path st = write(station_ + ".station.yaml", "station: " + station_ + "\ndiagram: " + diagram +
                                                              "\ndds:\n  domain: " + domain_ + "\n" + dds_body);
    runtime_ = start({"run", st.string(), "--duration", duration});
    ASSERT_TRUE(runtime_.wait_for_output("running")) << slurp(runtime_.err);
  }
  Proc client(std::vector<std::string> args) {
    args.insert(args.end(), {"--domain", domain_, "--station", station_, "--timeout", "10 s"});
    return run(args, std::chrono::seconds(60));
  }
  Proc stop_station() {
    kill(runtime_.pid, SIGTERM);
    runtime_.wait(std::chrono::seconds(30));
    return runtime_;
  }
};

const char* kBody =
    "  telemetry: {signals: [setpoint.y, pid.u, plant.y], decimate: 5, batch: 4}\n"
    "  writable: [pid.kp, pid.ki]\n"
    "  forcible: [setpoint.y]\n";

}  // namespace

TEST_F(Dds, MonitorShowsTheStationsTelemetryAndAnUnknownStationIsAClearError) {
  start_station(kBody);
  Proc m = client({"monitor", "--once", "--json"});
  ASSERT_EQ(m.code, 0) << m.stderr_text;
  const auto j = last_json_line(m.stdout_text);
  ASSERT_TRUE(j.contains("values")) << m.stdout_text << m.stderr_text;
  EXPECT_EQ(j["station"], station_);
  EXPECT_EQ(j["generation"], 1);
  ASSERT_TRUE(j["values"].contains("plant.y")) << j.dump();
  EXPECT_TRUE(j["values"].contains("setpoint.y"));
  EXPECT_TRUE(j["values"].contains("pid.u"));
  EXPECT_GT(j["tick"].get<std::int64_t>(), 0);
  // (The fault state is its own topic: the first telemetry may come before it.)
  if (j.contains("fault")) {
    EXPECT_FALSE(j["fault"]["active"].get<bool>());
  }
  Proc t = client({"monitor", "--once", "--signals", "plant.y"});
  ASSERT_EQ(t.code, 0) << t.stderr_text;
  EXPECT_NE(t.stdout_text.find("plant.y = "), std::string::npos) << t.stdout_text;
  EXPECT_EQ(t.stdout_text.find("pid.u"), std::string::npos) << t.stdout_text;

  Proc bad = client({"monitor", "--once", "--signals", "plant.z"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.stderr_text.find("does not publish 'plant.z'; did you mean 'plant.y'?"), std::string::npos) << bad.stderr_text;
  Proc none = run({"monitor", "--once", "--domain", domain_, "--station", station_ + "_nope", "--timeout", "1 s"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.stderr_text.find("no plcrt station '" + station_ + "_nope' answered"), std::string::npos) << none.stderr_text;
  EXPECT_NE(none.stderr_text.find("running: '" + station_ + "'"), std::string::npos) << none.stderr_text;
  Proc r = stop_station();
  EXPECT_EQ(r.code, 0) << r.stderr_text;
}

TEST_F(Dds, SetIsAppliedAndAuditedAndWhatTheStationDoesNotAllowIsRefused) {
  start_station(kBody);
  Proc s = client({"set", "pid.kp=1.5"});
  ASSERT_EQ(s.code, 0) << s.stderr_text;
  EXPECT_NE(s.stdout_text.find("set pid.kp: 1.2 -> 1.5"), std::string::npos) << s.stdout_text;
  Proc ro = client({"set", "pid.kd=0.1"});
  EXPECT_EQ(ro.code, 1);
  EXPECT_NE(ro.stderr_text.find("'pid.kd' is read-only remotely"), std::string::npos) << ro.stderr_text;
  Proc range = client({"set", "pid.ki=2 m"});
  EXPECT_EQ(range.code, 1) << range.stdout_text;
  Proc usage = client({"set", "pid.kp"});
  EXPECT_EQ(usage.code, 2);
  EXPECT_NE(usage.stderr_text.find("expected NAME=VALUE"), std::string::npos) << usage.stderr_text;
  Proc r = stop_station();
  EXPECT_EQ(r.code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("set pid.kp 1.2 -> 1.5: accepted"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("set pid.kd = 0.1: refused: 'pid.kd' is read-only remotely"), std::string::npos) << r.stderr_text;
  // Who: user@host:pid of the client.
  EXPECT_NE(r.stderr_text.find("audit: "), std::string::npos);
  EXPECT_NE(r.stderr_text.find("@"), std::string::npos);
}

TEST_F(Dds, AForcedSignalIsWhatTheRecordShowsUntilUnforced) {
  start_station(kBody);
  Proc f = client({"force", "setpoint.y=0.25"});
  ASSERT_EQ(f.code, 0) << f.stderr_text;
  EXPECT_NE(f.stdout_text.find("force setpoint.y: not forced -> 0.25"), std::string::npos) << f.stdout_text;
  const fs::path csv = tmpdir() / (station_ + ".csv");
  Proc rec = client({"record", "--signals", "setpoint.y,plant.y", "-o", csv.string(), "--duration", "300 ms"});
  ASSERT_EQ(rec.code, 0) << rec.stderr_text;
  std::istringstream in(slurp(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,setpoint.y,plant.y");  // the header of plcrt sim --trace
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_NE(line.find(",0.25,"), std::string::npos) << line;
  }
  EXPECT_GT(rows, 5);
  Proc nf = client({"force", "pid.u=1"});
  EXPECT_EQ(nf.code, 1);
  EXPECT_NE(nf.stderr_text.find("may not be forced remotely"), std::string::npos) << nf.stderr_text;
  Proc u = client({"unforce", "setpoint.y"});
  ASSERT_EQ(u.code, 0) << u.stderr_text;
  EXPECT_NE(u.stdout_text.find("0.25 -> not forced"), std::string::npos) << u.stdout_text;
  Proc m = client({"monitor", "--once", "--json"});
  ASSERT_EQ(m.code, 0);
  // The batch the monitor got may predate the unforce by a few scans; the next ones do not.
  Proc m2 = client({"monitor", "--once", "--json", "--signals", "setpoint.y"});
  ASSERT_EQ(m2.code, 0);
  EXPECT_EQ(last_json_line(m2.stdout_text)["values"]["setpoint.y"].get<double>(), 1.0) << m2.stdout_text;
  EXPECT_EQ(stop_station().code, 0);
}

TEST_F(Dds, AReloadIsAnOnlineChangeAndAnAckIsAnswered) {
  start_station(kBody);
  Proc a = client({"ack"});
  ASSERT_EQ(a.code, 0) << a.stderr_text;
  EXPECT_NE(a.stdout_text.find("ack"), std::string::npos);
  Proc rl = client({"reload"});
  ASSERT_EQ(rl.code, 0) << rl.stderr_text;
  EXPECT_NE(rl.stdout_text.find("online change prepared"), std::string::npos) << rl.stdout_text;
  ASSERT_TRUE(runtime_.wait_for_output("online change committed")) << slurp(runtime_.err);
  // The directory of the new generation.
  Proc m = client({"monitor", "--once", "--json"});
  ASSERT_EQ(m.code, 0);
  Proc m2 = client({"monitor", "--once", "--json"});
  EXPECT_EQ(last_json_line(m2.stdout_text)["generation"], 2) << m2.stdout_text;
  Proc r = stop_station();
  EXPECT_EQ(r.code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("reload from "), std::string::npos) << r.stderr_text;
}

TEST_F(Dds, CommandsPastTheRateLimitAreRefused) {
  start_station(std::string(kBody) + "  rate_limit: 1\n");
  // One client process sends three commands at once: the first is within the budget.
  Proc s = client({"set", "pid.kp=1.3", "pid.kp=1.4", "pid.kp=1.5"});
  EXPECT_EQ(s.code, 1);
  EXPECT_NE(s.stdout_text.find("1.2 -> 1.3"), std::string::npos) << s.stdout_text;
  EXPECT_NE(s.stderr_text.find("rate limited"), std::string::npos) << s.stderr_text;
  EXPECT_EQ(stop_station().code, 0);
}

TEST_F(Dds, ABadDdsSectionIsRefusedAtItsLineBeforeAnythingRuns) {
  const std::string diagram = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/pid_fopdt.yaml";
  const std::string head = "station: " + station_ + "\ndiagram: " + diagram + "\ndds:\n  domain: " + domain_ + "\n";
  // Names the diagram lacks or cannot change, each at its line.
  const fs::path st = write(station_ + ".station.yaml", head + "  telemetry: {signals: [plant.q]}\n"
                                                               "  writable: [pid.kp, pid.u_min]\n  forcible: [nosuch.y]\n");
  Proc p = run({"run", st.string(), "--duration", "1 s"});
  EXPECT_EQ(p.code, 2);
  const std::string f = st.string();
  EXPECT_NE(p.stderr_text.find(f + ":5:"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find(f + ":6:"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("structural, not tunable"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find(f + ":7:"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("3 errors"), std::string::npos) << p.stderr_text;
  EXPECT_EQ(p.stderr_text.find("running"), std::string::npos) << "nothing ran";
  // Values outside their range.
  const fs::path st2 = write(station_ + "_2.station.yaml", head + "  rate_limit: fast\n  telemetry: {decimate: 0}\n");
  Proc q = run({"run", st2.string(), "--duration", "1 s"});
  EXPECT_EQ(q.code, 2);
  EXPECT_NE(q.stderr_text.find(st2.string() + ":5:"), std::string::npos) << q.stderr_text;
  EXPECT_NE(q.stderr_text.find("'dds.rate_limit'"), std::string::npos) << q.stderr_text;
  EXPECT_NE(q.stderr_text.find(st2.string() + ":6:"), std::string::npos) << q.stderr_text;
  const fs::path st3 = write(station_ + "_3.station.yaml", "station: x\ndiagram: " + diagram + "\ndds:\n  domain: 300\n  colour: red\n");
  Proc r = run({"run", st3.string(), "--duration", "1 s"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.stderr_text.find("outside 0..232"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("colour"), std::string::npos) << r.stderr_text;
}
