// `plcrt nn train` through run_cli: the weights file it writes is read back through the diagram
// loader (a Node tree, also via {include: ...}) by nn.mlp and nn.nnpc, which must reproduce the
// trainer's own outputs bit for bit and its reported RMSE; bad CSV files exit 2 with file:line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "env.hpp"
#include "harness.hpp"
#include "plcrt/blocks/math/lm_train.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt {
namespace {

namespace fs = std::filesystem;

struct Cli {
  int code;
  std::string out, err;
};

Cli cli(const std::vector<std::string>& args) {
  std::ostringstream o, e;
  const int c = cli::run_cli(args, o, e);
  return {c, o.str(), e.str()};
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("plcrt_nn_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// NNPC-like samples: temperature 24..28 degC (seed 000 §5), dTarget, d2Target -> a voltage.
struct Sample {
  double temp, d1, d2, v;
};
std::vector<Sample> write_samples(const fs::path& path, int n) {
  nn::SplitMix64 rng(2024);
  std::vector<Sample> s;
  std::ofstream f(path);
  f << "temperature,dtarget,d2target,v\n";
  for (int i = 0; i < n; ++i) {
    Sample x;
    x.temp = 24.0 + std::floor(rng.uniform(0, 5));  // one-degree steps
    x.d1 = rng.uniform(-0.002, 0.002);
    x.d2 = rng.uniform(-0.2, 0.2);
    x.v = 5.0 + 1.5 * std::tanh(800.0 * x.d1) + 0.05 * (x.temp - 26.0) + 0.8 * x.d2;
    char b[160];
    std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g,%.17g\n", x.temp, x.d1, x.d2, x.v);
    f << b;
    s.push_back(x);
  }
  return s;
}

// Builds a block of `type` whose `net` parameter is the given Node tree (as the diagram compiler
// would after reading the YAML).
std::unique_ptr<Block> build_with_tree(const std::string& type, const Node& net,
                                       const std::vector<std::pair<std::string, std::string>>& extra,
                                       Diagnostics& d) {
  const BlockType* bt = testing::standard_registry().find(type);
  if (!bt) return nullptr;
  std::vector<Node::Entry> given{{"net", net.mark(), net}};
  for (const auto& [k, v] : extra) {
    Node n;
    parse_flow(v, SourceMark{}, n);
    given.push_back({k, SourceMark{}, n});
  }
  ParamSet ps;
  SourceMark bm;
  if (!build_params(bt->params, given, bm, "block 'b' (" + type + ")", ps, d)) return nullptr;
  BlockContext ctx{"b", bm, 0.001, 0.001};
  return bt->factory(ps, ctx, d);
}

double run_once(const Block& b, const std::vector<std::vector<double>>& inputs) {
  std::vector<std::span<const double>> in;
  for (const auto& v : inputs) in.emplace_back(v);
  double y = 0.0;
  std::vector<std::span<double>> out{std::span<double>(&y, 1)};
  std::vector<double> work(static_cast<std::size_t>(b.work_reals()));
  std::vector<double> x(static_cast<std::size_t>(b.state_reals()));
  std::vector<std::uint64_t> w(static_cast<std::size_t>(b.state_words()));
  b.initialize(State{x, w});
  EXPECT_EQ(b.output(ScanInfo{}, In(in), ConstState{x, w}, Out(out), work), BlockStatus::Ok);
  return y;
}

double printed(const std::string& out, const std::string& label) {
  std::smatch m;
  const std::regex re(label + R"(:\s+([0-9.eE+-]+))");
  EXPECT_TRUE(std::regex_search(out, m, re)) << out;
  return m.size() > 1 ? std::stod(m[1].str()) : -1.0;
}

TEST(NnTrainCli, WeightsFileReproducesTheTrainerInTheBlocks) {
  const fs::path dir = temp_dir("train");
  const std::vector<Sample> samples = write_samples(dir / "data.csv", 300);
  const fs::path w = dir / "weights.yaml", pred = dir / "pred.csv";
  const Cli r = cli({"nn", "train", (dir / "data.csv").string(), "--layers", "3,10,1", "-o", w.string(),
                     "--predictions", pred.string(), "--seed", "7"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("samples: 150 train, 150 test (split 0.5, seed 7)"), std::string::npos) << r.out;
  const double rmse_train = printed(r.out, "RMSE train"), rmse_test = printed(r.out, "RMSE test");
  EXPECT_LT(rmse_test, 0.05) << r.out;  // targets span about 3.3..6.7 V
  EXPECT_LT(rmse_train, 0.05);

  Diagnostics d;
  Node net;
  ASSERT_TRUE(read_yaml_file(w.string(), net, d)) << d.str();
  auto mlp = build_with_tree("nn.mlp", net, {}, d);
  ASSERT_TRUE(mlp) << d.str();
  // Through {include: ...} as a diagram would write it.
  Node doc;
  ASSERT_TRUE(read_yaml_text("net: {include: " + w.string() + "}\n", (dir / "diagram.yaml").string(), doc, d))
      << d.str();
  auto nnpc = build_with_tree("nn.nnpc", *doc.find("net"), {{"source", "differences"}}, d);
  ASSERT_TRUE(nnpc) << d.str();

  // The predictions file is the trainer's own evaluation; the blocks must agree exactly.
  std::ifstream pf(pred);
  std::string line;
  std::getline(pf, line);
  EXPECT_EQ(line, "sample,set,y1");
  double sse = 0.0;
  int n_train = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_TRUE(std::getline(pf, line));
    std::stringstream ls(line);
    std::string idx, set, y;
    std::getline(ls, idx, ',');
    std::getline(ls, set, ',');
    std::getline(ls, y, ',');
    ASSERT_EQ(std::stoul(idx), i);
    const double expect = std::strtod(y.c_str(), nullptr);
    const Sample& s = samples[i];
    const double got = run_once(*mlp, {{s.temp, s.d1, s.d2}});
    ASSERT_EQ(got, expect) << "sample " << i;
    EXPECT_EQ(run_once(*nnpc, {{s.temp}, {s.d1}, {s.d2}}), std::clamp(expect, 0.0, 10.0));
    if (set == "train") {
      sse += (got - s.v) * (got - s.v);
      ++n_train;
    }
  }
  EXPECT_EQ(n_train, 150);
  EXPECT_NEAR(std::sqrt(sse / n_train), rmse_train, 1e-5 * rmse_train);

  // Reruns with the same seed write the same file, byte for byte; another seed does not.
  const Cli r2 = cli({"nn", "train", (dir / "data.csv").string(), "-o", (dir / "w2.yaml").string(), "--seed", "7"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(slurp(w), slurp(dir / "w2.yaml"));
  const Cli r3 = cli({"nn", "train", (dir / "data.csv").string(), "-o", (dir / "w3.yaml").string(), "--seed", "8"});
  ASSERT_EQ(r3.code, 0) << r3.err;
  EXPECT_NE(slurp(w), slurp(dir / "w3.yaml"));
}

TEST(NnTrainCli, MalformedCsvExitsTwoWithFileAndLine) {
  const std::string data = std::string(PLCRT_SOURCE_DIR) + "/tests/data/nn/";
  const fs::path dir = temp_dir("bad");
  const std::string out = (dir / "w.yaml").string();
  Cli r = cli({"nn", "train", data + "bad_number.csv", "--layers", "3,4,1", "-o", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_number.csv:4:4: error: CSV column 2: found '0.0x1'; expected a finite number"),
            std::string::npos)
      << r.err;
  r = cli({"nn", "train", data + "bad_columns.csv", "--layers", "3,4,1", "-o", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_columns.csv:3:1: error: found 3 columns; expected 4 (3 inputs then 1 targets, from "
                       "--layers)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("bad_columns.csv:5:1: error: found 5 columns"), std::string::npos) << r.err;
  r = cli({"nn", "train", data + "missing.csv", "-o", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  r = cli({"nn", "train", data + "bad_number.csv", "--layers", "3,x,1", "-o", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--layers: found 'x'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace plcrt
