// Membership functions against MATLAB's definitions, hand-computed at chosen points, and against
// fuzzylite on random points for the shapes where fuzzylite's definition equals MATLAB's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "fl_oracle.hpp"

using namespace plcrt::fuzzy;

static double mf(MfType t, std::vector<double> p, double x) { return mf_eval(t, p.data(), x); }

TEST(FuzzyMf, HandComputedMatlabValues) {
  EXPECT_DOUBLE_EQ(mf(MfType::Trimf, {0, 0.5, 1}, 0.25), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Trimf, {0, 0.5, 1}, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Trimf, {0, 0.5, 1}, 1.5), 0.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Trimf, {-1, -1, -0.5}, -1), 1.0);  // shoulder: x == b wins (trimf.m)
  EXPECT_DOUBLE_EQ(mf(MfType::Trimf, {-1, -1, -0.5}, -0.75), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Trapmf, {0, 1, 2, 3}, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Trapmf, {0, 1, 2, 3}, 1.5), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Trapmf, {0, 1, 2, 3}, 2.75), 0.25);
  EXPECT_DOUBLE_EQ(mf(MfType::Trapmf, {0, 0, 2, 3}, 0), 1.0);
  EXPECT_NEAR(mf(MfType::Gaussmf, {2, 0}, 1), 0.8824969025845955, 1e-15);
  EXPECT_NEAR(mf(MfType::Gauss2mf, {1, 0, 2, 3}, -1), 0.6065306597126334, 1e-15);
  EXPECT_DOUBLE_EQ(mf(MfType::Gauss2mf, {1, 0, 2, 3}, 1.5), 1.0);
  EXPECT_NEAR(mf(MfType::Gauss2mf, {1, 0, 2, 3}, 5), 0.6065306597126334, 1e-15);
  EXPECT_DOUBLE_EQ(mf(MfType::Gbellmf, {2, 4, 6}, 8), 0.5);
  EXPECT_NEAR(mf(MfType::Gbellmf, {2, 4, 6}, 7), 256.0 / 257.0, 1e-15);
  EXPECT_DOUBLE_EQ(mf(MfType::Sigmf, {2, 4}, 4), 0.5);
  EXPECT_NEAR(mf(MfType::Sigmf, {2, 4}, 5), 0.8807970779778823, 1e-15);
  // sig(z) - sig(-z) = tanh(z / 2): dsigmf [5 2 5 7] at 4.5 has z = 12.5.
  EXPECT_NEAR(mf(MfType::Dsigmf, {5, 2, 5, 7}, 4.5), std::tanh(6.25), 1e-14);
  EXPECT_NEAR(mf(MfType::Psigmf, {2, 3, -5, 8}, 3), 0.5 / (1 + std::exp(-25.0)), 1e-15);
  // smf [1 8]: 2((x-a)/(b-a))^2 up to the midpoint, 1 - 2((x-b)/(b-a))^2 after.
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 1), 0.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 2.75), 0.125);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 4.5), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 6.25), 0.875);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 8), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {1, 8}, 9), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {3, 3}, 3), 1.0);  // a >= b: step at (a+b)/2 (smf.m)
  EXPECT_DOUBLE_EQ(mf(MfType::Smf, {3, 3}, 2.9), 0.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Zmf, {3, 7}, 4), 0.875);
  EXPECT_DOUBLE_EQ(mf(MfType::Zmf, {3, 7}, 5), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Zmf, {3, 7}, 6), 0.125);
  EXPECT_DOUBLE_EQ(mf(MfType::Zmf, {3, 7}, 2), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Zmf, {3, 7}, 7), 0.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Pimf, {1, 4, 5, 10}, 2.5), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Pimf, {1, 4, 5, 10}, 4.5), 1.0);
  EXPECT_DOUBLE_EQ(mf(MfType::Pimf, {1, 4, 5, 10}, 7.5), 0.5);
  EXPECT_DOUBLE_EQ(mf(MfType::Pimf, {1, 4, 5, 10}, 8.75), 0.125);
  // Spline terms are C1: continuous at the joins (property check beyond the points).
  for (double x : {2.5, 4.0}) EXPECT_NEAR(mf(MfType::Smf, {1, 4}, x - 1e-9), mf(MfType::Smf, {1, 4}, x + 1e-9), 1e-8);
}

TEST(FuzzyMf, MatchesFuzzyliteOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3), pos(0.1, 2);
  const MfType shared[] = {MfType::Trimf, MfType::Trapmf, MfType::Gaussmf, MfType::Gauss2mf,
                           MfType::Gbellmf, MfType::Sigmf, MfType::Dsigmf, MfType::Psigmf};
  for (MfType t : shared) {
    for (int rep = 0; rep < 50; ++rep) {
      Term term;
      term.name = "T";
      term.type = t;
      std::vector<double> s = {u(rng), u(rng), u(rng), u(rng)};
      std::sort(s.begin(), s.end());
      switch (t) {
        case MfType::Trimf: term.params = {s[0], s[1], s[2]}; break;
        case MfType::Trapmf: term.params = s; break;
        case MfType::Gaussmf: term.params = {pos(rng), u(rng)}; break;
        case MfType::Gauss2mf: term.params = {pos(rng), s[0], pos(rng), s[3]}; break;
        case MfType::Gbellmf: term.params = {pos(rng), pos(rng) * 2, u(rng)}; break;
        case MfType::Sigmf: term.params = {u(rng) * 3, u(rng)}; break;
        default: term.params = {u(rng) * 3, s[0], u(rng) * 3, s[3]}; break;
      }
      std::unique_ptr<fl::Term> ft(oracle::fl_term(term, nullptr));
      for (int k = 0; k < 40; ++k) {
        const double x = u(rng) * 1.5;
        EXPECT_NEAR(mf_eval(t, term.params.data(), x), ft->membership(x), 1e-12) << mf_name(t) << " x=" << x;
      }
      for (double x : term.params)  // the break points themselves
        EXPECT_NEAR(mf_eval(t, term.params.data(), x), ft->membership(x), 1e-12) << mf_name(t) << " at vertex " << x;
    }
  }
}
