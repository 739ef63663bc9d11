#pragma once
// Levenberg-Marquardt training of an Mlp (mlp.hpp), the way MATLAB's trainlm does it (seed 000
// §4.2 trained its 3-10-1 NNPC with "Levenberg-Marquardt BP" in the MATLAB toolbox, with the
// training "terminated when the performance of generation cannot be improved", and §5 split the
// data 50 % training / 50 % testing):
//
//   minimise  E(theta) = sum_s sum_o (net(x_s)_o - t_so)^2       over every weight and bias
//   step      dtheta = -(J'J + mu I)^-1 J'e                        (J = de/dtheta, by backprop)
//   mu        starts at 1e-3; x0.1 after an accepted step, x10 after a rejected one, stop above 1e10
//   stop      max epochs, mse goal, gradient norm below min_grad, mu above mu_max, or the test
//             (validation) set error not improving for `patience` epochs in a row (max_fail, 6)
//   result    the weights of the epoch with the best test error (as trainlm returns them)
//
// Errors are taken in the normalized space (inputs and targets mapped to [-1, 1] by mapminmax, as
// the toolbox's fitnet does by default); the RMSE reported is in the targets' own units.
//
// Why a hand-written loop and not Eigen's unsupported LevenbergMarquardt (MINPACK lmder): lmder
// adapts a trust-region radius with its own inner iterations, so "epochs", MATLAB's mu schedule
// and the per-epoch validation check the seed relies on do not map onto it; the normal-equation
// step here is a few lines over Eigen's LDLT. The tests compare both on problems with a unique
// minimum (tests/nn/lm_train_test.cpp).
//
// Randomness: one SplitMix64 stream (Steele, Lea & Flood 2014; the constants of Vigna's reference
// implementation), so a seed gives the same split and initial weights on every platform; the
// standard library's distributions are implementation-defined and are not used.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "plcrt/blocks/math/mlp.hpp"

namespace plcrt::nn {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  double uniform01();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);    // [lo, hi)
  std::size_t below(std::size_t n);        // [0, n), by rejection (no modulo bias)

 private:
  std::uint64_t s_;
};

// e (S*N) = yhat - t of the network's layers (its normalization is NOT applied: X and T are
// already in the network's space), ordered sample by sample (row s*S + o); J = de/dtheta with
// theta packed as Mlp::get_parameters does. Analytic, by backpropagation per sample and output.
void residuals(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, Eigen::VectorXd& e);
void residuals_and_jacobian(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, Eigen::VectorXd& e,
                            Eigen::MatrixXd& J);

// Nguyen-Widrow initialisation (Nguyen & Widrow 1990) of every layer but the last, for inputs in
// [-1, 1]: each row of W uniform in [-1, 1] scaled to length beta = 0.7 S^(1/R) (S neurons,
// R inputs), b uniform in [-beta, beta]; the last layer uniform in [-0.5, 0.5].
void init_nguyen_widrow(Mlp& net, SplitMix64& rng);

struct TrainOptions {
  std::vector<int> sizes;                  // inputs, hidden..., outputs: {3, 10, 1}
  Activation hidden = Activation::Tansig;  // MATLAB fitnet: tansig hidden layers
  Activation output = Activation::Purelin; //                purelin output layer
  double split = 0.5;                      // fraction of the samples used for training
  std::uint64_t seed = 1;
  int max_epochs = 1000;
  int patience = 6;                        // trainlm max_fail
  double goal = 0.0;                       // mse goal (normalized units)
  double min_grad = 1e-7;                  // on the norm of J'e / N (normalized)
  double mu = 1e-3, mu_dec = 0.1, mu_inc = 10.0, mu_max = 1e10;
  bool normalize = true;                   // mapminmax inputs and targets to [-1, 1]
};

struct TrainResult {
  Mlp net;                          // best-test-error weights, with normalization
  Mlp initial;                      // the initial network, for comparison
  std::vector<int> train_index, test_index;  // sample columns of each set
  int epochs = 0;                   // epochs run
  int best_epoch = 0;               // epoch whose weights were kept
  std::string stop_reason;
  double train_rmse = 0, test_rmse = 0;                  // of `net`, in target units
  double initial_train_rmse = 0, initial_test_rmse = 0;  // of `initial`
  std::vector<double> train_mse, test_mse;               // per epoch (normalized), epoch 0 first
};

// X: inputs x samples, T: targets x samples. Returns false with `error` on unusable input (sizes,
// too few samples, bad options).
bool train_lm(const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, const TrainOptions& opt, TrainResult& out,
              std::string& error);

// RMSE over every output and sample of `net` (with its normalization) against T.
double rmse(const Mlp& net, const Eigen::MatrixXd& X, const Eigen::MatrixXd& T, const std::vector<int>& columns);

}  // namespace plcrt::nn
