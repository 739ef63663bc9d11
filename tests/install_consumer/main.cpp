// Builds a two-block diagram with the installed libraries and runs it.
#include <cstdio>
#include <memory>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"

int main() {
  plcrt::Registry reg;
  plcrt::register_standard_blocks(reg);
  plcrt::DiagramSpec s;
  auto f = std::make_shared<const std::string>("consumer");
  plcrt::SourceMark m{f, 1, 1};
  plcrt::BlockSpec c;
  c.name = "c";
  c.type = "math.constant";
  c.mark = m;
  c.params.push_back({"value", m, plcrt::Node::scalar("2", m)});
  plcrt::BlockSpec g;
  g.name = "g";
  g.type = "math.gain";
  g.mark = m;
  g.params.push_back({"k", m, plcrt::Node::scalar("3", m)});
  g.inputs.push_back({"u", -1, plcrt::PortRef{"c", "y", m}});
  s.blocks = {c, g};
  plcrt::Diagnostics diag;
  auto d = plcrt::Compiler(reg).compile(s, diag);
  if (!d) {
    std::fputs(diag.str().c_str(), stderr);
    return 1;
  }
  plcrt::Executor ex(*d);
  ex.scan();
  const double y = ex.value(d->blocks()[1].output_signal[0]);
  std::printf("g.y = %g\n", y);
  return y == 6.0 ? 0 : 1;
}
