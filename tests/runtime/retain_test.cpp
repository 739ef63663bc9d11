// Retained state: the `retain:` section, the file format (roundtrip, every bit flip caught by
// the CRC, truncation), the two generations, restoring by block path + type + element name, and
// the scan-boundary capture.
#include <gtest/gtest.h>

#include <boost/crc.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "harness.hpp"
#include "plcrt/runtime/retain.hpp"

using namespace plcrt;
namespace fs = std::filesystem;

namespace {

using plcrt::testing::compile_yaml;
std::unique_ptr<Diagram> compile(const std::string& yaml) { return compile_yaml(yaml); }

const char* kDiagram = R"(
period: 1 ms
retain: [pid, 'ax*/i']
subsystems:
  axis:
    inputs: [u]
    outputs: {y: i.y}
    blocks:
      i: {type: discrete.integrator, gain: 1, method: forward_euler, in: $u}
blocks:
  one: {type: math.constant, value: 1}
  ax1: {type: axis, in: {u: one.y}}
  ax2: {type: axis, in: {u: one.y}}
  noise: {type: signal.noise, stddev: 1, seed: 7}
  pid: {type: control.pid, kp: 1, ki: 10, in: {r: one.y, y: ax1.y}}
)";

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("plcrt_retain_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

std::vector<unsigned char> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

double value(const Executor& ex, const std::string& ref) {
  int s = -1, e = -1;
  std::string err;
  EXPECT_TRUE(ex.diagram().resolve_signal(ref, s, e, err)) << err;
  return ex.value(s);
}

}  // namespace

TEST(RetainSection, PatternsAndPathsNameBlocksWithState) {
  auto d = compile(kDiagram);
  ASSERT_TRUE(d);
  std::vector<std::string> names;
  for (int b : d->retained()) names.push_back(d->blocks()[static_cast<std::size_t>(b)].name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"ax1/i", "ax2/i", "pid"}));
  const RetainPlan plan(*d);
  ASSERT_EQ(plan.blocks().size(), 3u);
  for (const auto& rb : plan.blocks())
    if (rb.path == "pid") {
      ASSERT_EQ(rb.elements.size(), 6u);
      EXPECT_EQ(rb.elements[0].name, "integral");
    }
}

TEST(RetainSection, MistakesAreErrorsAtTheirLine) {
  struct Case {
    std::string retain, expect;
  };
  for (const Case& c : std::vector<Case>{{"[pidd]", "no block 'pidd'; did you mean 'pid'?"},
                                         {"[one]", "block 'one' (math.constant) has no state to retain"},
                                         {"['zz*']", "pattern 'zz*' matches no block with state"},
                                         {"{a: 1}", "'retain' must be a list of block paths"}}) {
    std::string y = kDiagram;
    y.replace(y.find("[pid, 'ax*/i']"), std::string("[pid, 'ax*/i']").size(), c.retain);
    Diagnostics diag;
    auto d = plcrt::testing::compile_yaml(y, diag);
    EXPECT_FALSE(d) << c.retain;
    EXPECT_NE(diag.str().find(c.expect), std::string::npos) << diag.str();
    EXPECT_NE(diag.str().find("d.yaml:3:"), std::string::npos) << diag.str();
  }
  // '*' stops at '/': a top-level pattern does not reach into subsystems.
  std::string y = kDiagram;
  y.replace(y.find("[pid, 'ax*/i']"), std::string("[pid, 'ax*/i']").size(), "['ax*']");
  Diagnostics diag;
  EXPECT_FALSE(plcrt::testing::compile_yaml(y, diag));
  // `all` is every block with state.
  y = kDiagram;
  y.replace(y.find("[pid, 'ax*/i']"), std::string("[pid, 'ax*/i']").size(), "all");
  auto d = compile(y);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->retained().size(), 4u);  // ax1/i, ax2/i, noise, pid
}

TEST(RetainFile, RoundTripKeepsEveryBit) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig rig(*d);
  for (int k = 0; k < 123; ++k) rig.ex().scan();
  const RetainPlan plan(*d);
  const RetainImage img = snapshot_retain(plan, rig.ex(), 42);
  RetainImage back;
  std::string err;
  const auto bytes = encode_retain(img);
  ASSERT_TRUE(decode_retain(bytes, back, err)) << err;
  EXPECT_EQ(back.generation, 42u);
  EXPECT_EQ(back.tick, 123);
  EXPECT_EQ(back.diagram_id, plan.identity());
  ASSERT_EQ(back.entries.size(), img.entries.size());
  for (std::size_t i = 0; i < img.entries.size(); ++i) {
    EXPECT_EQ(back.entries[i].path, img.entries[i].path);
    EXPECT_EQ(back.entries[i].element, img.entries[i].element);
    EXPECT_EQ(back.entries[i].x, img.entries[i].x);  // bit for bit (doubles compared exactly)
    EXPECT_EQ(back.entries[i].w, img.entries[i].w);
  }
  // The CRC is the standard CRC-32 (zlib, PNG): computed here by Boost.CRC's generic
  // parametrised engine, not the crc_32_type the file code uses.
  boost::crc_optimal<32, 0x04C11DB7, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(bytes.data(), bytes.size() - 4);
  const std::uint32_t stored = static_cast<std::uint32_t>(bytes[bytes.size() - 4]) | (static_cast<std::uint32_t>(bytes[bytes.size() - 3]) << 8) |
                               (static_cast<std::uint32_t>(bytes[bytes.size() - 2]) << 16) | (static_cast<std::uint32_t>(bytes[bytes.size() - 1]) << 24);
  EXPECT_EQ(crc.checksum(), stored);
  // The integrator holds 123 ms of 1.0 integrated (forward Euler at 1 ms).
  for (const auto& e : back.entries)
    if (e.path == "ax1/i" && e.element == "y") {
      EXPECT_NEAR(e.x[0], 0.123, 1e-12);
    }
}

