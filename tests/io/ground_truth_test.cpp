// Ground truth (an emulator's true_* channels) may feed metrics and displays, never an actuator:
// the compiler refuses a diagram in which a true_* channel reaches a module's output channel,
// through any chain of blocks (with or without state), and names the chain.
#include <gtest/gtest.h>

#include "io_spec.hpp"

using namespace plcrt;
using namespace plcrt::testing;

TEST(GroundTruth, EveryEmulatorMarksItsTrueChannels) {
  // The convention is applied by ModuleBase to every module type: all true_* inputs, only they.
  int marked = 0;
  for (const auto& type : standard_io().names()) {
    Diagnostics d;
    auto m = build_example(*standard_io().find(type), 0.001, d, PLCRT_SOURCE_DIR);
    ASSERT_TRUE(m) << type << ": " << d.str();
    for (const auto& ch : m->channels()) {
      const bool named = ch.name.rfind("true_", 0) == 0;
      EXPECT_EQ(ch.ground_truth, named && ch.dir == Direction::Input) << type << "." << ch.name;
      marked += ch.ground_truth ? 1 : 0;
    }
  }
  EXPECT_GE(marked, 10);  // the cylinder alone has 8
}

TEST(GroundTruth, TrueChannelFeedingAValveIsRefusedWithItsPath) {
  SpecBuilder b;
  b.block("ref", "math.constant", {{"value", "[0.3]"}})
      .block("err", "math.sum", {{"signs", "\"+-\""}}, {{"u1", "ref.y"}, {"u2", "cyl.true_position"}})
      .block("lag", "discrete.unit_delay", {}, {{"u", "err.y"}})
      .block("k", "math.gain", {{"k", "100"}}, {{"u", "lag.y"}})
      .module("cyl", "emulator.cylinder", {}, {{"valve_cmd", "k.y"}});
  Diagnostics d;
  EXPECT_FALSE(b.compile(d));
  EXPECT_NE(d.str().find("output 'valve_cmd' of I/O module 'cyl' depends on the ground-truth channel "
                         "'cyl.true_position' (through err -> lag -> k)"),
            std::string::npos)
      << d.str();
}

TEST(GroundTruth, MeasuredChannelsAndTruthForMetricsOnlyAreFine) {
  // The same loop on the encoder, plus a block that reads truth for display: accepted.
  SpecBuilder b;
  b.block("ref", "math.constant", {{"value", "[0.3]"}})
      .block("err", "math.sum", {{"signs", "\"+-\""}}, {{"u1", "ref.y"}, {"u2", "cyl.position"}})
      .block("k", "math.gain", {{"k", "100"}}, {{"u", "err.y"}})
      .block("shown", "math.sum", {{"signs", "\"+-\""}}, {{"u1", "ref.y"}, {"u2", "cyl.true_position"}})
      .module("cyl", "emulator.cylinder", {}, {{"valve_cmd", "k.y"}});
  Diagnostics d;
  EXPECT_TRUE(b.compile(d)) << d.str();
}

TEST(GroundTruth, TruthOfAnotherModuleIsRefusedToo) {
  // Reading one module's truth to drive a second module is the same mistake.
  SpecBuilder b;
  b.module("cyl", "emulator.cylinder", {}, {{"valve_cmd", "five.y"}})
      .block("five", "math.constant", {{"value", "[5]"}})
      .block("g", "math.gain", {{"k", "1"}}, {{"u", "cyl.true_velocity"}})
      .module("ao", "ni.9263", {}, {{"ao0", "g.y"}, {"ao1", "five.y"}, {"ao2", "five.y"}, {"ao3", "five.y"}});
  Diagnostics d;
  EXPECT_FALSE(b.compile(d));
  EXPECT_NE(d.str().find("output 'ao0' of I/O module 'ao' depends on the ground-truth channel 'cyl.true_velocity' (through g)"),
            std::string::npos)
      << d.str();
}
