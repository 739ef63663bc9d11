// Retained state and online change in `plcrt run`, as processes: SIGKILL at random moments of a
// fast save loop, a full disk, corrupt files, a clean restart, a station's retain file, and
// SIGHUP reloading a changed, a broken and a faulting diagram on the real-time clock.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "plcrt/runtime/retain.hpp"
#include "proc.hpp"

using namespace plcrt_service;

namespace {

// Two integrators of 1 and 2: in any whole snapshot b == 2 a bit for bit (doubling is exact in
// binary floating point), so a torn one (a and b from different scans) cannot pass for whole.
const char* kCounter = R"(
period: 1 ms
retain: [a, b]
blocks:
  one: {type: math.constant, value: 1}
  a: {type: discrete.integrator, gain: 1, method: forward_euler, in: one.y}
  b: {type: discrete.integrator, gain: 2, method: forward_euler, in: one.y}
)";

struct Counter {
  bool ok = false;
  std::uint64_t generation = 0;
  std::int64_t tick = 0;
  double a = 0, b = 0;
};

Counter read_counter(const fs::path& f) {
  Counter c;
  const plcrt::RetainLoad l = plcrt::load_retain(f.string());
  if (!l.image) return c;
  c.ok = true;
  c.generation = l.image->generation;
  c.tick = l.image->tick;
  for (const auto& e : l.image->entries) {
    if (e.path == "a" && e.element == "y") c.a = e.x.at(0);
    if (e.path == "b" && e.element == "y") c.b = e.x.at(0);
  }
  return c;
}

std::string read_text(const std::string& rel) { return slurp(fs::path(PLCRT_SOURCE_DIR) / rel); }

// Whether `a` continues from `from`: some n <= ticks steps of 0.001 summed as the integrator sums
// them (forward Euler, k dt u = 0.001) give `a` bit for bit. n is not the tick itself: a late
// wake-up skips deadlines, and the tick counts deadlines, not scans.
bool continues(double from, double a, std::int64_t ticks) {
  double x = from;
  for (std::int64_t n = 0; n <= ticks; ++n) {
    if (x == a) return true;
    x = x + 0.001;
  }
  return false;
}

}  // namespace

TEST(Retain, EveryRestartAfterSigkillRestoresOneWholeSavedSnapshot) {
  const auto d = write("counter.yaml", kCounter);
  const auto f = tmpdir() / "counter.retain";
  fs::remove(f);
  fs::remove(f.string() + ".prev");
  std::mt19937 rng(20261216);
  std::uniform_int_distribution<int> wait_ms(0, 40);
  Counter prev;
  int saved_runs = 0;
  double worst_loss_ms = 0;
  for (int i = 0; i < 200; ++i) {
    Proc p = start({"run", d.string(), "--retain", f.string(), "--retain-period", "5 ms", "--no-profile"});
    ASSERT_TRUE(p.wait_for_output("running")) << slurp(p.err);
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms(rng)));
    kill(p.pid, SIGKILL);
    const double ran_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    p.wait();
    ASSERT_EQ(p.code, 128 + SIGKILL);
    if (prev.ok) {
      // It restored the newest generation the files held.
      EXPECT_NE(p.stderr_text.find("retain: restored generation " + std::to_string(prev.generation)), std::string::npos)
          << i << ": " << p.stderr_text;
    }
    const Counter c = read_counter(f);
    if (prev.ok) {
      ASSERT_TRUE(c.ok) << "run " << i << ": a kill left no valid generation";
    }
    if (!c.ok) continue;
    EXPECT_EQ(c.b, 2 * c.a) << "run " << i << ": a torn snapshot";
    if (prev.ok && c.generation != prev.generation) {
      // Saved by this run, which started from `prev`: a = prev.a + tick scans of 1 ms, summed
      // as the integrator sums them (forward Euler, k dt u = 0.001).
      EXPECT_GT(c.generation, prev.generation);
      EXPECT_TRUE(continues(prev.a, c.a, c.tick)) << "run " << i << ": generation " << c.generation << " (a = " << c.a << " after tick "
                                                  << c.tick << ") did not continue from generation " << prev.generation << " (a = "
                                                  << prev.a << ")";
      ++saved_runs;
      worst_loss_ms = std::max(worst_loss_ms, ran_ms - static_cast<double>(c.tick));
    }
    prev = c;
  }
  EXPECT_GT(saved_runs, 50);
  RecordProperty("runs_that_saved", saved_runs);
  std::printf("200 SIGKILLs: %d runs saved; the largest gap between the kill and the last save: %.1f ms (period 5 ms; "
              "includes process start-up)\n",
              saved_runs, worst_loss_ms);
}

