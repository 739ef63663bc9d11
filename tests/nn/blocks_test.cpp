// nn.mlp, nn.nnpc, nn.linear_precomp driven scan by scan through the test harness. Expected values
// are re-derived by hand from seed 000 eqs (27), (30), (31), (32), (33).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "harness.hpp"

namespace plcrt {
namespace {

using testing::BlockHarness;
using testing::build_errors;

const char* kTiny = "[[tansig, [[0.5, -0.3], [0.1, 0.4]], [0.05, -0.02]], [purelin, [[0.8, -0.5]], [0.1]]]";

TEST(NnMlp, ForwardAndPorts) {
  BlockHarness h("nn.mlp", {{"net", kTiny}});
  ASSERT_TRUE(h.ok()) << h.errors();
  ASSERT_EQ(h.block().inputs().size(), 1u);
  EXPECT_EQ(h.block().inputs()[0].size, 2);
  EXPECT_EQ(h.block().outputs()[0].size, 1);
  h.set_input(0, {-0.5, -0.5});
  EXPECT_EQ(h.step(), BlockStatus::Ok);
  // eq (32): n1 = [-0.05, -0.27]; eq (33): tansig; then 0.8 a0 - 0.5 a1 + 0.1
  const double expect = 0.8 * (2.0 / (1.0 + std::exp(0.1)) - 1.0) - 0.5 * (2.0 / (1.0 + std::exp(0.54)) - 1.0) + 0.1;
  EXPECT_NEAR(h.y(), expect, 1e-15);
  h.set_input(0, {std::numeric_limits<double>::quiet_NaN(), 0.0});
  EXPECT_EQ(h.step(), BlockStatus::NonFiniteInput);
  h.set_input(0, {std::numeric_limits<double>::infinity(), 0.0});
  EXPECT_EQ(h.step(), BlockStatus::NonFiniteInput);
}

TEST(NnMlp, TuneKeepsTheShape) {
  BlockHarness h("nn.mlp", {{"net", kTiny}});
  ASSERT_TRUE(h.ok());
  std::string why;
  ASSERT_TRUE(h.tune("net", "[[purelin, [[1, 0], [0, 1]], [0, 0]], [purelin, [[2, 3]], [1]]]", &why)) << why;
  h.set_input(0, {1.0, 10.0});
  h.step();
  EXPECT_EQ(h.y(), 2.0 + 30.0 + 1.0);
  // A network with two outputs changes the block's ports: refused, the old one kept.
  EXPECT_FALSE(h.tune("net", "[[purelin, [[1, 0], [0, 1]], [0, 0]]]", &why));
  EXPECT_NE(why.find("changes the block's ports or memory"), std::string::npos) << why;
  h.step();
  EXPECT_EQ(h.y(), 2.0 + 30.0 + 1.0);
}

TEST(NnMlp, BadNetworksAreReported) {
  EXPECT_EQ(build_errors("nn.mlp", {{"net", "[[tanh, [[1]], [0]]]"}}),
            "<test>:1:1: error: block 'b' 'net': layer 1 activation: unknown activation 'tanh'; expected 'tansig', "
            "'logsig', 'purelin' or 'relu'\n");
  EXPECT_EQ(build_errors("nn.mlp", {{"net", "[[tansig, [[1, 2]], [0]], [purelin, [[1, 2]], [0]]]"}}),
            "<test>:1:1: error: block 'b' 'net': layer 2: W has 2 columns; expected 1 (one per output of the previous "
            "layer)\n");
  EXPECT_EQ(build_errors("nn.mlp", {{"net", "[]"}}),
            "<test>:1:1: error: block 'b' 'net': 'layers' must be a non-empty list of layers {activation, W, b}\n");
  EXPECT_EQ(build_errors("nn.mlp", {{"net", "[[tansig, [[1]]]]"}}),
            "<test>:1:1: error: block 'b' 'net': layer 1: a layer written as a list needs [activation, W, b]; found 2 "
            "items\n");
}

// Networks that pass one input through, to observe what the NNPC feeds its network.
const char* kPickTemp = "[[purelin, [[1, 0, 0]], [0]]]";
const char* kPickD1 = "[[purelin, [[0, 1, 0]], [0]]]";
const char* kPickD2 = "[[purelin, [[0, 0, 1]], [0]]]";

std::vector<double> run_nnpc(const char* net, const std::vector<double>& targets, double dt) {
  BlockHarness h("nn.nnpc", {{"net", net}, {"v_min", "-1e6 V"}, {"v_max", "1e6 V"}}, dt);
  EXPECT_TRUE(h.ok()) << h.errors();
  std::vector<double> out;
  for (double t : targets) {
    h.set_input(0, 25.0);
    h.set_input(1, t);
    EXPECT_EQ(h.step(), BlockStatus::Ok);
    out.push_back(h.y());
  }
  return out;
}

TEST(NnNnpc, FormsDTargetAndD2TargetByEqs27And30) {
  const double dt = 0.01;
  const std::vector<double> rho = {0.0, 0.001, 0.003, 0.004, 0.004};
  // eq (27): dTarget = rho(t) - rho(t-Ts), 0 on the first scan
  const std::vector<double> d1 = run_nnpc(kPickD1, rho, dt);
  const std::vector<double> e1 = {0.0, 0.001, 0.002, 0.001, 0.0};
  // eq (30): d2Target = (dTarget(t) - dTarget(t-Ts)) / Ts
  const std::vector<double> d2 = run_nnpc(kPickD2, rho, dt);
  const std::vector<double> e2 = {0.0, 0.1, 0.1, -0.1, -0.1};
  for (std::size_t i = 0; i < rho.size(); ++i) {
    EXPECT_NEAR(d1[i], e1[i], 1e-15) << i;
    EXPECT_NEAR(d2[i], e2[i], 1e-12) << i;
  }
  EXPECT_EQ(run_nnpc(kPickTemp, rho, dt)[2], 25.0);
}

TEST(NnNnpc, FirstScanStartsFromRestEvenAwayFromZero) {
  const std::vector<double> d1 = run_nnpc(kPickD1, {0.3, 0.3}, 0.001);
  EXPECT_EQ(d1[0], 0.0);
  EXPECT_EQ(d1[1], 0.0);
}

TEST(NnNnpc, DifferencesSourceAndClamp) {
  BlockHarness h("nn.nnpc", {{"net", "[[purelin, [[0.1, 1000, 2]], [1]]]"}, {"source", "differences"}});
  ASSERT_TRUE(h.ok()) << h.errors();
  ASSERT_EQ(h.block().inputs().size(), 3u);
  EXPECT_EQ(h.block().inputs()[1].name, "dtarget");
  h.set_input(0, 26.0);
  h.set_input(1, 0.002);
  h.set_input(2, 0.25);
  h.step();
  EXPECT_NEAR(h.y(), 0.1 * 26.0 + 1000 * 0.002 + 2 * 0.25 + 1.0, 1e-12);  // 6.1 V
  h.set_input(1, 0.02);  // 2.6 + 20 + 0.5 + 1 = 24.1 V -> clamped to 10 V
  h.step();
  EXPECT_EQ(h.y(), 10.0);
  h.set_input(1, -0.02);
  h.step();
  EXPECT_EQ(h.y(), 0.0);
}

TEST(NnNnpc, NonFiniteInputLeavesTheStateAlone) {
  BlockHarness h("nn.nnpc", {{"net", kPickD1}, {"v_min", "-1 V"}}, 0.01);
  ASSERT_TRUE(h.ok()) << h.errors();
  h.set_input(0, 25.0);
  h.set_input(1, 0.001);
  h.step();
  h.set_input(1, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(h.step(), BlockStatus::NonFiniteInput);
  h.set_input(1, 0.0015);
  EXPECT_EQ(h.step(), BlockStatus::Ok);
  EXPECT_NEAR(h.y(), 0.0005, 1e-15);  // against 0.001, the last finite target
}

TEST(NnNnpc, ClampTemperatureHoldsTheInputToTheTrainingRange) {
  // A pass-through of the temperature behind an input normalization fitted on 24 .. 28 degC:
  // mapminmax sends 24 -> -1, 28 -> 1, and the purelin layer returns it, so the output shows the
  // normalized temperature the network was fed: (T - 24) / 2 - 1.
  const char* net = "{input: {xmin: [24, -1, -1], xmax: [28, 1, 1]}, layers: [[purelin, [[1, 0, 0]], [0]]]}";
  auto fed = [&](const char* clamp, double t) {
    BlockHarness h("nn.nnpc", {{"net", net}, {"source", "differences"}, {"v_min", "-10 V"}, {"clamp_temperature", clamp}});
    EXPECT_TRUE(h.ok()) << h.errors();
    h.set_input(0, t);
    h.set_input(1, 0.0);
    h.set_input(2, 0.0);
    EXPECT_EQ(h.step(), BlockStatus::Ok);
    return h.y();
  };
  EXPECT_DOUBLE_EQ(fed("false", 35.0), 4.5);  // extrapolated: (35 - 24) / 2 - 1
  EXPECT_DOUBLE_EQ(fed("true", 35.0), 1.0);   // held at 28 degC
  EXPECT_DOUBLE_EQ(fed("true", 20.0), -1.0);  // held at 24 degC
  EXPECT_DOUBLE_EQ(fed("true", 25.0), fed("false", 25.0));  // inside the range: untouched
  EXPECT_DOUBLE_EQ(fed("true", 25.0), -0.5);
  EXPECT_NE(build_errors("nn.nnpc", {{"net", kPickD1}, {"clamp_temperature", "true"}}).find("needs the network's input normalization"),
            std::string::npos);
}

TEST(NnNnpc, NeedsThreeInputsOneOutput) {
  EXPECT_EQ(build_errors("nn.nnpc", {{"net", "[[purelin, [[1, 0]], [0]]]"}}),
            "<test>:1:1: error: block 'b': 'net' has 2 inputs and 1 outputs; the NNPC needs 3 inputs (temperature, "
            "dTarget, d2Target) and 1 output (seed 000 §4.2)\n");
  EXPECT_NE(build_errors("nn.nnpc", {{"net", kPickD1}, {"v_min", "6 V"}, {"v_max", "5 V"}}).find("'v_max' must be above"),
            std::string::npos);
}

std::vector<std::pair<std::string, std::string>> precomp(const std::string& at_rest) {
  return {{"k1_f", "100 V/m"}, {"k2_f", "2 V*s/m"}, {"vo_f", "6 V"},        {"k1_n", "200 V/m"},
          {"k2_n", "3 V*s/m"}, {"vo_n", "4 V"},     {"at_rest", at_rest}};
}

std::vector<double> run_precomp(const std::string& at_rest, const std::vector<double>& rho) {
  BlockHarness h("nn.linear_precomp", precomp(at_rest), 0.01);
  EXPECT_TRUE(h.ok()) << h.errors();
  std::vector<double> out;
  for (double r : rho) {
    h.set_input(0, r);
    EXPECT_EQ(h.step(), BlockStatus::Ok);
    out.push_back(h.y());
  }
  return out;
}

TEST(NnLinearPrecomp, DirectionDependentBranchesOfEq31) {
  // rho:  0      0.001          0.001            0               0
  // dT:   0      +0.001         0                -0.001          0
  // d2T:  0      +0.1           -0.1             -0.1            +0.1
  // fwd:         100*.001+2*.1+6 = 6.3
  // bwd:                                         200*-.001+3*-.1+4 = 3.5
  const std::vector<double> rho = {0.0, 0.001, 0.001, 0.0, 0.0};
  const std::vector<double> med = run_precomp("median", rho);
  EXPECT_EQ(med[0], 5.0);
  EXPECT_NEAR(med[1], 6.3, 1e-12);
  EXPECT_EQ(med[2], 5.0);
  EXPECT_NEAR(med[3], 3.5, 1e-12);
  EXPECT_EQ(med[4], 5.0);
  const std::vector<double> hold = run_precomp("hold", rho);
  EXPECT_EQ(hold[0], 5.0);  // no motion yet
  EXPECT_NEAR(hold[1], 6.3, 1e-12);
  EXPECT_NEAR(hold[2], 2 * -0.1 + 6.0, 1e-12);  // forward branch held, dT = 0
  EXPECT_NEAR(hold[3], 3.5, 1e-12);
  EXPECT_NEAR(hold[4], 3 * 0.1 + 4.0, 1e-12);   // backward branch held
}

TEST(NnLinearPrecomp, DifferencesSourceClampAndTune) {
  auto p = precomp("median");
  p.push_back({"source", "differences"});
  BlockHarness h("nn.linear_precomp", p);
  ASSERT_TRUE(h.ok()) << h.errors();
  h.set_input(0, 0.05);  // 5 + 0 + 6 = 11 V -> 10 V
  h.set_input(1, 0.0);
  h.step();
  EXPECT_EQ(h.y(), 10.0);
  ASSERT_TRUE(h.tune("k1_f", "20"));
  h.set_input(0, 0.01);  // 20*0.01 + 6
  h.step();
  EXPECT_NEAR(h.y(), 6.2, 1e-12);
  h.set_input(1, std::numeric_limits<double>::infinity());
  EXPECT_EQ(h.step(), BlockStatus::NonFiniteInput);
}

TEST(NnLinearPrecomp, WarnsWhenOffsetsAreOnTheWrongSideOfTheMedian) {
  auto p = precomp("median");
  p[2].second = "4.5 V";  // vo_f below 5 V
  BlockHarness h("nn.linear_precomp", p);
  ASSERT_TRUE(h.ok());
  EXPECT_NE(h.errors().find("warning: block 'b': 'vo_f' is not above 'v_rest'"), std::string::npos) << h.errors();
}

}  // namespace
}  // namespace plcrt