TEST(RetainFile, EveryBitFlipAndEveryTruncationIsDetected) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig rig(*d);
  for (int k = 0; k < 10; ++k) rig.ex().scan();
  const auto bytes = encode_retain(snapshot_retain(RetainPlan(*d), rig.ex(), 1));
  int detected = 0, total = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = bytes;
      bad[i] = static_cast<unsigned char>(bad[i] ^ (1u << bit));
      RetainImage img;
      std::string err;
      ++total;
      if (!decode_retain(bad, img, err)) ++detected;
    }
  EXPECT_EQ(detected, total) << "of " << bytes.size() << " bytes";
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    RetainImage img;
    std::string err;
    EXPECT_FALSE(decode_retain(std::span<const unsigned char>(bytes.data(), n), img, err)) << n;
  }
}

TEST(RetainFile, NewestValidGenerationWinsAndACorruptOneFallsBack) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig rig(*d);
  const RetainPlan plan(*d);
  const fs::path f = tmp("gen.retain");
  fs::remove(f);
  fs::remove(f.string() + ".prev");
  std::string err;
  EXPECT_FALSE(load_retain(f.string()).any_file);
  for (int g = 1; g <= 3; ++g) {
    for (int k = 0; k < 5; ++k) rig.ex().scan();
    ASSERT_TRUE(save_retain(f.string(), snapshot_retain(plan, rig.ex(), static_cast<std::uint64_t>(g)), err)) << err;
  }
  auto l = load_retain(f.string());
  ASSERT_TRUE(l.image);
  EXPECT_EQ(l.image->generation, 3u);
  EXPECT_EQ(l.source, f.string());
  EXPECT_EQ(load_retain(f.string()).problems.size(), 0u);
  EXPECT_FALSE(fs::exists(f.string() + ".tmp"));
  // Flip a bit in the newest: the previous generation is taken, and the problem named.
  auto bytes = slurp(f);
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(f, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  l = load_retain(f.string());
  ASSERT_TRUE(l.image);
  EXPECT_EQ(l.image->generation, 2u);
  EXPECT_EQ(l.source, f.string() + ".prev");
  ASSERT_EQ(l.problems.size(), 1u);
  EXPECT_NE(l.problems[0].find("CRC mismatch"), std::string::npos) << l.problems[0];
  // Both bad: no image, two problems, no crash.
  std::ofstream(f.string() + ".prev", std::ios::binary | std::ios::trunc) << "PLCRTRT1 but not really";
  l = load_retain(f.string());
  EXPECT_FALSE(l.image);
  EXPECT_TRUE(l.any_file);
  EXPECT_EQ(l.problems.size(), 2u);
  // A crash between the two renames of a save leaves FILE absent: FILE.prev is the newest.
  ASSERT_TRUE(save_retain(f.string(), snapshot_retain(plan, rig.ex(), 7), err)) << err;
  ASSERT_TRUE(save_retain(f.string(), snapshot_retain(plan, rig.ex(), 8), err)) << err;
  fs::rename(f, f.string() + ".prev");
  l = load_retain(f.string());
  ASSERT_TRUE(l.image);
  EXPECT_EQ(l.image->generation, 8u);
}

TEST(RetainFile, ASaveThatCannotBeWrittenLeavesTheFilesAsTheyWere) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig rig(*d);
  const RetainPlan plan(*d);
  const fs::path f = tmp("nodir/x.retain");
  std::string err;
  EXPECT_FALSE(save_retain(f.string(), snapshot_retain(plan, rig.ex(), 1), err));
  EXPECT_NE(err.find("cannot create"), std::string::npos) << err;
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
}

