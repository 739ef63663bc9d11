#pragma once
// Multilayer perceptron: the pure math behind nn.mlp and nn.nnpc, usable alone (the trainer in
// lm_train.hpp, tests, benchmarks). A layer computes n = W a_prev + b (seed 000 eq 32; W has one
// row per neuron of the layer, one column per neuron of the previous layer) and a = f(n) with f
// one of MATLAB's transfer functions: tansig (seed 000 eq 33: 2/(1+exp(-2n)) - 1), logsig
// (1/(1+exp(-n))), purelin (n) or relu (max(0, n)).
//
// Inputs and outputs may be normalized as MATLAB's mapminmax process function does
// (y = (ymax-ymin)(x-xmin)/(xmax-xmin) + ymin, row by row): the input settings map raw inputs to
// the network's range, the output settings' reverse map takes the last layer's output back to
// engineering units. The settings carry the same names as MATLAB's (xmin, xmax, ymin, ymax), so
// a network exported from MATLAB (net.inputs{1}.processSettings{...}) can be written down as is.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt::nn {

enum class Activation { Tansig, Logsig, Purelin, Relu };

const char* activation_name(Activation a);
// false when `name` is not one of tansig, logsig, purelin, relu.
bool parse_activation(const std::string& name, Activation& out);
const std::vector<std::string>& activation_names();

// f(n) and df/dn expressed through n and a = f(n) (backprop uses the cheap form).
double activate(Activation f, double n);
double activate_derivative(Activation f, double n, double a);

// MATLAB mapminmax settings for R rows. Rows with xmax == xmin get gain 1 (what mapminmax.m does
// for constant rows: the non-finite gain is replaced by 1), so y = x - xmin + ymin there.
struct MapMinMax {
  Eigen::VectorXd xmin, xmax;
  double ymin = -1.0, ymax = 1.0;

  // Settings that map the per-row range of `rows` (one sample per column) onto [ymin, ymax].
  static MapMinMax fit(const Eigen::MatrixXd& samples_by_column, double ymin = -1.0, double ymax = 1.0);
  int size() const { return static_cast<int>(xmin.size()); }
  double gain(int i) const;
  // x -> y ("apply") and y -> x ("reverse"), element by element; in and out may alias.
  void apply(std::span<const double> x, std::span<double> y) const;
  void reverse(std::span<const double> y, std::span<double> x) const;
};

struct Layer {
  Eigen::MatrixXd W;  // rows = neurons of this layer, cols = neurons of the previous layer
  Eigen::VectorXd b;
  Activation f = Activation::Tansig;
};

class Mlp {
 public:
  std::vector<Layer> layers;
  std::optional<MapMinMax> input_map, output_map;

  int inputs() const { return layers.empty() ? 0 : static_cast<int>(layers.front().W.cols()); }
  int outputs() const { return layers.empty() ? 0 : static_cast<int>(layers.back().W.rows()); }
  int widest() const;  // largest of the input and layer widths
  // Scratch doubles needed by forward(): two buffers of the widest layer.
  int work_size() const { return 2 * widest(); }
  // Number of trainable values (every W and b entry), and their packing order (layer by layer,
  // W column-major, then b) used by the trainer.
  int parameter_count() const;
  void get_parameters(Eigen::Ref<Eigen::VectorXd> theta) const;
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& theta);

  // Checks the shape chain (W cols = previous width, b rows = W rows, normalization sizes);
  // empty string when consistent, else what is wrong.
  std::string check() const;

  // y = net(x), with the mapminmax steps. No allocation: `work` holds work_size() doubles.
  void forward(std::span<const double> x, std::span<double> y, std::span<double> work) const;
  // Allocating convenience for tests and tools.
  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const;
};

// Reads a network from a data tree (the `net` parameter of nn.mlp / nn.nnpc, or a weights file
// written by `plcrt nn train`, spliced in with {include: weights.yaml}):
//
//   input:  {xmin: [..], xmax: [..], ymin: -1, ymax: 1}   # optional, mapminmax of the inputs
//   output: {xmin: [..], xmax: [..], ymin: -1, ymax: 1}   # optional, mapminmax of the targets
//   layers:
//     - {activation: tansig, W: [[..], ..], b: [..]}      # W rows = neurons of this layer
//     - {activation: purelin, W: [[..]], b: [..]}
//
// A bare list of layers is the same as {layers: [...]}, and a layer may also be written as the
// list [activation, W, b] (so a network fits in one line of flow syntax). Every problem is
// reported with the mark of the node concerned; returns false when any was found.
bool read_mlp(const Node& tree, Mlp& out, Diagnostics& diag, const std::string& what);

// The YAML text of a network in the format read_mlp reads (numbers with 17 significant digits, so
// a roundtrip is exact). `header` lines are written as comments at the top.
std::string mlp_to_yaml(const Mlp& net, const std::vector<std::string>& header = {});

}  // namespace plcrt::nn
