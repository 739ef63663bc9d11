// Graphviz DOT of a compiled diagram: one record node per block with its ports, one edge per
// connection, sub-diagram instances as clusters, I/O modules drawn apart.
#include <map>
#include <sstream>

#include "common.hpp"

namespace plcrt::cli {
namespace {

std::string id(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

// Record labels: the record escapes (\{ etc.) must reach Graphviz as written, so only quotes are
// escaped for the DOT string.
std::string label_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string esc_record(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (std::string("{}|<>\" ").find(c) != std::string::npos) o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

bool shows_param(const std::vector<std::string>& show, const std::string& block, const std::string& param) {
  for (const auto& w : show) {
    if (w == param || w == block + "." + param) return true;
  }
  return false;
}

std::string diagram_dot(const Diagram& d, const std::vector<std::string>& show_params) {
  std::ostringstream os;
  os << "digraph " << id(d.name()) << " {\n  rankdir=LR;\n  node [shape=record, fontname=\"Helvetica\", fontsize=10];\n"
     << "  edge [fontname=\"Helvetica\", fontsize=8];\n";
  // Group blocks by subsystem prefix ("ax1/pid" -> cluster "ax1").
  std::map<std::string, std::vector<int>> groups;
  for (std::size_t b = 0; b < d.blocks().size(); ++b) {
    const auto& n = d.blocks()[b].name;
    auto slash = n.rfind('/');
    groups[slash == std::string::npos ? "" : n.substr(0, slash)].push_back(static_cast<int>(b));
  }
  std::map<int, int> order_pos;
  for (std::size_t i = 0; i < d.order().size(); ++i) order_pos[d.order()[i]] = static_cast<int>(i);
  int cluster = 0;
  for (const auto& [g, members] : groups) {
    if (!g.empty()) os << "  subgraph cluster_" << cluster++ << " {\n    label=" << id(g) << "; style=rounded; color=gray;\n";
    for (int b : members) {
      const auto& cb = d.blocks()[static_cast<std::size_t>(b)];
      std::string ins, outs;
      for (std::size_t i = 0; i < cb.block->inputs().size(); ++i)
        ins += (i ? "|" : "") + std::string("<i") + std::to_string(i) + "> " + esc_record(cb.block->inputs()[i].name);
      for (std::size_t i = 0; i < cb.block->outputs().size(); ++i)
        outs += (i ? "|" : "") + std::string("<o") + std::to_string(i) + "> " + esc_record(cb.block->outputs()[i].name);
      // Execution position 1-based, as `plcrt inspect` numbers it.
      std::string values;
      for (const auto& [k, v] : cb.params.values())
        if (shows_param(show_params, cb.name, k)) values += "\\n" + esc_record(k.str() + " = " + v.str());
      std::string label = "{" + (ins.empty() ? std::string() : "{" + ins + "}|") + esc_record(cb.name) + "\\n" +
                          esc_record(cb.type) + "\\n#" + std::to_string(order_pos[b] + 1) + values +
                          (outs.empty() ? std::string() : "|{" + outs + "}") + "}";
      os << (g.empty() ? "  " : "    ") << id(cb.name) << " [label=" << label_str(label);
      if (cb.module >= 0) os << ", style=filled, fillcolor=\"#ffe9b3\"";
      os << "];\n";
    }
    if (!g.empty()) os << "  }\n";
  }
  for (const auto& cb : d.blocks()) {
    for (std::size_t i = 0; i < cb.input_signal.size(); ++i) {
      const auto& si = d.signals()[static_cast<std::size_t>(cb.input_signal[i])];
      const auto& src = d.blocks()[static_cast<std::size_t>(si.block)];
      os << "  " << id(src.name) << ":o" << si.port << " -> " << id(cb.name) << ":i" << i;
      if (si.size > 1) os << " [label=\"" << si.size << "\", penwidth=2]";
      os << ";\n";
    }
  }
  os << "}\n";
  return os.str();
}

}  // namespace plcrt::cli
