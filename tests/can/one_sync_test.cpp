// What the CAN path does to a closed loop, accounted for: the PH-LDR star over CAN (the
// `ph_ldr_star_mem` station: the seed diagram, its I/O through the CANopen master, the emulated
// robot behind CiA 401/406 devices) against the seed diagram run in process with one scan of
// delay (discrete.unit_delay) on every signal it reads from the machine. Over CAN a TPDO
// answers the previous SYNC, so the controller sees the machine one scan late; the first
// exchange at activation gives the machine as it starts, which the delays' initial values
// mirror. Whatever is left between the two is the 16-bit quantization of the channels.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "harness.hpp"

namespace fs = std::filesystem;

namespace {

std::string src(const std::string& rel) { return std::string(PLCRT_SOURCE_DIR) + "/" + rel; }

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces `from` (which must occur) by `to` everywhere in `s`.
void replace(std::string& s, const std::string& from, const std::string& to) {
  ASSERT_NE(s.find(from), std::string::npos) << "the seed diagram no longer has: " << from;
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

std::map<std::string, double> metrics(const std::string& diagram, const fs::path& json) {
  const auto r = plcrt::testing::cli({"sim", diagram, "-q", "--metrics-json", json.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  std::map<std::string, double> m;
  const std::string text = read(json.string());
  const std::regex kv("\"(e[0-9a-z_]+)\"\\s*:\\s*([-0-9.eE+]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kv); it != std::sregex_iterator(); ++it)
    m[(*it)[1]] = std::stod((*it)[2]);
  return m;
}

}  // namespace

TEST(OneSync, ThePhLdrStarOverCanIsTheInProcessLoopWithOneScanOfDelay) {
  const fs::path dir = fs::temp_directory_path() / ("plcrt_one_sync_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string y = read(src("diagrams/seeds/ph_ldr_star.yaml"));
  // The machine's signals one scan late: positions, temperature (the NNPC's input) and the
  // ground truth the metrics compare with (the lab node's TPDO is one SYNC late as well).
  // Initial values: the machine at rest at home, as the first exchange reads it (sliders at
  // 0.249984 m after the encoder's 1 um step, 24 degC).
  replace(y, "  q: {type: signal.demux, sizes: [1, 1, 1], in: robot.q}",
          "  qd: {type: discrete.unit_delay, width: 3, initial: [0.249984, 0.249984, 0.249984], in: robot.q}\n"
          "  tqd: {type: discrete.unit_delay, width: 3, initial: [0.25, 0.25, 0.25], in: robot.true_q}\n"
          "  tpd: {type: discrete.unit_delay, width: 3, initial: [0, 0, -0.6425], in: robot.true_p}\n"
          "  tempd: {type: discrete.unit_delay, initial: 297.15, in: robot.temperature}\n"
          "  q: {type: signal.demux, sizes: [1, 1, 1], in: qd.y}");
  replace(y, "in: [robot.temperature, kelvin.y]", "in: [tempd.y, kelvin.y]");
  replace(y, "in: [ref.p, robot.true_p]", "in: [ref.p, tpd.y]");
  for (int i = 0; i < 3; ++i) replace(y, "\"robot.true_q[" + std::to_string(i) + "]\"", "\"tqd.y[" + std::to_string(i) + "]\"");
  replace(y, "{include: data/", "{include: " + src("diagrams/seeds/data/"));
  const fs::path variant = dir / "ph_ldr_star_one_scan_late.yaml";
  std::ofstream(variant) << y;
  ::setenv("PLCRT_INCLUDE_PATH", src("diagrams").c_str(), 1);

  const auto in_process = metrics(src("diagrams/seeds/ph_ldr_star.yaml"), dir / "a.json");
  const auto late = metrics(variant.string(), dir / "b.json");
  const auto can = metrics(src("diagrams/can/ph_ldr_star_mem.station.yaml"), dir / "c.json");
  ::unsetenv("PLCRT_INCLUDE_PATH");
  fs::remove_all(dir);
  ASSERT_EQ(can.size(), 5u);
  ASSERT_EQ(late.size(), 5u);
  double delay_effect = 0;
  for (const auto& [name, v] : can) {
    // The quantization's share: within the spread this loop shows between runs that differ only
    // in the last digits (the 1 um encoder and stick/slip turn those into other encoder
    // sequences: 0.3 mm in e3D over five noise seeds, README; 0.02-1.7 mm between integration
    // steps, docs/plants.md "Integration"). Measured: 0.37 mm on e3d_max, 0.19 mm on e3_max
    // with the plant's Heun integration at 0.25 ms (0.03 mm with RK4 at 0.2 ms before).
    EXPECT_NEAR(v, late.at(name), 0.5e-3) << name;
    delay_effect = std::max(delay_effect, std::abs(late.at(name) - in_process.at(name)));
  }
  // The delay itself is what moves the metrics (measured: e2_max 4.76 -> 7.19 mm), far more than
  // the tolerance above: the comparison is not of two equal runs.
  EXPECT_GT(delay_effect, 1e-3);
}
