// The scan path of the nn blocks must not allocate: global operator new is counted
// (plcrt_test_alloc) while the scans run.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "harness.hpp"

namespace plcrt {
namespace {

// A 3-10-1 net like the seed's NNPC (Fig. 6), with normalization, written in flow syntax.
std::string net_3_10_1() {
  std::string w1 = "[", b1 = "[";
  for (int i = 0; i < 10; ++i) {
    w1 += std::string(i ? ", " : "") + "[" + std::to_string(0.1 * (i - 5)) + ", 0.3, -0.2]";
    b1 += std::string(i ? ", " : "") + std::to_string(0.05 * i);
  }
  w1 += "]";
  b1 += "]";
  return "[[tansig, " + w1 + ", " + b1 + "], [purelin, [[1, -1, 1, -1, 1, -1, 1, -1, 1, -1]], [0.5]]]";
}

TEST(NnAlloc, ScansDoNotAllocate) {
  for (const char* type : {"nn.mlp", "nn.nnpc", "nn.linear_precomp"}) {
    const bool lp = std::string(type) == "nn.linear_precomp";
    testing::BlockHarness h(type, lp ? std::vector<std::pair<std::string, std::string>>{
                                           {"k1_f", "1"}, {"k2_f", "1"}, {"vo_f", "6"}, {"k1_n", "1"}, {"k2_n", "1"},
                                           {"vo_n", "4"}}
                                     : std::vector<std::pair<std::string, std::string>>{{"net", net_3_10_1()}});
    ASSERT_TRUE(h.ok()) << h.errors();
    const Block& b = h.block();
    std::vector<std::vector<double>> ins, outs;
    for (const auto& p : b.inputs()) ins.emplace_back(static_cast<std::size_t>(p.size), 0.1);
    for (const auto& p : b.outputs()) outs.emplace_back(static_cast<std::size_t>(p.size), 0.0);
    std::vector<std::span<const double>> in(ins.begin(), ins.end());
    std::vector<std::span<double>> out(outs.begin(), outs.end());
    std::vector<double> work(static_cast<std::size_t>(b.work_reals())), x(static_cast<std::size_t>(b.state_reals()));
    std::vector<std::uint64_t> w(static_cast<std::size_t>(b.state_words()));
    b.initialize(State{x, w});
    long long allocs = 0;
    {
      testing::CountAllocations count;
      for (int k = 0; k < 1000; ++k) {
        ins.back()[0] = 0.001 * k;
        ScanInfo si{k, 0.001 * k, 0.001};
        EXPECT_EQ(b.output(si, In(in), ConstState{x, w}, Out(out), work), BlockStatus::Ok);
        b.update(si, In(in), State{x, w});
      }
      allocs = count.count();
    }
    EXPECT_EQ(allocs, 0) << type;
  }
}

}  // namespace
}  // namespace plcrt
