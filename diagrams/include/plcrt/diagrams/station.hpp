#pragma once
// A station file (`*.station.yaml`) is what `plcrt run` runs on a machine: which diagram, how
// its I/O is bound on this machine (a module of the diagram replaced by another type, e.g. the
// in-process emulator by a CANopen node, without touching the blocks), parameter overrides,
// the real-time settings, and where statistics and traces go. Strict like the diagram format:
// unknown keys, wrong kinds and unknown modules are errors at file:line:col.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"
#include "plcrt/runtime/spec.hpp"

namespace plcrt {

// DDS Security (docs/dds.md, "Secure mode"): the files of one identity in a folder that
// tools/dds_certs.sh made. The one definition of that layout, for the station's check, `plcrt
// run` and the clients' --security DIR --identity NAME.
struct DdsSecurityFiles {
  std::string dir, identity;
  std::string identity_ca;     // DIR/identity_ca.pem: the CA that signs every identity
  std::string permissions_ca;  // DIR/permissions_ca.pem: the CA that signs the documents
  std::string governance;      // DIR/governance.p7s: what the domain protects (signed)
  std::string certificate;     // DIR/NAME/identity.pem: CN=NAME, signed by the identity CA
  std::string private_key;     // DIR/NAME/identity.key
  std::string permissions;     // DIR/NAME/permissions.p7s: NAME's grant (signed)
};
DdsSecurityFiles dds_security_files(const std::string& dir, const std::string& identity);
// The files of `f` that are not there, each as "the <what> <path>"; empty when all are. `identity`
// true: those of the identity (its folder); false: those of the folder (CAs, governance).
std::vector<std::string> missing_dds_security_files(const DdsSecurityFiles& f, bool identity);
// True for a name tools/dds_certs.sh takes: letters, digits, '_', '-', '.', not starting with
// '_', '-' or '.' (it becomes a certificate subject CN=NAME and a folder).
bool is_dds_identity_name(const std::string& name);

struct StationSpec {
  std::string path;
  std::string name;                // `station:`; default: the file name without .station.yaml
  std::string diagram;             // path of the diagram, resolved against the station's folder
  SourceMark diagram_mark;
  std::vector<std::pair<std::string, Node>> sets;  // `set:` block.param -> value
  struct ModuleBinding {
    std::string module;            // the diagram's module name
    SourceMark mark;
    Node spec;                     // `type:` and parameters
  };
  std::vector<ModuleBinding> io;
  struct Realtime {
    std::optional<int> priority, cpu, fault_after, watchdog_periods;
    std::optional<bool> lock_memory, require_rt;
    std::optional<std::string> overrun;
  } realtime;
  std::optional<std::string> stats_file;  // resolved against the station's folder
  std::optional<double> stats_every;      // [s]
  std::optional<std::string> retain_file;  // `retain: {file:, period:}`, resolved against the station's folder
  std::optional<double> retain_period;    // [s]
  std::optional<std::string> trace_file;
  std::vector<std::string> trace_signals;
  int trace_decimate = 1;
  // `dds:` (docs/dds.md): the runtime on a DDS domain, watched and commanded by `plcrt monitor`,
  // `set`, `force`, `ack`, `reload`, `record`. Only the parameters under `writable:` and the
  // signals under `forcible:` may be written remotely; everything else is read-only.
  struct Named {
    std::string name;
    SourceMark mark;
  };
  struct Dds {
    bool enabled = false;
    int domain = 0;
    std::vector<Named> telemetry;    // signals published, in order
    int decimate = 10;               // a snapshot every n-th scan
    int batch = 10;                  // snapshots per telemetry sample
    std::vector<Named> writable;     // block.param
    std::vector<Named> forcible;     // signal names
    double rate_limit = 20;          // commands per second and client
    // `security: DIR` and `identity: NAME` (DIR resolved against the station's folder): the
    // secure mode; every file checked to be there when the station is loaded.
    std::optional<DdsSecurityFiles> security;
    SourceMark mark;
  } dds;
};

// True when `path` names a station file (ends in .station.yaml).
bool is_station_file(const std::string& path);
bool load_station(const std::string& path, StationSpec& out, Diagnostics& diag);
// Rebinds the diagram's modules as the station says (type and parameters; the wiring stays the
// diagram's). Every binding must name a module of the diagram.
bool apply_station_io(const StationSpec& st, DiagramSpec& spec, Diagnostics& diag);

}  // namespace plcrt
