#pragma once
// Builds a DiagramSpec in C++ (the YAML loader is not needed to test modules through the
// compiler and the executor) and compiles it against the standard registries.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/spec.hpp"

namespace plcrt::testing {

inline const IoRegistry& standard_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    register_standard_io(x);
    return x;
  }();
  return r;
}

class SpecBuilder {
 public:
  explicit SpecBuilder(double period = 0.001) { spec_.base_period = period; spec_.name = "test"; }
  // params as diagram text; inputs as {port, "block.port"}.
  SpecBuilder& block(const std::string& name, const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                     const std::vector<std::pair<std::string, std::string>>& inputs = {}) {
    spec_.blocks.push_back(make(name, type, params, inputs));
    return *this;
  }
  SpecBuilder& module(const std::string& name, const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                      const std::vector<std::pair<std::string, std::string>>& inputs = {}) {
    spec_.modules.push_back(make(name, type, params, inputs));
    return *this;
  }
  std::unique_ptr<Diagram> compile(Diagnostics& d) const {
    Compiler c(standard_registry(), &standard_io());
    return c.compile(spec_, d);
  }
  const DiagramSpec& spec() const { return spec_; }

 private:
  BlockSpec make(const std::string& name, const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                 const std::vector<std::pair<std::string, std::string>>& inputs) {
    BlockSpec b;
    b.name = name;
    b.type = type;
    b.mark = SourceMark{file_, ++line_, 1};
    b.type_mark = b.mark;
    for (const auto& [k, v] : params) {
      SourceMark m{file_, ++line_, 3};
      Node n;
      parse_flow(v, m, n);
      b.params.push_back({k, m, std::move(n)});
    }
    for (const auto& [port, src] : inputs) {
      InputSpec in;
      in.port = port;
      const auto dot = src.find('.');
      in.source.block = dot == std::string::npos ? src : src.substr(0, dot);
      in.source.port = dot == std::string::npos ? "" : src.substr(dot + 1);
      in.source.mark = SourceMark{file_, ++line_, 5};
      b.inputs.push_back(std::move(in));
    }
    b.base_dir = PLCRT_SOURCE_DIR;
    return b;
  }
  DiagramSpec spec_;
  std::shared_ptr<const std::string> file_ = std::make_shared<const std::string>("test.yaml");
  int line_ = 0;
};

// Value of `block.port` element e in the executor's arena.
inline double signal_value(const Executor& ex, const std::string& block, const std::string& port, int e = 0) {
  const Diagram& d = ex.diagram();
  for (std::size_t s = 0; s < d.signals().size(); ++s) {
    const auto& sig = d.signals()[s];
    if (sig.name == block + "." + port) return ex.value(static_cast<int>(s), e);
  }
  ADD_FAILURE() << "no signal " << block << "." << port;
  return 0.0;
}

}  // namespace plcrt::testing