TEST(Retain, ACleanStopSavesAndARestartRestoresTheSameValues) {
  const auto d = write("counter2.yaml", kCounter);
  const auto f = tmpdir() / "clean.retain";
  const auto stats = tmpdir() / "clean.stats.json";
  fs::remove(f);
  fs::remove(f.string() + ".prev");
  Proc p = run({"run", d.string(), "--retain", f.string(), "--duration", "300 ms", "--stats-json", stats.string()});
  ASSERT_EQ(p.code, 0) << p.stderr_text;
  auto j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["retain"]["restored"], false);
  EXPECT_GE(j["retain"]["saves"].get<int>(), 1);  // at the stop (the period is 1 s)
  EXPECT_EQ(j["retain"]["save_errors"], 0);
  const Counter c = read_counter(f);
  ASSERT_TRUE(c.ok);
  EXPECT_EQ(c.generation, j["retain"]["generation"].get<std::uint64_t>());
  EXPECT_EQ(c.a, c.b / 2);
  Proc q = run({"run", d.string(), "--retain", f.string(), "--duration", "100 ms", "--stats-json", stats.string()});
  ASSERT_EQ(q.code, 0) << q.stderr_text;
  j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["retain"]["restored"], true);
  EXPECT_EQ(j["retain"]["generation"].get<std::uint64_t>(), c.generation + 1);
  EXPECT_TRUE(j["retain"]["dropped"].empty());
  EXPECT_TRUE(j["retain"]["cold_started"].empty());
  const Counter c2 = read_counter(f);
  EXPECT_GT(c2.a, c.a);
  EXPECT_TRUE(continues(c.a, c2.a, c2.tick)) << c.a << " -> " << c2.a;
}

TEST(Retain, CorruptGenerationsFallBackOrColdStartLoudly) {
  const auto d = write("counter3.yaml", kCounter);
  const auto f = tmpdir() / "corrupt.retain";
  fs::remove(f);
  fs::remove(f.string() + ".prev");
  ASSERT_EQ(run({"run", d.string(), "--retain", f.string(), "--duration", "100 ms"}).code, 0);
  ASSERT_EQ(run({"run", d.string(), "--retain", f.string(), "--duration", "100 ms"}).code, 0);
  const Counter good = read_counter(f);
  std::string bytes = slurp(f);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  std::ofstream(f, std::ios::binary | std::ios::trunc) << bytes;
  const auto stats = tmpdir() / "corrupt.stats.json";
  Proc p = run({"run", d.string(), "--retain", f.string(), "--duration", "100 ms", "--stats-json", stats.string()});
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("CRC mismatch"), std::string::npos) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("using the other generation"), std::string::npos) << p.stderr_text;
  auto j = nlohmann::json::parse(slurp(stats));
  // Generation good - 1 restored from FILE.prev; the stop saved the next one, numbered good again.
  EXPECT_EQ(j["retain"]["generation"].get<std::uint64_t>(), good.generation);
  // Both bad: a cold start, said loudly, and the run goes on.
  std::ofstream(f, std::ios::binary | std::ios::trunc) << "garbage";
  std::ofstream(f.string() + ".prev", std::ios::binary | std::ios::trunc) << "more garbage";
  Proc q = run({"run", d.string(), "--retain", f.string(), "--duration", "100 ms", "--stats-json", stats.string()});
  EXPECT_EQ(q.code, 0) << q.stderr_text;
  EXPECT_NE(q.stderr_text.find("COLD START"), std::string::npos) << q.stderr_text;
  j = nlohmann::json::parse(slurp(stats));
  EXPECT_EQ(j["retain"]["restored"], false);
  EXPECT_TRUE(read_counter(f).ok);  // the stop saved a good generation over the garbage
}

