#pragma once
// Test support: build one block from the registry with parameters written as diagram text, then
// step it by hand (output, then update), the way the executor does.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/block.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/registry.hpp"
#include "plcrt/runtime/tuning.hpp"

namespace plcrt::testing {

// The standard registry, built once per test process.
const Registry& standard_registry();

// A compiled diagram's modules brought up in an IoHost, and an executor over them: what `plcrt
// sim` does before its first scan. Throws std::runtime_error when a module cannot start.
// Drives a module by hand with one buffer per channel (what the executor's arena would hold):
// io_read runs read() and copies the input channels' images out, io_write copies the output
// channels in and runs write().
void io_read(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf);
void io_write(IoModule& m, const ScanInfo& si, std::vector<std::vector<double>>& buf);

// A diagram compiled from YAML text against the standard blocks and I/O modules; nullptr with the
// diagnostics in `diag` when it does not compile.
std::unique_ptr<Diagram> compile_yaml(const std::string& yaml, Diagnostics& diag, const std::string& name = "d.yaml");
// The same for a diagram that must compile: a failure of the calling test (with the
// diagnostics) when it does not.
std::unique_ptr<Diagram> compile_yaml(const std::string& yaml);

// The command line in-process (run_cli), its exit code and outputs.
struct CliRun {
  int code = 0;
  std::string out, err;
};
CliRun cli(const std::vector<std::string>& args);

struct Rig {
  explicit Rig(const Diagram& d);
  IoHost host;
  std::unique_ptr<Executor> executor;
  Executor& ex() { return *executor; }
};

class BlockHarness {
 public:
  BlockHarness(const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
               double dt = 0.001, const Registry& reg = standard_registry());
  bool ok() const { return block_ != nullptr; }
  const std::string& errors() const { return errors_; }
  Block& block() { return *block_; }

  void set_input(int port, std::vector<double> v);
  void set_input(int port, double v) { set_input(port, std::vector<double>{v}); }
  // One scan at tick k: outputs, then the state update; returns the output status.
  BlockStatus step();
  // Outputs only (no update), for checking feedthrough.
  BlockStatus output_only();
  const std::vector<double>& out(int port = 0) const { return outs_[static_cast<std::size_t>(port)]; }
  double y(int port = 0, int i = 0) const { return outs_[static_cast<std::size_t>(port)][static_cast<std::size_t>(i)]; }
  std::int64_t k() const { return k_; }
  double t() const { return static_cast<double>(k_) * dt_; }
  std::vector<double>& state() { return xs_; }
  // A tunable change as the runtime makes it (rebuild_block: validation, rebuild through the
  // factory, same layout), the state kept. False with the reason when refused; the block is
  // then unchanged.
  bool tune(const std::string& name, const std::string& value_text, std::string* reason = nullptr);
  void reset();

 private:
  double dt_;
  const BlockType* type_ = nullptr;
  ParamSet params_;
  std::unique_ptr<Block> block_;
  std::string errors_;
  std::vector<std::vector<double>> ins_, outs_;
  std::vector<double> xs_, work_;
  std::vector<std::uint64_t> xw_;
  std::int64_t k_ = 0;
};

// Builds a block and returns only the diagnostics text (for pinned error messages); empty when
// the block built.
std::string build_errors(const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                         double dt = 0.001);

}  // namespace plcrt::testing