TEST(RetainRestore, ValuesComeBackByPathTypeAndElement) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig a(*d);
  for (int k = 0; k < 250; ++k) a.ex().scan();
  const RetainPlan plan(*d);
  const RetainImage img = snapshot_retain(plan, a.ex(), 5);
  // A second process: the same diagram, restored, runs on exactly as the first.
  plcrt::testing::Rig b(*d);
  const RetainReport rep = apply_retain(plan, img, b.ex());
  EXPECT_TRUE(rep.restored);
  EXPECT_EQ(rep.restored_blocks.size(), 3u);
  EXPECT_TRUE(rep.dropped.empty());
  EXPECT_TRUE(rep.cold_started.empty());
  b.ex().scan();
  a.ex().scan();
  EXPECT_EQ(value(b.ex(), "ax1/i.y"), value(a.ex(), "ax1/i.y"));
  EXPECT_EQ(value(b.ex(), "pid.u"), value(a.ex(), "pid.u"));
}

TEST(RetainRestore, AChangedDiagramDropsAndColdStartsOnlyWhatChanged) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig a(*d);
  for (int k = 0; k < 100; ++k) a.ex().scan();
  const RetainImage img = snapshot_retain(RetainPlan(*d), a.ex(), 1);
  // ax2 removed; pid now a filter (another type); ax1/i kept; a new retained block f.
  const std::string changed = R"(
period: 1 ms
retain: [pid, 'ax*/i', f]
subsystems:
  axis:
    inputs: [u]
    outputs: {y: i.y}
    blocks:
      i: {type: discrete.integrator, gain: 1, method: forward_euler, in: $u}
blocks:
  one: {type: math.constant, value: 1}
  ax1: {type: axis, in: {u: one.y}}
  pid: {type: discrete.filter1, tau: 10 ms, in: one.y}
  f: {type: discrete.filter1, tau: 10 ms, in: ax1.y}
)";
  auto d2 = compile(changed);
  ASSERT_TRUE(d2);
  plcrt::testing::Rig b(*d2);
  const RetainReport rep = apply_retain(RetainPlan(*d2), img, b.ex());
  EXPECT_EQ(rep.restored_blocks, std::vector<std::string>{"ax1/i"});
  std::vector<std::string> dropped = rep.dropped, cold = rep.cold_started;
  std::sort(dropped.begin(), dropped.end());
  std::sort(cold.begin(), cold.end());
  EXPECT_EQ(dropped, (std::vector<std::string>{"ax2/i", "pid"}));
  EXPECT_EQ(cold, (std::vector<std::string>{"f", "pid"}));
  b.ex().scan();
  EXPECT_NEAR(value(b.ex(), "ax1/i.y"), 0.1, 1e-12);
}

TEST(RetainRestore, ABlockWhoseElementsChangedIsColdStarted) {
  auto d = compile(R"(
period: 1 ms
retain: [f]
blocks:
  one: {type: math.constant, value: [1, 2]}
  f: {type: discrete.filter1, tau: 10 ms, width: 2, in: one.y}
)");
  plcrt::testing::Rig a(*d);
  for (int k = 0; k < 30; ++k) a.ex().scan();
  const RetainImage img = snapshot_retain(RetainPlan(*d), a.ex(), 1);
  auto d2 = compile(R"(
period: 1 ms
retain: [f]
blocks:
  one: {type: math.constant, value: [1, 2, 3]}
  f: {type: discrete.filter1, tau: 10 ms, width: 3, in: one.y}
)");
  plcrt::testing::Rig b(*d2);
  const RetainReport rep = apply_retain(RetainPlan(*d2), img, b.ex());
  EXPECT_TRUE(rep.restored_blocks.empty());
  EXPECT_EQ(rep.cold_started, std::vector<std::string>{"f"});
  ASSERT_EQ(rep.messages.size(), 1u);
  EXPECT_NE(rep.messages[0].find("now keeps {y[3]}, the file holds {y[2]}"), std::string::npos) << rep.messages[0];
}

TEST(RetainCapture, CopiesOnlyWhenAskedAndOnlyAtAScanBoundary) {
  auto d = compile(kDiagram);
  plcrt::testing::Rig rig(*d);
  const RetainPlan plan(*d);
  RetainCapture cap(plan);
  rig.ex().scan();
  cap.capture(rig.ex());
  EXPECT_FALSE(cap.ready());  // not asked
  cap.request();
  EXPECT_TRUE(cap.pending());
  for (int k = 0; k < 9; ++k) rig.ex().scan();
  cap.capture(rig.ex());
  ASSERT_TRUE(cap.ready());
  rig.ex().scan();
  cap.capture(rig.ex());  // ready already: the copy is not overwritten
  const RetainImage img = cap.take(3);
  EXPECT_FALSE(cap.pending());
  EXPECT_EQ(img.tick, 10);
  const RetainImage direct = [&] {
    plcrt::testing::Rig r2(*d);
    for (int k = 0; k < 10; ++k) r2.ex().scan();
    return snapshot_retain(plan, r2.ex(), 3);
  }();
  ASSERT_EQ(img.entries.size(), direct.entries.size());
  for (std::size_t i = 0; i < img.entries.size(); ++i) {
    EXPECT_EQ(img.entries[i].x, direct.entries[i].x) << img.entries[i].path << "." << img.entries[i].element;
    EXPECT_EQ(img.entries[i].w, direct.entries[i].w);
  }
}
