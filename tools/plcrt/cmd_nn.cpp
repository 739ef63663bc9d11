// `plcrt nn train DATA.csv --layers 3,10,1 -o weights.yaml`: Levenberg-Marquardt training of a
// multilayer perceptron (plcrt/blocks/math/lm_train.hpp) on a CSV of samples, writing a weights
// file that nn.mlp / nn.nnpc read through {include: weights.yaml}.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "common.hpp"
#include "plcrt/blocks/math/lm_train.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt::cli {
namespace {

// Six significant digits: the training report is for reading, not for reading back.
std::string fmt6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// Samples CSV: one sample per line, `n_in` input columns then `n_out` target columns, through the
// one CSV reader (plcrt/diagrams/yaml_reader.hpp: header, comments, finite numbers, file:line:col).
bool read_samples(const std::string& path, int n_in, int n_out, Eigen::MatrixXd& X, Eigen::MatrixXd& T,
                  Diagnostics& diag) {
  CsvTable t;
  if (!read_csv_table(path, t, diag)) return false;
  auto file = std::make_shared<const std::string>(path);
  const int cols = n_in + n_out;
  auto expected = [&] {
    return "expected " + std::to_string(cols) + " (" + std::to_string(n_in) + " inputs then " + std::to_string(n_out) +
           " targets, from --layers)";
  };
  if (!t.header.empty() && static_cast<int>(t.header.size()) != cols)
    diag.error(SourceMark{file, t.header_line, 1},
               "header has " + std::to_string(t.header.size()) + " columns; " + expected());
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (static_cast<int>(t.rows[r].size()) != cols)
      diag.error(SourceMark{file, t.lines[r], 1}, "found " + std::to_string(t.rows[r].size()) + " columns; " + expected());
  if (diag.has_errors()) return false;
  if (t.rows.size() < 2) {
    diag.error(SourceMark{file, t.lines.back(), 0}, "found " + std::to_string(t.rows.size()) +
                                                        " samples; expected at least 2 (one line per sample)");
    return false;
  }
  const auto N = static_cast<Eigen::Index>(t.rows.size());
  X.resize(n_in, N);
  T.resize(n_out, N);
  for (Eigen::Index s = 0; s < N; ++s) {
    const auto& r = t.rows[static_cast<std::size_t>(s)];
    for (int i = 0; i < n_in; ++i) X(i, s) = r[static_cast<std::size_t>(i)];
    for (int o = 0; o < n_out; ++o) T(o, s) = r[static_cast<std::size_t>(n_in + o)];
  }
  return true;
}

struct TrainArgs {
  std::string data, out, predictions;
  std::string layers = "3,10,1";
  std::string hidden = "tansig", output = "purelin";
  double split = 0.5;
  std::uint64_t seed = 1;
  int epochs = 1000;
  int patience = 6;
  double goal = 0.0;
  bool no_normalize = false;
};

int run_train(const TrainArgs& a, Env& env) {
  nn::TrainOptions opt;
  {
    std::stringstream ss(a.layers);
    std::string item;
    while (std::getline(ss, item, ',')) {
      double v = 0;
      if (!parse_number(trim(item), v) || v < 1 || v != std::floor(v) || v > 100000) {
        env.err << "plcrt nn train: --layers: found '" << item
                << "'; expected positive integer sizes separated by commas, like 3,10,1\n";
        return 2;
      }
      opt.sizes.push_back(static_cast<int>(v));
    }
    if (opt.sizes.size() < 2) {
      env.err << "plcrt nn train: --layers '" << a.layers << "' needs at least an input and an output size, like 3,10,1\n";
      return 2;
    }
  }
  if (!nn::parse_activation(a.hidden, opt.hidden) || !nn::parse_activation(a.output, opt.output)) {
    env.err << "plcrt nn train: unknown activation; expected " << quoted_list(nn::activation_names()) << "\n";
    return 2;
  }
  opt.split = a.split;
  opt.seed = a.seed;
  if (a.epochs < 0 || a.epochs > 1'000'000) {
    env.err << "plcrt nn train: --epochs " << a.epochs << "; expected 0 to 1000000\n";
    return 2;
  }
  opt.max_epochs = a.epochs;
  opt.patience = a.patience;
  opt.goal = a.goal;
  opt.normalize = !a.no_normalize;

  Diagnostics diag;
  Eigen::MatrixXd X, T;
  if (!read_samples(a.data, opt.sizes.front(), opt.sizes.back(), X, T, diag)) {
    env.err << diag.str() << "\n";
    return 2;
  }
  nn::TrainResult r;
  std::string error;
  if (!nn::train_lm(X, T, opt, r, error)) {
    env.err << "plcrt nn train: " << error << "\n";
    return 2;
  }

  std::string shape;
  for (int s : opt.sizes) shape += (shape.empty() ? "" : "-") + std::to_string(s);
  std::vector<std::string> header = {
      "plcrt nn train " + a.data + " --layers " + a.layers + " --split " + fmt6(a.split) + " --seed " +
          std::to_string(a.seed),
      "Levenberg-Marquardt, " + std::to_string(r.epochs) + " epochs, weights of epoch " +
          std::to_string(r.best_epoch) + " (" + r.stop_reason + ")",
      "RMSE train " + fmt6(r.train_rmse) + " (" + std::to_string(r.train_index.size()) + " samples), test " +
          fmt6(r.test_rmse) + " (" + std::to_string(r.test_index.size()) + " samples)"};
  if (!write_output(env, a.out, nn::mlp_to_yaml(r.net, header))) return 2;
  if (!a.predictions.empty()) {
    OutputFile out;
    std::string ferr;
    if (!out.open(a.predictions, ferr)) {
      env.err << "plcrt nn train: " << ferr << "\n";
      return 2;
    }
    std::ostream& f = out.stream();
    f << "sample,set";
    for (int o = 0; o < r.net.outputs(); ++o) f << ",y" << o + 1;
    f << "\n";
    std::vector<char> is_train(static_cast<std::size_t>(X.cols()), 0);
    for (int i : r.train_index) is_train[static_cast<std::size_t>(i)] = 1;
    for (Eigen::Index s = 0; s < X.cols(); ++s) {
      const Eigen::VectorXd y = r.net(X.col(s));
      f << s << "," << (is_train[static_cast<std::size_t>(s)] ? "train" : "test");
      char b[32];
      for (Eigen::Index o = 0; o < y.size(); ++o) {
        std::snprintf(b, sizeof b, "%.17g", y[o]);
        f << "," << b;
      }
      f << "\n";
    }
    if (!out.commit(ferr)) {
      env.err << "plcrt nn train: " << ferr << "\n";
      return 2;
    }
  }
  env.out << "network " << shape << " (" << nn::activation_name(opt.hidden) << " hidden, "
          << nn::activation_name(opt.output) << " output), " << r.net.parameter_count() << " weights and biases\n"
          << "samples: " << r.train_index.size() << " train, " << r.test_index.size() << " test (split "
          << fmt6(a.split) << ", seed " << a.seed << ")\n"
          << "epochs: " << r.epochs << ", kept epoch " << r.best_epoch << ": " << r.stop_reason << "\n"
          << "RMSE train: " << fmt6(r.train_rmse) << " (initial " << fmt6(r.initial_train_rmse) << ")\n"
          << "RMSE test:  " << fmt6(r.test_rmse) << " (initial " << fmt6(r.initial_test_rmse) << ")\n"
          << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

void add_nn_commands(CLI::App& app, Env& env) {
  CLI::App* nn = app.add_subcommand("nn", "neural networks: train an MLP for nn.mlp / nn.nnpc");
  nn->require_subcommand(1);
  auto args = std::make_shared<TrainArgs>();
  CLI::App* train = nn->add_subcommand(
      "train",
      "Levenberg-Marquardt training (MATLAB trainlm) of an MLP on a CSV of samples (input columns, then target "
      "columns, optional header), with a seeded train/test split and early stopping on the test error; prints the "
      "RMSE of both sets and writes a weights YAML for nn.mlp's 'net: {include: FILE}'");
  train->add_option("data", args->data, "samples CSV")->required();
  train->add_option("-o,--output", args->out, "weights YAML to write")->required();
  train->add_option("--layers", args->layers, "layer sizes: inputs,hidden...,outputs (seed 000: 3,10,1)")
      ->capture_default_str();
  train->add_option("--split", args->split, "fraction of samples for training; the rest is the test set")
      ->capture_default_str();
  train->add_option("--seed", args->seed, "seed of the split and the initial weights (SplitMix64)")
      ->capture_default_str();
  train->add_option("--epochs", args->epochs, "maximum epochs")->capture_default_str();
  train->add_option("--patience", args->patience, "stop after this many epochs without a better test error")
      ->capture_default_str();
  train->add_option("--goal", args->goal, "stop when the training mse (normalized) reaches this")->capture_default_str();
  train->add_option("--hidden", args->hidden, "activation of the hidden layers")->capture_default_str();
  train->add_option("--output-activation", args->output, "activation of the output layer")->capture_default_str();
  train->add_flag("--no-normalize", args->no_normalize, "train on raw values (no mapminmax)");
  train->add_option("--predictions", args->predictions, "also write the net's output for every sample to this CSV");
  train->callback([args, &env] { env.exit_code = run_train(*args, env); });
}

}  // namespace plcrt::cli
