#include "plcrt/runtime/io_host.hpp"

#include <algorithm>

namespace plcrt {

bool same_params(const ParamSet& a, const ParamSet& b) {
  if (a.values().size() != b.values().size() || a.base_dir != b.base_dir) return false;
  auto ia = a.values().begin();
  auto ib = b.values().begin();
  for (; ia != a.values().end(); ++ia, ++ib) {
    if (ia->first != ib->first || ia->second.str() != ib->second.str()) return false;
  }
  return true;
}

IoHost::~IoHost() {
  // A host that goes away (normal exit or an exception unwinding) leaves the machine safe.
  ScanInfo si;
  finalize(si);
}

IoHost::Entry* IoHost::entry(const std::string& name) {
  for (auto& e : entries_) if (e.name == name) return &e;
  return nullptr;
}
const IoHost::Entry* IoHost::entry(const std::string& name) const {
  for (const auto& e : entries_) if (e.name == name) return &e;
  return nullptr;
}

void IoHost::rebuild_emergency_list() {
  auto list = std::make_unique<EmergencyList>();
  list->n = entries_.size();
  list->m = std::make_unique<IoModule*[]>(entries_.size() + 1);
  for (std::size_t i = 0; i < entries_.size(); ++i) list->m[i] = entries_[i].module.get();
  emergency_.store(list.get());  // one pointer: a reader sees a whole list, old or new
  lists_.push_back(std::move(list));
}

bool IoHost::attach(const Diagram& d, Diagnostics& diag) {
  std::vector<Entry> fresh;
  std::vector<std::size_t> replace;  // index into entries_ for each fresh entry, or npos
  for (const auto& decl : d.modules()) {
    Entry* have = entry(decl.name);
    if (have && have->type == decl.type && same_params(have->params, decl.params)) continue;
    if (!decl.type_info) {
      diag.error(decl.mark, "I/O module '" + decl.name + "' (" + decl.type + "): no module type to build it from");
      return false;
    }
    Diagnostics local;
    std::unique_ptr<IoModule> m;
    try {
      m = decl.type_info->factory(decl.params, decl.context, local);
    } catch (const std::exception& ex) {
      local.error(decl.mark, "I/O module '" + decl.name + "' (" + decl.type + "): could not be built: " + ex.what());
      m.reset();
    }
    diag.append(local);
    if (!m || local.has_errors()) return false;
    // The channels must be those the diagram was wired against.
    if (m->channels().size() != decl.channels.size()) {
      diag.error(decl.mark, "I/O module '" + decl.name + "': built with " + std::to_string(m->channels().size()) +
                                " channels, the diagram was compiled against " + std::to_string(decl.channels.size()));
      return false;
    }
    for (std::size_t c = 0; c < decl.channels.size(); ++c) {
      const auto& a = m->channels()[c];
      const auto& b = decl.channels[c];
      if (a.name != b.name || a.dir != b.dir || a.size != b.size) {
        diag.error(decl.mark, "I/O module '" + decl.name + "': channel '" + a.name + "' differs from the compiled '" + b.name + "'");
        return false;
      }
    }
    fresh.push_back({decl.name, decl.type, decl.params, std::move(m), ModuleState::Unconfigured});
    replace.push_back(have ? static_cast<std::size_t>(have - entries_.data()) : static_cast<std::size_t>(-1));
  }
  ScanInfo si;
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    if (replace[i] != static_cast<std::size_t>(-1)) {
      Entry& old = entries_[replace[i]];
      if (old.state == ModuleState::Active) {
        old.module->write_safe(si);
        old.module->deactivate();
      }
      if (old.state != ModuleState::Unconfigured && old.state != ModuleState::Finalized) old.module->cleanup();
      retired_.push_back(std::move(old.module));
      old = std::move(fresh[i]);
    } else {
      entries_.push_back(std::move(fresh[i]));
    }
  }
  rebuild_emergency_list();
  return true;
}

