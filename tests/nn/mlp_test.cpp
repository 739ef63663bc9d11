// The MLP math (plcrt/blocks/math/mlp.hpp): forward pass against hand-computed values, MATLAB's
// transfer functions and mapminmax formula, reading and writing the network format.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "plcrt/blocks/math/mlp.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt::nn {
namespace {

// 2-2-1 net with input and output normalization; expected values computed by hand (python3 with
// the eq (33) quotient 2/(1+exp(-2n))-1, see comments):
//   x = [1, 2], input xmin [0, 1], xmax [4, 5] -> xn = [-0.5, -0.5]
//   n1 = W1 xn + b1 = [-0.05, -0.27];  a1 = tansig(n1)
//   n2 = 0.8 a1[0] - 0.5 a1[1] + 0.1;  y = (n2 + 1) (20 - 10)/2 + 10
Mlp tiny(Activation f1 = Activation::Tansig, Activation f2 = Activation::Purelin, double b2 = 0.1) {
  Mlp m;
  Layer l1;
  l1.W.resize(2, 2);
  l1.W << 0.5, -0.3, 0.1, 0.4;
  l1.b.resize(2);
  l1.b << 0.05, -0.02;
  l1.f = f1;
  Layer l2;
  l2.W.resize(1, 2);
  l2.W << 0.8, -0.5;
  l2.b.resize(1);
  l2.b << b2;
  l2.f = f2;
  m.layers = {l1, l2};
  MapMinMax in;
  in.xmin = Eigen::Vector2d(0, 1);
  in.xmax = Eigen::Vector2d(4, 5);
  m.input_map = in;
  return m;
}

TEST(Mlp, ForwardMatchesHandComputedTansigPurelin) {
  Mlp m = tiny();
  MapMinMax out;
  out.xmin = Eigen::VectorXd::Constant(1, 10.0);
  out.xmax = Eigen::VectorXd::Constant(1, 20.0);
  m.output_map = out;
  ASSERT_EQ(m.check(), "");
  const Eigen::VectorXd y = m(Eigen::Vector2d(1, 2));
  EXPECT_NEAR(y[0], 15.959228588848989, 1e-13);
}

TEST(Mlp, ForwardMatchesHandComputedLogsigRelu) {
  // Same first layer with logsig, output relu with b2 = -0.1: n2 = 0.07354853529535885 > 0 passes,
  // and with b2 = -0.2 the output is clipped to exactly 0.
  Mlp m = tiny(Activation::Logsig, Activation::Relu, -0.1);
  EXPECT_NEAR(m(Eigen::Vector2d(1, 2))[0], 0.07354853529535885, 1e-14);
  Mlp m2 = tiny(Activation::Logsig, Activation::Relu, -0.2);
  EXPECT_EQ(m2(Eigen::Vector2d(1, 2))[0], 0.0);
}

TEST(Mlp, TransferFunctionsFollowTheirDefinitions) {
  for (double n : {-20.0, -3.0, -0.7, -1e-3, 0.0, 1e-3, 0.4, 2.5, 20.0}) {
    // seed 000 eq (33)
    EXPECT_NEAR(activate(Activation::Tansig, n), 2.0 / (1.0 + std::exp(-2.0 * n)) - 1.0, 1e-15) << n;
    EXPECT_NEAR(activate(Activation::Logsig, n), 1.0 / (1.0 + std::exp(-n)), 1e-16) << n;
    EXPECT_EQ(activate(Activation::Purelin, n), n);
    EXPECT_EQ(activate(Activation::Relu, n), n > 0 ? n : 0.0);
    // Derivatives against central differences.
    for (Activation f : {Activation::Tansig, Activation::Logsig, Activation::Purelin}) {
      const double h = 1e-6;
      const double fd = (activate(f, n + h) - activate(f, n - h)) / (2 * h);
      EXPECT_NEAR(activate_derivative(f, n, activate(f, n)), fd, 1e-8) << activation_name(f) << " " << n;
    }
  }
  EXPECT_EQ(activate(Activation::Tansig, 1000.0), 1.0);
  EXPECT_EQ(activate(Activation::Tansig, -1000.0), -1.0);
  EXPECT_EQ(activate(Activation::Logsig, -1000.0), 0.0);
}

TEST(MapMinMax, MatlabFormulaAndRoundtrip) {
  MapMinMax m;
  m.xmin = Eigen::Vector3d(-2.0, 10.0, 5.0);
  m.xmax = Eigen::Vector3d(6.0, 30.0, 5.0);  // third row constant
  m.ymin = -1.0;
  m.ymax = 1.0;
  const double x[3] = {1.0, 12.0, 7.0};
  double y[3], back[3];
  m.apply(x, y);
  // y = (ymax-ymin)(x-xmin)/(xmax-xmin)+ymin
  EXPECT_DOUBLE_EQ(y[0], 2.0 * (1.0 + 2.0) / 8.0 - 1.0);
  EXPECT_DOUBLE_EQ(y[1], 2.0 * (12.0 - 10.0) / 20.0 - 1.0);
  // constant row: mapminmax.m uses gain 1 -> y = x - xmin + ymin
  EXPECT_DOUBLE_EQ(y[2], 7.0 - 5.0 - 1.0);
  m.reverse(y, back);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], x[i], 1e-14);
  // Endpoints map onto [ymin, ymax] for another range.
  MapMinMax r;
  r.xmin = Eigen::VectorXd::Constant(1, 3.0);
  r.xmax = Eigen::VectorXd::Constant(1, 7.0);
  r.ymin = 0.0;
  r.ymax = 10.0;
  double a = 3.0, b = 7.0, ya, yb;
  r.apply({&a, 1}, {&ya, 1});
  r.apply({&b, 1}, {&yb, 1});
  EXPECT_DOUBLE_EQ(ya, 0.0);
  EXPECT_DOUBLE_EQ(yb, 10.0);
  // fit() takes the per-row range of samples in columns.
  Eigen::MatrixXd s(2, 3);
  s << 1, 5, -3, 2, 2, 8;
  const MapMinMax f = MapMinMax::fit(s);
  EXPECT_EQ(f.xmin, Eigen::Vector2d(-3, 2));
  EXPECT_EQ(f.xmax, Eigen::Vector2d(5, 8));
}

