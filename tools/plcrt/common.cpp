#include "common.hpp"

#include <ostream>

#include "plcrt/io/standard.hpp"

namespace plcrt::cli {

const IoRegistry& standard_io() {
  static const IoRegistry r = [] {
    IoRegistry x;
    register_standard_io(x);
    return x;
  }();
  return r;
}

void print_diagnostics(Env& env, const Diagnostics& diag) {
  if (!diag.items().empty()) env.err << diag.str();
}

std::unique_ptr<Diagram> load_and_compile(Env& env, const std::string& path, const std::vector<std::string>& sets,
                                          DiagramDoc& doc) {
  Diagnostics diag;
  std::unique_ptr<Diagram> d;
  if (load_diagram(path, env.registry, doc, diag)) {
    std::vector<std::pair<std::string, Node>> ov;
    int i = 0;
    for (const auto& s : sets) {
      // Every message about an override names the argument it came from, not a line of the
      // diagram: "--set #2 (pid.kp=x)". Long arguments are cut so a message stays one line.
      std::string shown = s.size() > 60 ? s.substr(0, 57) + "..." : s;
      auto file = std::make_shared<const std::string>("--set #" + std::to_string(++i) + " (" + shown + ")");
      std::pair<std::string, Node> o;
      if (parse_override(s, SourceMark{file, 0, 0}, o, diag)) ov.push_back(std::move(o));
    }
    if (!diag.has_errors() && apply_overrides(doc.spec, ov, diag)) d = build_diagram(doc, env.registry, &standard_io(), diag);
  }
  print_diagnostics(env, diag);
  if (!d || diag.has_errors()) {
    env.err << path << ": " << diag.error_count() << " error" << (diag.error_count() == 1 ? "" : "s") << "\n";
    env.exit_code = 2;
    return nullptr;
  }
  return d;
}

}  // namespace plcrt::cli
