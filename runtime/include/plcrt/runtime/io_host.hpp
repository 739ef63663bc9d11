#pragma once
// The IoHost owns the I/O module instances of a runtime, apart from any compiled diagram (as
// ros2_control's resource manager owns hardware components apart from controllers). A diagram
// declares modules (ModuleDecl); attach() instantiates what is missing and keeps what is already
// there with the same name, type and parameters, so an online change rebinds modules by name
// instead of reopening devices. The host drives the lifecycle
//   unconfigured -> inactive -> active -> (error) -> finalized
// with ordered rollback: when a module fails to configure or activate, the ones before it are
// taken back in reverse order. Every stop, error and destruction writes the safe values first,
// then deactivates.
//
// Threading: lifecycle calls are made from one non-real-time thread; emergency_safe_all() may be
// called from any thread or a signal handler (it only calls IoModule::emergency_safe()).
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

class IoHost {
 public:
  IoHost() = default;
  IoHost(const IoHost&) = delete;
  IoHost& operator=(const IoHost&) = delete;
  ~IoHost();

  // Instantiates the diagram's modules that the host does not have yet (a module of the same
  // name but another type or other parameters is replaced). Returns false with diagnostics when
  // a module cannot be built; the host is then unchanged.
  bool attach(const Diagram& d, Diagnostics& diag);
  // The module instances for d.modules(), in declaration order (attach() first).
  std::vector<IoModule*> bind(const Diagram& d) const;

  // attach(), configure() and activate() in one: the modules of `d` ready to scan.
  bool bring_up(const Diagram& d, Diagnostics& diag) { return attach(d, diag) && configure(diag) && activate(diag); }
  // Lifecycle of every module, in declaration order; rollback in reverse on failure.
  bool configure(Diagnostics& diag);
  bool activate(Diagnostics& diag);
  // Safe values written (write_safe with `si`), then deactivate, in reverse order. Idempotent.
  void stop(const ScanInfo& si);
  // stop(), then cleanup of every module; the host keeps the instances (state Finalized).
  void finalize(const ScanInfo& si);
  // Modules not declared by `d` are stopped, finalized and dropped (after an online change).
  void drop_unused(const Diagram& d, const ScanInfo& si);
  // Marks a module's state Error (its fault latched by the executor or a driver).
  void mark_error(const std::string& name);

  // Watchdog and crash path: every module's emergency_safe(). Async-signal-safe.
  void emergency_safe_all() noexcept;

  IoModule* find(const std::string& name) const;
  ModuleState state(const std::string& name) const;
  std::size_t size() const { return entries_.size(); }
  std::vector<std::string> names() const;

 private:
  struct Entry {
    std::string name, type;
    ParamSet params;
    std::unique_ptr<IoModule> module;
    ModuleState state = ModuleState::Unconfigured;
  };
  Entry* entry(const std::string& name);
  const Entry* entry(const std::string& name) const;
  std::vector<Entry> entries_;
  // A fixed copy of the module pointers for emergency_safe_all(), which may run on the watchdog
  // thread or in a signal handler while attach() or drop_unused() run: the list is published
  // with one atomic store, and neither an old list nor a replaced module is freed before the
  // host itself (online changes are rare; what they retire is a few objects).
  struct EmergencyList {
    std::size_t n = 0;
    std::unique_ptr<IoModule*[]> m;
  };
  std::atomic<const EmergencyList*> emergency_{nullptr};
  std::vector<std::unique_ptr<EmergencyList>> lists_;
  std::vector<std::unique_ptr<IoModule>> retired_;
  void rebuild_emergency_list();
};

// Same parameters (the values as the diagram wrote them, in diagram syntax).
bool same_params(const ParamSet& a, const ParamSet& b);

}  // namespace plcrt