TEST(Retain, AFullDiskIsReportedTheRunGoesOnAndTheLastGoodFileStays) {
  const auto d = write("counter4.yaml", kCounter);
  const fs::path out = tmpdir() / "fulldisk";
  fs::create_directories(out / "mnt");
  const std::string script = "mount -t tmpfs -o size=64k plcrt_full '" + (out / "mnt").string() + "' || exit 77\n" +
                             "'" + PLCRT_EXE + "' run '" + d.string() + "' --retain '" + (out / "mnt/r.retain").string() +
                             "' --retain-period 10ms --duration 1.5s --stats-json '" + (out / "s.json").string() + "' 2> '" +
                             (out / "err.txt").string() + "' &\n"
                             "pid=$!\n"
                             "sleep 0.5\n"
                             // A save holds two files (the new one and the one it replaces) for
                             // an instant; a fill that ends then leaves the page the rename frees,
                             // and the saves go on in it. Filling again after each save period
                             // takes that page too.
                             "for i in 1 2 3 4 5; do dd if=/dev/zero of='" + (out / "mnt/fill").string() +
                             "'$i bs=1k 2>/dev/null; sleep 0.02; done\n"
                             "wait $pid; echo $? > '" + (out / "rc").string() + "'\n"
                             "cp '" + (out / "mnt/r.retain").string() + "' '" + (out / "r.retain").string() + "'\n";
  std::ofstream(out / "full.sh") << script;
  const int rc = std::system(("unshare --mount --propagation private sh '" + (out / "full.sh").string() + "' 2> '" +
                              (out / "unshare.txt").string() + "'")
                                 .c_str());
  if (WIFEXITED(rc) && (WEXITSTATUS(rc) == 77 || (WEXITSTATUS(rc) != 0 && !fs::exists(out / "rc"))))
    GTEST_SKIP() << "needs a private mount namespace with a size-limited tmpfs (unshare --mount, CAP_SYS_ADMIN): "
                 << slurp(out / "unshare.txt");
  ASSERT_TRUE(fs::exists(out / "rc")) << slurp(out / "unshare.txt");
  EXPECT_EQ(slurp(out / "rc"), "0\n") << slurp(out / "err.txt");
  const std::string err = slurp(out / "err.txt");
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  // Reported once, not at the retain rate.
  EXPECT_EQ(err.find("No space left on device"), err.rfind("No space left on device")) << err;
  const auto j = nlohmann::json::parse(slurp(out / "s.json"));
  EXPECT_GT(j["retain"]["saves"].get<int>(), 5);
  EXPECT_GT(j["retain"]["save_errors"].get<int>(), 5);
  // The file left behind is whole, and it is the last save that succeeded.
  const Counter c = read_counter(out / "r.retain");
  ASSERT_TRUE(c.ok);
  EXPECT_EQ(c.generation, j["retain"]["generation"].get<std::uint64_t>());
  EXPECT_EQ(c.b, 2 * c.a);
}

TEST(Retain, AStationNamesTheRetainFile) {
  fs::create_directories(tmpdir() / "station");
  write("station/counter.yaml", kCounter);
  const auto st = write("station/counter.station.yaml", "diagram: counter.yaml\nretain: {file: state/counter.retain, period: 50 ms}\n");
  Proc p = run({"run", st.string(), "--duration", "200 ms"});
  ASSERT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_TRUE(read_counter(tmpdir() / "station/state/counter.retain").ok);
  const auto bad = write("station/bad.station.yaml", "diagram: counter.yaml\nretain: {file: x.retain, period: 0 s}\n");
  Proc q = run({"run", bad.string()});
  EXPECT_EQ(q.code, 2);
  EXPECT_NE(q.stderr_text.find("bad.station.yaml:2:"), std::string::npos) << q.stderr_text;
  EXPECT_NE(q.stderr_text.find("'retain.period'"), std::string::npos) << q.stderr_text;
}

