#pragma once
// `plcrt run` on a DDS domain (the station's `dds:` section; docs/dds.md): the service thread
// publishes the directory, telemetry from its own snapshot ring, statistics and the fault state,
// and takes remote commands (RemoteGate: validated, rate limited, answered, audited). Nothing of
// it runs on the scan thread, which only pushes snapshots into the ring.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/diagrams/station.hpp"
#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/observer.hpp"
#include "plcrt/runtime/stats.hpp"

#if PLCRT_WITH_DDS
namespace plcrt::dds {
struct Security;
}
#endif

namespace plcrt::cli {

// Checks a station's `dds:` section against its compiled diagram, without joining a domain
// (`plcrt check` and `plcrt run`): every telemetry signal, writable parameter (tunable) and
// forcible signal must exist; errors at the station's file:line:col. `columns`, when given, gets
// the telemetry columns (a vector signal gives one per element, "sig[i]").
bool check_station_dds(const StationSpec& st, const Diagram& d, Diagnostics& diag, std::vector<std::string>* columns = nullptr);

// The signal a DDS delivery thread raises when a command arrives (taken by sigtimedwait).
int dds_wake_signal();

class RunDds {
 public:
  // Null when the station has no `dds:` section. Otherwise checks it against the diagram (names
  // of telemetry signals, writable parameters, forcible signals; errors at the station's
  // file:line:col into `diag`) and joins the domain; null with errors in `diag` when either
  // fails (or when this plcrt was built without DDS).
  static std::unique_ptr<RunDds> create(const StationSpec& st, const Diagram& d, Diagnostics& diag);
  ~RunDds();

  // The telemetry ring the scan thread pushes into, and its columns' offsets in a diagram (-1
  // for a column the diagram lacks, after an online change).
  SnapshotRing* ring();
  std::vector<int> offsets(const Diagram& d) const;

  // Service thread. A new generation (the first diagram, 1, or one an online change committed,
  // +1 each): publishes its directory and aims the commands at its executor.
  void attach(const Diagram& d, Executor& ex);
  struct Hooks {
    // A remote reload: runs the online change; returns false with the reason when refused.
    std::function<bool(const std::string& cause, std::string& why)> reload;
    std::function<void(const std::string&)> log;  // audit lines and DDS events
  };
  // Every service loop: telemetry out, commands in, statistics once a second.
  void poll(const ScanStats& stats, const Hooks& h);
  // A fault was logged (count: faults so far) or cleared.
  void fault(bool active, std::uint64_t count, std::int64_t tick, const std::string& message);
  // At the stop: the last telemetry out.
  void finish();

  struct Impl;

 private:
  explicit RunDds(std::unique_ptr<Impl> i);
  std::unique_ptr<Impl> impl_;
};

}  // namespace plcrt::cli
