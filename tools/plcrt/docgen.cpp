// The block and module reference, generated from the registries (`plcrt blocks`, README).
#include <sstream>

#include "common.hpp"

namespace plcrt::cli {
namespace {

std::string md_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += " ";
    else o += c;
  }
  return o;
}

std::string example_text(const std::vector<std::pair<std::string, std::string>>& ex) {
  std::string s = "{";
  for (std::size_t i = 0; i < ex.size(); ++i) s += (i ? ", " : "") + ex[i].first + ": " + ex[i].second;
  return s + "}";
}

void params_table(std::ostringstream& os, const std::vector<ParamSpec>& params, bool md) {
  if (params.empty()) {
    os << (md ? "No parameters.\n\n" : "  parameters: none\n");
    return;
  }
  if (md) os << "| parameter | kind | unit | default | tunable | description |\n|---|---|---|---|---|---|\n";
  else os << "  parameters:\n";
  for (const auto& p : params) {
    std::string kind = param_kind_name(p.kind);
    if (p.kind == ParamKind::Enum) kind += " (" + [&] {
      std::string c;
      for (std::size_t i = 0; i < p.choices.size(); ++i) c += (i ? "|" : "") + p.choices[i];
      return c;
    }() + ")";
    std::string bounds;
    if (p.min) bounds += (p.min_exclusive ? " > " : " >= ") + ParamValue{.kind = ParamKind::Real, .real = *p.min}.str();
    if (p.max) bounds += " <= " + ParamValue{.kind = ParamKind::Real, .real = *p.max}.str();
    std::string unit = (p.kind == ParamKind::Real || p.kind == ParamKind::Vector || p.kind == ParamKind::Matrix) ? p.unit : "";
    std::string def = p.default_text ? *p.default_text : "required";
    if (md) {
      os << "| `" << p.name << "` | " << md_escape(kind) << " | " << (unit.empty() || unit == "1" ? "-" : unit) << " | "
         << (p.default_text ? "`" + md_escape(def) + "`" : "required") << " | " << (p.tunable ? "yes" : "no") << " | "
         << md_escape(p.doc + bounds) << " |\n";
    } else {
      os << "    " << p.name << " (" << kind << (unit.empty() || unit == "1" ? "" : ", " + unit) << ", "
         << (p.default_text ? "default " + def : "required") << (p.tunable ? ", tunable" : "") << "): " << p.doc << bounds << "\n";
    }
  }
  if (md) os << "\n";
}

template <class PortList>
void ports_table(std::ostringstream& os, const char* what, const PortList& ports, bool md) {
  if (md) {
    if (ports.empty()) return;
    os << "| " << what << " | size | unit | description |\n|---|---|---|---|\n";
    for (const auto& p : ports)
      os << "| `" << p.name << "` | " << p.size << " | " << (p.unit.empty() ? "-" : p.unit) << " | " << md_escape(p.doc) << " |\n";
    os << "\n";
  } else {
    os << "  " << what << ":";
    if (ports.empty()) os << " none";
    os << "\n";
    for (const auto& p : ports)
      os << "    " << p.name << " [" << p.size << "]" << (p.unit.empty() ? "" : " " + p.unit) << (p.doc.empty() ? "" : ": " + p.doc) << "\n";
  }
}

}  // namespace

std::string block_reference(const Registry& reg, const std::string& only, bool md) {
  std::ostringstream os;
  std::string category;
  for (const auto& name : reg.names()) {
    if (!only.empty() && name != only) continue;
    const BlockType& t = *reg.find(name);
    if (md && only.empty() && t.category != category) {
      category = t.category;
      os << "### " << category << "\n\n";
    }
    if (md) {
      os << "#### `" << t.name << "`\n\n" << t.summary << "\n\n";
      if (!t.doc.empty()) os << t.doc << "\n\n";
      if (!t.reference.empty() && t.reference != "-") os << "Reference: " << t.reference << "\n\n";
    } else {
      os << t.name << ": " << t.summary << "\n";
      if (!t.doc.empty()) os << "  " << t.doc << "\n";
      if (!t.reference.empty() && t.reference != "-") os << "  reference: " << t.reference << "\n";
    }
    params_table(os, t.params, md);
    Diagnostics diag;
    auto b = build_example(t, 0.001, diag, PLCRT_SOURCE_DIR_FOR_DOCS);
    if (b) {
      if (md) os << "Ports of the example `" << example_text(t.example) << "` (sizes follow the parameters):\n\n";
      else os << "  example: " << example_text(t.example) << "\n";
      std::vector<PortSpec> in = b->inputs(), out = b->outputs();
      ports_table(os, "input", in, md);
      ports_table(os, "output", out, md);
      bool feed = false;
      for (std::size_t i = 0; i < in.size(); ++i) feed = feed || b->any_feedthrough(static_cast<int>(i));
      std::string facts = std::string("direct feedthrough: ") + (feed ? "yes" : "no") +
                          ", state: " + std::to_string(b->state_reals()) + " reals + " + std::to_string(b->state_words()) + " words";
      os << (md ? facts + ".\n\n" : "  " + facts + "\n");
    } else {
      os << (md ? "The example does not build: " : "  example does not build: ") << diag.str() << "\n";
    }
    if (!md) os << "\n";
  }
  return os.str();
}

std::string module_reference(const IoRegistry& reg, const std::string& only, bool md) {
  std::ostringstream os;
  for (const auto& name : reg.names()) {
    if (!only.empty() && name != only) continue;
    const IoModuleType& t = *reg.find(name);
    if (md) {
      os << "#### `" << t.name << "`\n\n" << t.summary << "\n\n";
      if (!t.doc.empty()) os << t.doc << "\n\n";
      if (!t.reference.empty() && t.reference != "-") os << "Sources: " << t.reference << "\n\n";
    } else {
      os << t.name << ": " << t.summary << "\n";
      if (!t.doc.empty()) os << "  " << t.doc << "\n";
      if (!t.reference.empty()) os << "  sources: " << t.reference << "\n";
    }
    params_table(os, t.params, md);
    Diagnostics diag;
    auto m = build_example(t, 0.001, diag, PLCRT_SOURCE_DIR_FOR_DOCS);
    if (m) {
      std::vector<PortSpec> in, out;
      for (const auto& c : m->channels()) {
        PortSpec p{c.name, c.size, c.unit, c.doc + (c.dir == Direction::Output ? " (safe value " + ParamValue{.kind = ParamKind::Real, .real = c.safe_value}.str() + ")" : "")};
        (c.dir == Direction::Output ? out : in).push_back(p);
      }
      ports_table(os, "output channel (wired with in:)", out, md);
      ports_table(os, "input channel (read as module.channel)", in, md);
    } else {
      os << "example does not build: " << diag.str() << "\n";
    }
    if (!md) os << "\n";
  }
  return os.str();
}

}  // namespace plcrt::cli