TEST(RetainShow, PrintsAFileAndRefusesACorruptOne) {
  const auto d = write("counter5.yaml", kCounter);
  const auto f = tmpdir() / "show.retain";
  fs::remove(f);
  ASSERT_EQ(run({"run", d.string(), "--retain", f.string(), "--duration", "50 ms"}).code, 0);
  Proc p = run({"retain", "show", f.string()});
  EXPECT_EQ(p.code, 0) << p.stderr_text;
  EXPECT_NE(p.stdout_text.find("a (discrete.integrator)"), std::string::npos) << p.stdout_text;
  Proc q = run({"retain", "show", f.string(), "--json"});
  ASSERT_EQ(q.code, 0) << q.stderr_text;
  const auto j = nlohmann::json::parse(q.stdout_text);
  EXPECT_EQ(j["entries"].size(), 8u);  // y, u_prev, reset_prev, first of each integrator
  std::ofstream(f, std::ios::binary | std::ios::trunc) << "nope";
  Proc r = run({"retain", "show", f.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.stderr_text.find("too short for a retain file"), std::string::npos) << r.stderr_text;
}

TEST(OnlineChange, SighupSwapsCommitsRefusesAndRollsBackOnTheRealTimeClock) {
  const std::string base = read_text("diagrams/examples/online_change/cylinder_pid.yaml");
  const std::string kp60 = read_text("diagrams/examples/online_change/cylinder_pid_kp60.yaml");
  const auto d = write("live.yaml", base);
  const auto stats = tmpdir() / "live.stats.json";
  Proc p = start({"run", d.string(), "--rollback-scans", "200", "--stats-json", stats.string()});
  ASSERT_TRUE(p.wait_for_output("running")) << slurp(p.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // 1. A gain change: carried, committed after 200 scans.
  write("live.yaml", kp60);
  kill(p.pid, SIGHUP);
  ASSERT_TRUE(p.wait_for_output("online change committed")) << slurp(p.err);
  EXPECT_NE(slurp(p.err).find("carried 5"), std::string::npos) << slurp(p.err);
  // 2. A diagram that does not compile: the old one keeps running, the error at file:line:col.
  std::string broken = kp60;
  broken.replace(broken.find("type: control.pid"), 17, "type: control.pdi");
  write("live.yaml", broken);
  kill(p.pid, SIGHUP);
  ASSERT_TRUE(p.wait_for_output("the new diagram was not taken")) << slurp(p.err);
  EXPECT_NE(slurp(p.err).find("live.yaml:"), std::string::npos) << slurp(p.err);
  EXPECT_NE(slurp(p.err).find("control.pid"), std::string::npos) << slurp(p.err);  // the suggestion
  // 3. A diagram that faults right after the swap: rolled back to the running one.
  std::string faulting = kp60;
  faulting.replace(faulting.find("\nio:\n"), 5, "\n  huge: {type: math.gain, k: 1e308, in: centre.y}\n  inf: {type: math.gain, k: 1e308, in: huge.y}\n\nio:\n");
  write("live.yaml", faulting);
  kill(p.pid, SIGHUP);
  ASSERT_TRUE(p.wait_for_output("online change rolled back")) << slurp(p.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(p.pid, SIGTERM);
  p.wait();
  EXPECT_EQ(p.code, 0) << p.stderr_text;  // a rolled-back change is not a fault of the run
  const auto j = nlohmann::json::parse(slurp(stats));
  ASSERT_EQ(j["online_changes"].size(), 3u) << j.dump(2);
  EXPECT_EQ(j["online_changes"][0]["outcome"], "committed");
  EXPECT_EQ(j["online_changes"][1]["outcome"], "refused");
  EXPECT_EQ(j["online_changes"][2]["outcome"], "rolled back");
  EXPECT_NE(j["online_changes"][2]["message"].get<std::string>().find("block 'huge'"), std::string::npos) << j.dump(2);
  EXPECT_TRUE(j["faults"].empty()) << j.dump(2);
  // The statistics name the blocks of the diagram that runs now (the kp 60 one).
  bool found = false;
  for (const auto& b : j["blocks"]) found = found || b["name"] == "pid";
  EXPECT_TRUE(found);
}
