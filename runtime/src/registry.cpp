#include "plcrt/runtime/registry.hpp"

#include <stdexcept>

#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

void Registry::add(BlockType t) {
  if (t.name.empty() || t.name.find('.') == std::string::npos)
    throw std::logic_error("block type name '" + t.name + "' must be namespaced, like 'math.gain'");
  if (!t.factory) throw std::logic_error("block type '" + t.name + "' has no factory");
  if (types_.count(t.name)) throw std::logic_error("block type '" + t.name + "' registered twice");
  for (std::size_t i = 0; i < t.params.size(); ++i)
    for (std::size_t j = i + 1; j < t.params.size(); ++j)
      if (t.params[i].name == t.params[j].name)
        throw std::logic_error("block type '" + t.name + "' declares parameter '" + t.params[i].name + "' twice");
  if (t.category.empty()) t.category = t.name.substr(0, t.name.find('.'));
  std::string name = t.name;
  types_.emplace(std::move(name), std::move(t));
}

const BlockType* Registry::find(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> n;
  n.reserve(types_.size());
  for (const auto& [k, v] : types_) n.push_back(k);
  return n;
}

void IoRegistry::add(IoModuleType t) {
  if (t.name.empty() || t.name.find('.') == std::string::npos)
    throw std::logic_error("I/O module type name '" + t.name + "' must be namespaced, like 'ni.9263'");
  if (!t.factory) throw std::logic_error("I/O module type '" + t.name + "' has no factory");
  if (types_.count(t.name)) throw std::logic_error("I/O module type '" + t.name + "' registered twice");
  std::string name = t.name;
  types_.emplace(std::move(name), std::move(t));
}

const IoModuleType* IoRegistry::find(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> IoRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& [k, v] : types_) n.push_back(k);
  return n;
}

int IoModule::channel_index(const std::string& n) const {
  for (std::size_t i = 0; i < channels_.size(); ++i) if (channels_[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {
bool example_params(const std::string& type, const std::vector<ParamSpec>& specs,
                    const std::vector<std::pair<std::string, std::string>>& example, const std::string& base_dir,
                    ParamSet& ps, Diagnostics& diag) {
  auto file = std::make_shared<const std::string>("<example of " + type + ">");
  std::vector<Node::Entry> given;
  int i = 0;
  for (const auto& [k, v] : example) {
    SourceMark m{file, 1, ++i};
    Node n;
    if (!parse_flow(v, m, n)) {
      diag.error(m, "example value of '" + k + "' is not valid flow text: '" + v + "'");
      return false;
    }
    given.push_back({k, m, std::move(n)});
  }
  ps.base_dir = base_dir;
  return build_params(specs, given, SourceMark{file, 1, 1}, "the example of " + type, ps, diag);
}
}  // namespace

std::unique_ptr<Block> build_example(const BlockType& t, double period, Diagnostics& diag, const std::string& base_dir) {
  ParamSet ps;
  if (!example_params(t.name, t.params, t.example, base_dir, ps, diag)) return nullptr;
  BlockContext ctx{"example", SourceMark{}, period, period};
  auto b = t.factory(ps, ctx, diag);
  if (diag.has_errors()) return nullptr;
  return b;
}

std::unique_ptr<IoModule> build_example(const IoModuleType& t, double period, Diagnostics& diag, const std::string& base_dir) {
  ParamSet ps;
  if (!example_params(t.name, t.params, t.example, base_dir, ps, diag)) return nullptr;
  IoContext ctx{"example", SourceMark{}, period, base_dir};
  auto m = t.factory(ps, ctx, diag);
  if (diag.has_errors()) return nullptr;
  return m;
}

const char* health_name(Health h) {
  switch (h) {
    case Health::Ok: return "ok";
    case Health::Stale: return "stale";
    case Health::OutOfRange: return "out of range";
    case Health::OpenWire: return "open wire";
    case Health::Lost: return "lost";
  }
  return "?";
}

const char* io_status_name(IoStatus s) {
  switch (s) {
    case IoStatus::Ok: return "ok";
    case IoStatus::Degraded: return "degraded";
    case IoStatus::Failed: return "failed";
  }
  return "?";
}

const char* module_state_name(ModuleState s) {
  switch (s) {
    case ModuleState::Unconfigured: return "unconfigured";
    case ModuleState::Inactive: return "inactive";
    case ModuleState::Active: return "active";
    case ModuleState::Error: return "error";
    case ModuleState::Finalized: return "finalized";
  }
  return "?";
}

}  // namespace plcrt