TEST(Mlp, ParametersPackAndUnpack) {
  Mlp m = tiny();
  EXPECT_EQ(m.parameter_count(), 4 + 2 + 2 + 1);
  Eigen::VectorXd th(m.parameter_count());
  m.get_parameters(th);
  // W column-major then b, layer by layer.
  EXPECT_EQ(th[0], 0.5);
  EXPECT_EQ(th[1], 0.1);
  EXPECT_EQ(th[2], -0.3);
  EXPECT_EQ(th[4], 0.05);
  Mlp z = m;
  z.set_parameters(Eigen::VectorXd::Zero(m.parameter_count()));
  z.set_parameters(th);
  EXPECT_EQ(z.layers[0].W, m.layers[0].W);
  EXPECT_EQ(z.layers[1].b, m.layers[1].b);
}

Node yaml(const std::string& text, Diagnostics& d) {
  Node n;
  EXPECT_TRUE(read_yaml_text(text, "net.yaml", n, d)) << d.str();
  return n;
}

TEST(Mlp, YamlRoundtripIsExact) {
  Mlp m = tiny();
  m.layers[0].W(0, 0) = 0.1 + 0.2;  // not exactly representable in short decimal
  MapMinMax out;
  out.xmin = Eigen::VectorXd::Constant(1, -1.0 / 3.0);
  out.xmax = Eigen::VectorXd::Constant(1, 2.0 / 3.0);
  m.output_map = out;
  Diagnostics d;
  const Node n = yaml(mlp_to_yaml(m, {"a comment"}), d);
  Mlp back;
  ASSERT_TRUE(read_mlp(n, back, d, "test")) << d.str();
  ASSERT_EQ(back.layers.size(), 2u);
  EXPECT_EQ(back.layers[0].W, m.layers[0].W);
  EXPECT_EQ(back.layers[0].b, m.layers[0].b);
  EXPECT_EQ(back.layers[1].f, Activation::Purelin);
  EXPECT_EQ(back.input_map->xmax, m.input_map->xmax);
  EXPECT_EQ(back.output_map->xmin, m.output_map->xmin);
  const Eigen::Vector2d x(0.7, 3.1);
  EXPECT_EQ(back(x)[0], m(x)[0]);  // bitwise
}

TEST(Mlp, ReadsTheCompactListForm) {
  Diagnostics d;
  Node n;
  ASSERT_TRUE(parse_flow("[[tansig, [[0.5, -0.3], [0.1, 0.4]], [0.05, -0.02]], [purelin, [0.8, -0.5], 0.1]]",
                         SourceMark{}, n));
  Mlp m;
  ASSERT_TRUE(read_mlp(n, m, d, "test")) << d.str();
  Mlp ref = tiny();
  ref.input_map.reset();
  EXPECT_EQ(m(Eigen::Vector2d(-0.5, -0.5))[0], ref(Eigen::Vector2d(-0.5, -0.5))[0]);
}

TEST(Mlp, ReportsEveryProblemWithItsMark) {
  Diagnostics d;
  const Node n = yaml(
      "input: {xmin: [0, 0], xmax: [1]}\n"
      "layers:\n"
      "  - {activation: tansug, W: [[1, 2], [3]], b: [0, 0]}\n"
      "  - {activation: purelin, W: [[1, x]], b: [0], bias: 1}\n",
      d);
  Mlp m;
  EXPECT_FALSE(read_mlp(n, m, d, "block 'b' 'net'"));
  const std::string s = d.str();
  EXPECT_NE(s.find("net.yaml:1:8: error: block 'b' 'net': input normalization: xmin has 2 elements and xmax 1"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("net.yaml:3:18: error: block 'b' 'net': layer 1 activation: unknown activation 'tansug'; expected "
                   "'tansig', 'logsig', 'purelin' or 'relu' (did you mean 'tansig'?)"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("net.yaml:3:38: error: block 'b' 'net': layer 1 W row 2 has 1 numbers; expected 2 like row 1"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("net.yaml:4:35: error: block 'b' 'net': layer 2 W row 1[1]: expected a number, found 'x'"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("net.yaml:4:48: error: block 'b' 'net': layer 2: unknown key 'bias'"), std::string::npos) << s;
}

TEST(Mlp, ReportsShapeMismatches) {
  Diagnostics d;
  const Node n = yaml(
      "layers:\n"
      "  - {activation: tansig, W: [[1, 2], [3, 4]], b: [0, 0]}\n"
      "  - {activation: purelin, W: [[1, 2, 3]], b: [0]}\n",
      d);
  Mlp m;
  EXPECT_FALSE(read_mlp(n, m, d, "net"));
  EXPECT_NE(d.str().find("net.yaml:2:3: error: net: layer 2: W has 3 columns; expected 2 (one per output of the "
                         "previous layer)"),
            std::string::npos)
      << d.str();
}

}  // namespace
}  // namespace plcrt::nn
