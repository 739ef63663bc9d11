// The secure mode (DDS Security, docs/dds.md "Secure mode"), as processes on this machine: the
// certificates made by tools/dds_certs.sh, a station with `dds: {security:, identity:}` run by
// the test, and clients with and without a certificate of its CA. What must hold: a client of
// the station's CA reads the telemetry and sets a parameter; a client without security, or
// with a certificate of another CA, finds no station and changes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "dds_test_env.hpp"
#include "proc.hpp"

namespace fs = std::filesystem;
using namespace plcrt_service;
using namespace plcrt_dds_test;

namespace {

struct Sh {
  int code = -1;
  std::string out;  // stdout and stderr
};

// A shell command with its output (the certificate script, openssl).
Sh sh(const std::string& cmd) {
  static int n = 0;
  const fs::path log = tmpdir() / ("sh" + std::to_string(++n) + ".txt");
  const int st = std::system((cmd + " >'" + log.string() + "' 2>&1").c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128, slurp(log)};
}

std::string certs_script() { return std::string(PLCRT_SOURCE_DIR) + "/tools/dds_certs.sh"; }

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

class Secure : public RuntimeTest {
 protected:
  void SetUp() override {
    RuntimeTest::SetUp();
    // A shell of the person running the tests may carry its own secure mode.
    unsetenv("PLCRT_DDS_SECURITY");
    unsetenv("PLCRT_DDS_IDENTITY");
    dir_ = tmpdir() / station_;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // The station's and the operator's CA set, and an independent one for the intruder.
  void make_certs() {
    const Sh a = sh("bash " + certs_script() + " " + (dir_ / "pki").string() + " station operator");
    ASSERT_EQ(a.code, 0) << a.out;
    const Sh b = sh("bash " + certs_script() + " " + (dir_ / "other").string() + " intruder");
    ASSERT_EQ(b.code, 0) << b.out;
  }
  // A station file beside the certificates, naming their folder relative to itself.
  fs::path station_file(const std::string& dds_extra, const std::string& domain = "") {
    const std::string diagram = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/pid_fopdt.yaml";
    const fs::path st = dir_ / (station_ + ".station.yaml");
    std::ofstream(st) << "station: " << station_ << "\ndiagram: " << diagram << "\ndds:\n  domain: "
                      << (domain.empty() ? domain_ : domain) << "\n"
                      << "  telemetry: {signals: [setpoint.y, plant.y], decimate: 5, batch: 4}\n"
                      << "  writable: [pid.kp]\n"
                      << dds_extra;
    return st;
  }
  // A client of the station, with the given security options, waiting at most `timeout`.
  Proc client(std::vector<std::string> args, const std::string& timeout, const std::string& security = "",
              const std::string& identity = "") {
    args.insert(args.end(), {"--domain", domain_, "--station", station_, "--timeout", timeout});
    if (!security.empty()) args.insert(args.end(), {"--security", security, "--identity", identity});
    return run(args, std::chrono::seconds(60));
  }
  fs::path dir_;
};

}  // namespace

TEST_F(Secure, OnlyAClientOfTheStationsCaReadsTheTelemetryAndSetsAParameter) {
  ASSERT_NO_FATAL_FAILURE(make_certs());
  const std::string pki = (dir_ / "pki").string(), other = (dir_ / "other").string();
  runtime_ = start({"run", station_file("  security: pki\n  identity: station\n").string(), "--duration", "60 s"});
  ASSERT_TRUE(runtime_.wait_for_output("running")) << slurp(runtime_.err);

  // (a) The operator, certified by the station's CA: telemetry, and a set that is applied.
  Proc m = client({"monitor", "--once", "--json"}, "10 s", pki, "operator");
  ASSERT_EQ(m.code, 0) << m.stderr_text << slurp(runtime_.err);
  const auto j = last_json_line(m.stdout_text);
  EXPECT_EQ(j["station"], station_);
  ASSERT_TRUE(j.contains("values")) << m.stdout_text;
  EXPECT_TRUE(j["values"].contains("plant.y")) << j.dump();
  Proc s = client({"set", "pid.kp=1.5"}, "10 s", pki, "operator");
  ASSERT_EQ(s.code, 0) << s.stderr_text;
  EXPECT_NE(s.stdout_text.find("set pid.kp: 1.2 -> 1.5"), std::string::npos) << s.stdout_text;

  // (b) No security at all: the station is not there for it (an unauthenticated participant is
  // not let in), and its set reaches no one. Exit 2: no answer (docs/dds.md).
  Proc pm = client({"monitor", "--once"}, "2 s");
  EXPECT_EQ(pm.code, 2) << pm.stdout_text;
  EXPECT_NE(pm.stderr_text.find("no plcrt station '" + station_ + "' answered"), std::string::npos) << pm.stderr_text;
  EXPECT_EQ(pm.stdout_text.find("plant.y"), std::string::npos) << pm.stdout_text;
  Proc ps = client({"set", "pid.kp=9"}, "2 s");
  EXPECT_EQ(ps.code, 2) << ps.stdout_text;

  // (c) A certificate of another CA: its participant is valid in its own PKI, but the handshake
  // with the station fails both ways, so it is never matched either.
  Proc im = client({"monitor", "--once", "--json"}, "2 s", other, "intruder");
  EXPECT_EQ(im.code, 2) << im.stdout_text;
  EXPECT_NE(im.stderr_text.find("no plcrt station '" + station_ + "' answered"), std::string::npos) << im.stderr_text;
  EXPECT_EQ(im.stdout_text.find("plant.y"), std::string::npos) << im.stdout_text;
  Proc is = client({"set", "pid.kp=8"}, "2 s", other, "intruder");
  EXPECT_EQ(is.code, 2) << is.stdout_text;
  // The intruder's identity beside the station's CA and documents: its own participant is
  // refused at once (its certificate is not signed by that identity CA).
  const fs::path mixed = dir_ / "mixed";
  fs::create_directories(mixed);
  for (const char* f : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s"}) fs::copy_file(dir_ / "pki" / f, mixed / f);
  fs::copy(dir_ / "other" / "intruder", mixed / "intruder");
  Proc xm = client({"set", "pid.kp=7"}, "2 s", mixed.string(), "intruder");
  EXPECT_EQ(xm.code, 2) << xm.stdout_text;
  EXPECT_NE(xm.stderr_text.find("with DDS Security as 'intruder'"), std::string::npos) << xm.stderr_text;

  // (d) The parameter is still what the operator set: the next set's old value says so. Through
  // the environment this time, as an operator's shell would set it once.
  setenv("PLCRT_DDS_SECURITY", pki.c_str(), 1);
  setenv("PLCRT_DDS_IDENTITY", "operator", 1);
  Proc d = client({"set", "pid.kp=1.7"}, "10 s");
  unsetenv("PLCRT_DDS_SECURITY");
  unsetenv("PLCRT_DDS_IDENTITY");
  ASSERT_EQ(d.code, 0) << d.stderr_text;
  EXPECT_NE(d.stdout_text.find("set pid.kp: 1.5 -> 1.7"), std::string::npos) << d.stdout_text;

  kill(runtime_.pid, SIGTERM);
  runtime_.wait(std::chrono::seconds(30));
  EXPECT_EQ(runtime_.code, 0) << runtime_.stderr_text;
  // The station heard the operator's two commands and nothing else.
  EXPECT_EQ(count(runtime_.stderr_text, "audit: "), 2u) << runtime_.stderr_text;
  EXPECT_NE(runtime_.stderr_text.find("set pid.kp 1.2 -> 1.5: accepted"), std::string::npos) << runtime_.stderr_text;
  EXPECT_NE(runtime_.stderr_text.find("set pid.kp 1.5 -> 1.7: accepted"), std::string::npos) << runtime_.stderr_text;
}

TEST_F(Secure, TheScriptMakesWhatDdsSecurityAsksAndIsRerunnable) {
  const std::string pki = (dir_ / "pki").string();
  const Sh a = sh("bash " + certs_script() + " " + pki + " station operator");
  ASSERT_EQ(a.code, 0) << a.out;
  // Each identity verifies against its CA, as CN=NAME; the signed documents against the
  // permissions CA, and not against the identity CA (two CAs, not one).
  const Sh v = sh("openssl verify -CAfile " + pki + "/identity_ca.pem " + pki + "/station/identity.pem " + pki + "/operator/identity.pem");
  EXPECT_EQ(v.code, 0) << v.out;
  EXPECT_NE(sh("openssl x509 -noout -subject -nameopt RFC2253 -in " + pki + "/operator/identity.pem").out.find("subject=CN=operator"),
            std::string::npos);
  for (const std::string doc : {"governance.p7s", "station/permissions.p7s", "operator/permissions.p7s"}) {
    EXPECT_EQ(sh("openssl smime -verify -in " + pki + "/" + doc + " -CAfile " + pki + "/permissions_ca.pem -out /dev/null").code, 0) << doc;
    EXPECT_NE(sh("openssl smime -verify -in " + pki + "/" + doc + " -CAfile " + pki + "/identity_ca.pem -out /dev/null").code, 0) << doc;
  }
  const std::string gov = slurp(dir_ / "pki" / "governance.xml");
  for (const char* want : {"<allow_unauthenticated_participants>false</allow_unauthenticated_participants>",
                           "<enable_join_access_control>true</enable_join_access_control>",
                           "<discovery_protection_kind>ENCRYPT</discovery_protection_kind>",
                           "<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>",
                           "<rtps_protection_kind>ENCRYPT</rtps_protection_kind>", "<topic_expression>plcrt_*</topic_expression>",
                           "<enable_read_access_control>true</enable_read_access_control>",
                           "<enable_write_access_control>true</enable_write_access_control>",
                           "<metadata_protection_kind>ENCRYPT</metadata_protection_kind>",
                           "<data_protection_kind>ENCRYPT</data_protection_kind>"})
    EXPECT_NE(gov.find(want), std::string::npos) << want;
  EXPECT_NE(slurp(dir_ / "pki" / "operator" / "permissions.xml").find("<subject_name>CN=operator</subject_name>"), std::string::npos);
  // The CA keys stay for their owner only.
  EXPECT_EQ(fs::status(dir_ / "pki" / "private" / "identity_ca.key").permissions() & fs::perms::others_read, fs::perms::none);

  // Again: the same files (kept, not made anew), and a new name signed by the same CA.
  const std::string cert = slurp(dir_ / "pki" / "operator" / "identity.pem");
  const std::string perm = slurp(dir_ / "pki" / "operator" / "permissions.p7s");
  const Sh b = sh("bash " + certs_script() + " " + pki + " operator second");
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("identity CA kept"), std::string::npos) << b.out;
  EXPECT_EQ(slurp(dir_ / "pki" / "operator" / "identity.pem"), cert);
  EXPECT_EQ(slurp(dir_ / "pki" / "operator" / "permissions.p7s"), perm);
  EXPECT_EQ(sh("openssl verify -CAfile " + pki + "/identity_ca.pem " + pki + "/second/identity.pem").code, 0);

  // A CA certificate without its key is not replaced behind the owner's back.
  fs::rename(dir_ / "pki" / "private" / "identity_ca.key", dir_ / "identity_ca.key.away");
  const Sh c = sh("bash " + certs_script() + " " + pki + " operator");
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_NE(c.out.find("exists without its key"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("--force"), std::string::npos) << c.out;
  EXPECT_EQ(slurp(dir_ / "pki" / "operator" / "identity.pem"), cert);
  // --force: new CAs, the identity named is made anew and verifies against the new CA.
  const Sh f = sh("bash " + certs_script() + " --force " + pki + " operator");
  ASSERT_EQ(f.code, 0) << f.out;
  EXPECT_NE(f.out.find("replaced"), std::string::npos) << f.out;
  EXPECT_NE(slurp(dir_ / "pki" / "operator" / "identity.pem"), cert);
  EXPECT_EQ(sh("openssl verify -CAfile " + pki + "/identity_ca.pem " + pki + "/operator/identity.pem").code, 0);

  // Names that would change the certificate's subject, and a missing NAME.
  const Sh n = sh("bash " + certs_script() + " " + pki + " 'a,O=x'");
  EXPECT_EQ(n.code, 1) << n.out;
  EXPECT_NE(n.out.find("is not an identity name"), std::string::npos) << n.out;
  EXPECT_EQ(sh("bash " + certs_script() + " " + pki).code, 2);
}

TEST_F(Secure, BadSecuritySettingsAreRefusedAtTheirLineWithoutJoiningADomain) {
  const Sh a = sh("bash " + certs_script() + " " + (dir_ / "pki").string() + " station");
  ASSERT_EQ(a.code, 0) << a.out;
  // The good one checks.
  const fs::path good = station_file("  security: pki\n  identity: station\n");
  Proc ok = run({"check", good.string()});
  EXPECT_EQ(ok.code, 0) << ok.stdout_text << ok.stderr_text;
  EXPECT_NE(ok.stdout_text.find("ok (station '" + station_ + "'"), std::string::npos) << ok.stdout_text;

  auto check = [&](const std::string& extra, const std::string& where, const std::string& what, const std::string& domain = "") {
    const fs::path st = station_file(extra, domain);
    Proc p = run({"check", st.string()});
    EXPECT_EQ(p.code, 2) << extra << p.stdout_text;
    EXPECT_NE(p.stderr_text.find(st.string() + ":" + where + ": error: "), std::string::npos) << extra << p.stderr_text;
    EXPECT_NE(p.stderr_text.find(what), std::string::npos) << extra << p.stderr_text;
  };
  // Lines 7 and 8 hold what is given (after station, diagram, dds, domain, telemetry, writable);
  // the column is the value's.
  check("  security: nowhere\n  identity: station\n", "7:13", "no folder '" + (dir_ / "nowhere").string() + "'");
  check("  security: pki\n  identity: nobody\n", "8:13", "identity 'nobody' lacks the identity certificate " +
                                                             (dir_ / "pki" / "nobody" / "identity.pem").string());
  check("  security: pki\n", "7:13", "'dds.security' needs 'dds.identity: NAME'");
  check("  identity: station\n", "7:13", "'dds.identity' needs 'dds.security: DIR'");
  check("  security: pki\n  identity: ../station\n", "8:13", "is not an identity name");
  check("  security: pki\n  identity: station\n", "4:11", "231 is outside 0..230", "231");
  // One file of the identity gone: named, at the identity's line.
  fs::rename(dir_ / "pki" / "station" / "identity.key", dir_ / "identity.key.away");
  check("  security: pki\n  identity: station\n", "8:13", "lacks the private key " + (dir_ / "pki" / "station" / "identity.key").string());
  fs::rename(dir_ / "identity.key.away", dir_ / "pki" / "station" / "identity.key");
  // A key other users can read: a warning at the identity's line, the station still checks.
  fs::permissions(dir_ / "pki" / "station" / "identity.key", fs::perms::group_read | fs::perms::others_read, fs::perm_options::add);
  Proc wide = run({"check", station_file("  security: pki\n  identity: station\n").string()});
  EXPECT_EQ(wide.code, 0) << wide.stderr_text;
  EXPECT_NE((wide.stdout_text + wide.stderr_text).find(good.string() + ":8:13: warning: 'dds.identity': the private key"), std::string::npos)
      << wide.stdout_text << wide.stderr_text;
  fs::remove(dir_ / "pki" / "governance.p7s");
  check("  security: pki\n  identity: station\n", "7:13", "lacks the signed governance");

  // The clients' options: both or neither, and the files there.
  Proc half = run({"monitor", "--once", "--identity", "operator", "--timeout", "1 s"});
  EXPECT_EQ(half.code, 2);
  EXPECT_NE(half.stderr_text.find("--identity 'operator' needs --security DIR"), std::string::npos) << half.stderr_text;
  Proc none = run({"set", "pid.kp=2", "--security", (dir_ / "pki").string(), "--identity", "nobody", "--timeout", "1 s"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.stderr_text.find("the identity certificate " + (dir_ / "pki" / "nobody" / "identity.pem").string()), std::string::npos)
      << none.stderr_text;
}

TEST_F(Secure, AStationsModulesJoinAsTheStationAndOthersOfItsCaReadThem) {
  make_certs();
  // The PID loop publishing its output over a dds.publish module that names no identity: in a
  // secure station it joins as the station (a participant without security beside the
  // station's would be refused by Cyclone, and the module would not start).
  const fs::path diagram = dir_ / "pid_link.yaml";
  std::ofstream(diagram) << slurp(std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/pid_fopdt.yaml")
                         << "\nio:\n  link: {type: dds.publish, topic: " << station_ << "_u, domain: " << domain_
                         << ", deadline: 100 ms, in: {values: pid.u}}\n";
  const fs::path st = dir_ / (station_ + ".station.yaml");
  std::ofstream(st) << "station: " << station_ << "\ndiagram: pid_link.yaml\ndds:\n  domain: " << domain_
                    << "\n  security: pki\n  identity: station\n";
  runtime_ = start({"run", st.string(), "--duration", "60 s"});
  ASSERT_TRUE(runtime_.wait_for_output("running")) << slurp(runtime_.err);
  // A reader with the operator's certificate (same CA), in a process of its own.
  const fs::path reader = dir_ / "reader.yaml";
  std::ofstream(reader) << "period: 1 ms\nio:\n  rx: {type: dds.subscribe, topic: " << station_ << "_u, domain: " << domain_
                        << ", deadline: 1 s, security: pki, identity: operator, fault_policy: hold}\n"
                        << "blocks:\n  g: {type: math.gain, k: 1, in: rx.values}\n";
  const Proc r = run({"run", reader.string(), "--duration", "2 s"}, std::chrono::seconds(30));
  EXPECT_EQ(r.code, 0) << r.stdout_text << r.stderr_text;
  EXPECT_EQ(r.stdout_text.find(" 0 samples received"), std::string::npos) << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("samples received"), std::string::npos) << r.stdout_text;
  kill(runtime_.pid, SIGTERM);
  runtime_.wait(std::chrono::seconds(30));
  EXPECT_EQ(runtime_.code, 0) << runtime_.stdout_text << runtime_.stderr_text;
  EXPECT_NE(runtime_.stdout_text.find("samples sent, 0 dropped"), std::string::npos) << runtime_.stdout_text;
}
