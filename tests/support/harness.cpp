#include "harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "plcrt/blocks/standard.hpp"
#include "env.hpp"
#include "common.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/diagrams/loader.hpp"

namespace plcrt::testing {

const Registry& standard_registry() {
  static const Registry r = [] {
    Registry x;
    register_standard_blocks(x);
    return x;
  }();
  return r;
}

static std::unique_ptr<Block> build(const Registry& reg, const std::string& type,
                                    const std::vector<std::pair<std::string, std::string>>& params, double dt,
                                    Diagnostics& diag, const BlockType** type_out = nullptr, ParamSet* params_out = nullptr) {
  const BlockType* bt = reg.find(type);
  if (!bt) {
    diag.error({}, "unknown block type '" + type + "'");
    return nullptr;
  }
  auto file = std::make_shared<const std::string>("<test>");
  std::vector<Node::Entry> given;
  int line = 1;
  for (const auto& [k, v] : params) {
    SourceMark m{file, line++, 1};
    Node n;
    if (!parse_flow(v, m, n)) {
      diag.error(m, "malformed test parameter text '" + v + "'");
      return nullptr;
    }
    given.push_back({k, m, n});
  }
  ParamSet ps;
  ps.base_dir = PLCRT_SOURCE_DIR;
  SourceMark bm{file, 0, 0};
  if (!build_params(bt->params, given, bm, "block 'b' (" + type + ")", ps, diag)) return nullptr;
  BlockContext ctx{"b", bm, dt, dt};
  auto b = bt->factory(ps, ctx, diag);
  if (diag.has_errors()) return nullptr;
  if (type_out) *type_out = bt;
  if (params_out) *params_out = ps;
  return b;
}

BlockHarness::BlockHarness(const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                           double dt, const Registry& reg)
    : dt_(dt) {
  Diagnostics diag;
  block_ = build(reg, type, params, dt, diag, &type_, &params_);
  errors_ = diag.str();
  if (!block_) return;
  for (const auto& p : block_->inputs()) ins_.emplace_back(static_cast<std::size_t>(p.size), 0.0);
  for (const auto& p : block_->outputs()) outs_.emplace_back(static_cast<std::size_t>(p.size), 0.0);
  xs_.assign(static_cast<std::size_t>(block_->state_reals()), 0.0);
  xw_.assign(static_cast<std::size_t>(block_->state_words()), 0);
  work_.assign(static_cast<std::size_t>(block_->work_reals()), 0.0);
  reset();
}

bool BlockHarness::tune(const std::string& name, const std::string& value_text, std::string* reason) {
  auto file = std::make_shared<const std::string>("<tune>");
  SourceMark m{file, 1, 1};
  Node n;
  std::string why;
  if (!parse_flow(value_text, m, n)) why = "malformed value text '" + value_text + "'";
  std::unique_ptr<Block> nb;
  ParamSet next;
  if (why.empty()) {
    BlockContext ctx{"b", SourceMark{file, 0, 0}, dt_, dt_};
    nb = rebuild_block(*type_, params_, ctx, *block_, name, n, next, why);
  }
  if (!nb) {
    if (reason) *reason = why;
    return false;
  }
  block_ = std::move(nb);  // the state (xs_, xw_) stays: as the executor's swap
  params_ = std::move(next);
  return true;
}

void BlockHarness::reset() {
  k_ = 0;
  block_->initialize(State{xs_, xw_});
}

void BlockHarness::set_input(int port, std::vector<double> v) { ins_.at(static_cast<std::size_t>(port)) = std::move(v); }

BlockStatus BlockHarness::output_only() {
  std::vector<std::span<const double>> in;
  for (auto& v : ins_) in.emplace_back(v);
  std::vector<std::span<double>> out;
  for (auto& v : outs_) out.emplace_back(v);
  ScanInfo si{k_, static_cast<double>(k_) * dt_, dt_};
  return block_->output(si, In(in), ConstState{xs_, xw_}, Out(out), work_);
}

BlockStatus BlockHarness::step() {
  BlockStatus s = output_only();
  std::vector<std::span<const double>> in;
  for (auto& v : ins_) in.emplace_back(v);
  std::vector<std::span<const double>> out;
  for (auto& v : outs_) out.emplace_back(v);
  ScanInfo si{k_, static_cast<double>(k_) * dt_, dt_};
  block_->update_with_outputs(si, In(in), In(out), State{xs_, xw_});
  ++k_;
  return s;
}

std::string build_errors(const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                         double dt) {
  Diagnostics diag;
  auto b = build(standard_registry(), type, params, dt, diag);
  return diag.str();
}

void io_read(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf) {
  m.read(si);
  for (std::size_t c = 0; c < m.channels().size(); ++c) {
    if (m.channels()[c].dir != Direction::Input) continue;
    const auto img = m.image(static_cast<int>(c));
    std::copy(img.begin(), img.end(), buf[c].begin());
  }
}

void io_write(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf) {
  for (std::size_t c = 0; c < m.channels().size(); ++c) {
    if (m.channels()[c].dir != Direction::Output) continue;
    auto img = m.image(static_cast<int>(c));
    std::copy(buf[c].begin(), buf[c].end(), img.begin());
  }
  m.write(si);
}

std::unique_ptr<Diagram> compile_yaml(const std::string& yaml, Diagnostics& diag, const std::string& name) {
  Node root;
  DiagramDoc doc;
  if (!read_yaml_text(yaml, name, root, diag)) return nullptr;
  if (!load_diagram_node(root, name, standard_registry(), doc, diag)) return nullptr;
  return build_diagram(doc, standard_registry(), &plcrt::cli::standard_io(), diag);
}

std::unique_ptr<Diagram> compile_yaml(const std::string& yaml) {
  Diagnostics diag;
  auto d = compile_yaml(yaml, diag);
  if (!d) ADD_FAILURE() << diag.str();
  return d;
}

CliRun cli(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = plcrt::cli::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

Rig::Rig(const Diagram& d) {
  Diagnostics diag;
  if (!host.bring_up(d, diag)) throw std::runtime_error("I/O modules did not start: " + diag.str());
  executor = std::make_unique<Executor>(d, host);
}

}  // namespace plcrt::testing
