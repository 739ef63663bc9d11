// The open-loop diagrams of diagrams/emulator/ through the CLI in-process (`plcrt sim
// --metrics-json`): they load, run, and their metrics are physically plausible.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "env.hpp"

namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The number after "name": in a flat JSON object (what --metrics-json writes).
double metric(const std::string& json, const std::string& name) {
  const auto k = json.find("\"" + name + "\"");
  if (k == std::string::npos) {
    ADD_FAILURE() << "no metric " << name << " in " << json;
    return 0.0;
  }
  return std::stod(json.substr(json.find(':', k) + 1));
}

std::string sim(const std::string& rel, int& rc) {
  const std::string out = std::string(PLCRT_BINARY_DIR) + "/h6_" + std::to_string(::getpid()) + "_metrics.json";
  std::ostringstream o, e;
  rc = plcrt::cli::run_cli({"sim", std::string(PLCRT_SOURCE_DIR) + "/" + rel, "--metrics-json", out, "-q"}, o, e);
  EXPECT_EQ(rc, 0) << o.str() << e.str();
  std::string j = slurp(out);
  std::remove(out.c_str());
  return j;
}

}  // namespace

TEST(EmulatorDiagrams, CylinderStepReportsSpeedAndPressures) {
  int rc = 0;
  const std::string j = sim("diagrams/emulator/cylinder_step.yaml", rc);
  ASSERT_EQ(rc, 0);
  const double v = metric(j, "max_speed"), pmin = metric(j, "p_min"), pmax = metric(j, "p_max");
  std::printf("cylinder_step: max_speed %.3f m/s, p_min %.0f Pa, p_max %.0f Pa, final %.4f m\n", v, pmin, pmax,
              metric(j, "final_position"));
  EXPECT_GT(v, 0.3);
  EXPECT_LT(v, 2.0);  // comparable 25 mm band cylinder max 2 m/s [S48]
  EXPECT_GE(pmin, 101325.0 * 0.98);
  EXPECT_LE(pmax, 701325.0 * 1.05);  // cushion compression may briefly exceed supply
  EXPECT_NEAR(metric(j, "final_position"), 0.5, 1e-3);
}

TEST(EmulatorDiagrams, OrigaCurrentStepAndCardLoopbackRun) {
  int rc = 0;
  const std::string j = sim("diagrams/emulator/origa_current_step.yaml", rc);
  ASSERT_EQ(rc, 0);
  std::printf("origa_current_step: max_speed %.3f m/s, final %.4f m\n", metric(j, "max_speed"), metric(j, "final_position"));
  EXPECT_GT(metric(j, "final_position"), 0.2);
  const std::string k = sim("diagrams/emulator/card_loopback.yaml", rc);
  ASSERT_EQ(rc, 0);
  // 9.5 V sine peak read back through the NI 9263 DAC and the NI 9215 ADC: within half an LSB.
  EXPECT_NEAR(metric(k, "ao_rb_peak"), 9.5, 0.5 * 21.4 / 65536.0 + 1e-3);
  EXPECT_NEAR(metric(k, "ai_peak"), 9.5, 0.5 * 20.8 / 65536.0 + 1e-3);
  // Ramp 0.1 m/s; the last scan (k = 999) reads the value written at k = 998: 0.0998 m.
  EXPECT_NEAR(metric(k, "counted"), 0.0998, 2e-6);
  EXPECT_EQ(metric(k, "health_worst"), 0.0);
  EXPECT_EQ(metric(k, "di2"), 1.0);  // 5 V on DI2: high
}
