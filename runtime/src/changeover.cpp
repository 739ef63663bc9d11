#include "plcrt/runtime/changeover.hpp"

#include <unordered_map>

#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"

namespace plcrt {
namespace {

std::string elements_text(const std::vector<StateElement>& els) {
  std::string s;
  for (const auto& e : els) s += (s.empty() ? "" : ", ") + e.name + (e.word ? "(words)" : "") + "[" + std::to_string(e.size) + "]";
  return "{" + s + "}";
}

bool same_elements(const std::vector<StateElement>& a, const std::vector<StateElement>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].name != b[i].name || a[i].size != b[i].size || a[i].word != b[i].word) return false;
  return true;
}

std::string list_text(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 8; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > 8) s += ", ... " + std::to_string(v.size() - 8) + " more";
  return s;
}

}  // namespace

StateDiff diff_diagrams(const Diagram& from, const Diagram& to) {
  StateDiff d;
  for (const auto& nb : to.blocks()) {
    if (nb.module >= 0) continue;  // a module's port block: its values come from the module
    const int ob_i = from.find_block(nb.name);
    if (ob_i < 0 || from.blocks()[static_cast<std::size_t>(ob_i)].module >= 0) {
      d.added.push_back(nb.name);
      continue;
    }
    const auto& ob = from.blocks()[static_cast<std::size_t>(ob_i)];
    if (ob.type != nb.type) {
      d.reinitialised.push_back(nb.name);
      d.reasons.push_back(nb.name + ": was a " + ob.type + ", is a " + nb.type);
      continue;
    }
    const auto& oe = ob.block->state_elements();
    const auto& ne = nb.block->state_elements();
    if (!same_elements(oe, ne)) {
      d.reinitialised.push_back(nb.name);
      d.reasons.push_back(nb.name + ": state was " + elements_text(oe) + ", is " + elements_text(ne));
      continue;
    }
    d.carried.push_back(nb.name);
    if (nb.block->state_reals() > 0) d.reals.push_back({ob.state_real_offset, nb.state_real_offset, nb.block->state_reals()});
    if (nb.block->state_words() > 0) d.words.push_back({ob.state_word_offset, nb.state_word_offset, nb.block->state_words()});
    // Its outputs keep their values (a slow task's block runs again only on its own tick).
    for (std::size_t p = 0; p < nb.output_signal.size(); ++p) {
      const auto& ns = to.signals()[static_cast<std::size_t>(nb.output_signal[p])];
      const int op = ob.block->output_index(nb.block->outputs()[p].name);
      if (op < 0) continue;
      const auto& os = from.signals()[static_cast<std::size_t>(ob.output_signal[static_cast<std::size_t>(op)])];
      if (os.size == ns.size) d.signals.push_back({os.offset, ns.offset, ns.size});
    }
  }
  for (const auto& ob : from.blocks()) {
    if (ob.module >= 0) continue;
    const int nb = to.find_block(ob.name);
    if (nb < 0 || to.blocks()[static_cast<std::size_t>(nb)].module >= 0) d.removed.push_back(ob.name);
  }
  for (std::size_t t = 0; t < to.tasks().size(); ++t)
    for (std::size_t u = 0; u < from.tasks().size(); ++u)
      if (from.tasks()[u].name == to.tasks()[t].name && from.tasks()[u].divisor == to.tasks()[t].divisor)
        d.tasks.emplace_back(static_cast<int>(u), static_cast<int>(t));
  for (const auto& nm : to.modules()) {
    const int om = from.find_module(nm.name);
    if (om < 0) {
      d.module_changes.push_back("module '" + nm.name + "' (" + nm.type + ") is added");
      continue;
    }
    const auto& o = from.modules()[static_cast<std::size_t>(om)];
    if (o.type != nm.type) d.module_changes.push_back("module '" + nm.name + "' was a " + o.type + ", is a " + nm.type);
    else if (!same_params(o.params, nm.params)) d.module_changes.push_back("module '" + nm.name + "' (" + nm.type + ") has other parameters");
  }
  for (const auto& om : from.modules())
    if (to.find_module(om.name) < 0) d.module_changes.push_back("module '" + om.name + "' (" + om.type + ") is removed");
  d.modules_changed = !d.module_changes.empty();
  // Blocks carried in the same order sit side by side in both arenas (both laid out in
  // execution order): one copy for each run of them keeps the swap's scan-thread cost down.
  auto coalesce = [](std::vector<StateDiff::Copy>& v) {
    std::vector<StateDiff::Copy> out;
    for (const auto& c : v) {
      if (!out.empty() && out.back().from + out.back().n == c.from && out.back().to + out.back().n == c.to) out.back().n += c.n;
      else out.push_back(c);
    }
    v = std::move(out);
  };
  coalesce(d.reals);
  coalesce(d.words);
  coalesce(d.signals);
  return d;
}

std::string summarize(const StateDiff& d) {
  auto part = [](const char* what, const std::vector<std::string>& v) {
    return std::string(what) + " " + std::to_string(v.size()) + (v.empty() ? "" : " (" + list_text(v) + ")");
  };
  return part("carried", d.carried) + ", " + part("re-initialised", d.reinitialised) + ", " + part("added", d.added) + ", " +
         part("removed", d.removed);
}

bool prepare_change(const Diagram& from, const Diagram& to, IoHost& host, PreparedChange& out, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  if (from.base_period() != to.base_period())
    diag.error({}, "online change: the base period changes from " + std::to_string(from.base_period()) + " s to " +
                       std::to_string(to.base_period()) + " s; a new period needs a restart");
  for (const auto& nm : to.modules()) {
    const int om = from.find_module(nm.name);
    if (om < 0) continue;
    const auto& o = from.modules()[static_cast<std::size_t>(om)];
    if (o.type != nm.type || !same_params(o.params, nm.params))
    {
      std::string what = o.type != nm.type ? "changes type from " + o.type + " to " + nm.type : "changes its parameters";
      if (o.type == nm.type && o.params.base_dir != nm.params.base_dir)
        what += " (the new diagram is in another folder, '" + nm.params.base_dir + "' instead of '" + o.params.base_dir +
                "', where its relative paths may name other files)";
      diag.error(nm.mark, "online change: I/O module '" + nm.name + "' " + what +
                              "; a running device is not replaced online, this needs a restart");
    }
  }
  if (diag.error_count() != before) return false;
  // Only the added modules are new to the host; attach keeps the others as they are.
  if (!host.attach(to, diag) || !host.configure(diag) || !host.activate(diag)) return false;
  for (const auto& nm : to.modules())
    if (from.find_module(nm.name) < 0) host.find(nm.name)->reset();  // a new module starts as a first run does
  out.diff = diff_diagrams(from, to);
  out.ex = std::make_unique<Executor>(to, host, Executor::KeepModules{});
  return true;
}

}  // namespace plcrt