std::vector<IoModule*> IoHost::bind(const Diagram& d) const {
  std::vector<IoModule*> out;
  out.reserve(d.modules().size());
  for (const auto& decl : d.modules()) {
    const Entry* e = entry(decl.name);
    out.push_back(e ? e->module.get() : nullptr);
  }
  return out;
}

bool IoHost::configure(Diagnostics& diag) {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    Entry& e = entries_[i];
    if (e.state != ModuleState::Unconfigured && e.state != ModuleState::Finalized) continue;
    if (!e.module->configure(diag)) {
      e.state = ModuleState::Error;
      // Rollback: the modules configured before this one are cleaned up, last first.
      for (std::size_t j = i; j-- > 0;) {
        if (entries_[j].state == ModuleState::Inactive) {
          entries_[j].module->cleanup();
          entries_[j].state = ModuleState::Unconfigured;
        }
      }
      return false;
    }
    e.state = ModuleState::Inactive;
  }
  return true;
}

bool IoHost::activate(Diagnostics& diag) {
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    Entry& e = entries_[i];
    if (e.state == ModuleState::Active) continue;
    if (e.state != ModuleState::Inactive) {
      diag.error({}, "I/O module '" + e.name + "' cannot be activated from state " + module_state_name(e.state));
      return false;
    }
    if (!e.module->activate(diag)) {
      e.state = ModuleState::Error;
      ScanInfo si;
      for (std::size_t j = i; j-- > 0;) {
        if (entries_[j].state == ModuleState::Active) {
          entries_[j].module->write_safe(si);
          entries_[j].module->deactivate();
          entries_[j].state = ModuleState::Inactive;
        }
      }
      return false;
    }
    e.state = ModuleState::Active;
  }
  return true;
}

void IoHost::stop(const ScanInfo& si) {
  for (std::size_t j = entries_.size(); j-- > 0;) {
    Entry& e = entries_[j];
    if (e.state == ModuleState::Active || e.state == ModuleState::Error) {
      e.module->write_safe(si);
      if (e.state == ModuleState::Active) e.module->deactivate();
      e.state = e.state == ModuleState::Error ? ModuleState::Error : ModuleState::Inactive;
    }
  }
}

void IoHost::finalize(const ScanInfo& si) {
  stop(si);
  for (std::size_t j = entries_.size(); j-- > 0;) {
    Entry& e = entries_[j];
    if (e.state == ModuleState::Inactive || e.state == ModuleState::Error) e.module->cleanup();
    e.state = ModuleState::Finalized;
  }
}

void IoHost::drop_unused(const Diagram& d, const ScanInfo& si) {
  std::vector<Entry> keep;
  for (auto& e : entries_) {
    if (d.find_module(e.name) >= 0) {
      keep.push_back(std::move(e));
      continue;
    }
    if (e.state == ModuleState::Active || e.state == ModuleState::Error) {
      e.module->write_safe(si);
      if (e.state == ModuleState::Active) e.module->deactivate();
    }
    if (e.state != ModuleState::Unconfigured && e.state != ModuleState::Finalized) e.module->cleanup();
    retired_.push_back(std::move(e.module));
  }
  entries_ = std::move(keep);
  rebuild_emergency_list();
}

void IoHost::mark_error(const std::string& name) {
  if (Entry* e = entry(name)) e->state = ModuleState::Error;
}

void IoHost::emergency_safe_all() noexcept {
  const EmergencyList* list = emergency_.load();
  for (std::size_t i = 0; list && i < list->n; ++i) list->m[i]->emergency_safe();
}

IoModule* IoHost::find(const std::string& name) const {
  const Entry* e = entry(name);
  return e ? e->module.get() : nullptr;
}

ModuleState IoHost::state(const std::string& name) const {
  const Entry* e = entry(name);
  return e ? e->state : ModuleState::Finalized;
}

std::vector<std::string> IoHost::names() const {
  std::vector<std::string> n;
  for (const auto& e : entries_) n.push_back(e.name);
  return n;
}

}  // namespace plcrt
