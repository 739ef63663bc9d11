#pragma once
// plcrt on a DDS domain (Cyclone DDS, C API). A running station publishes its directory (what
// signals and parameters it has, what may be written remotely), telemetry batches from the
// observer ring, statistics and its fault state, and answers commands; `plcrt monitor`, `set`,
// `force`, `unforce`, `ack`, `reload` and `record` are the clients. The wire types are in
// dds/idl/plcrt.idl (compiled by idlc at build time); this header keeps them, and dds.h, out of
// the code that uses it. docs/dds.md has the topics and the QoS of each.
//
// The network configuration is Cyclone's own: CYCLONEDDS_URI (an XML file or fragment; the tests
// use loopback only, no multicast, peers 127.0.0.1). The secure mode (Security below) adds DDS
// Security to the participant and leaves that configuration as it is.
//
// Threading: each endpoint is used from one thread (the service thread of `plcrt run`, or a
// client's main thread). Nothing here runs on a scan thread.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace plcrt::dds {

struct DirectoryInfo {
  std::string station, diagram;
  int generation = 0;
  double period = 0;
  int decimate = 1;
  std::vector<std::string> telemetry;  // the columns of TelemetryBatch::values
  struct Signal {
    std::string name;
    int width = 1;
    bool forcible = false;
  };
  std::vector<Signal> signals;
  struct Param {
    std::string name, value;
    bool tunable = false, writable = false;
  };
  std::vector<Param> params;
};

struct TelemetryBatch {
  std::string station;
  std::uint64_t seq = 0;           // 1, 2, ... per runtime: a gap is a lost sample
  int generation = 0;
  int count = 0;                   // snapshots
  std::vector<std::int64_t> tick;  // count
  std::vector<double> t;           // count
  std::vector<double> values;      // count x columns, row-major
  std::uint64_t dropped = 0;
};

struct Quantiles {
  double min_ns = 0, p50_ns = 0, p99_ns = 0, p999_ns = 0, max_ns = 0, mean_ns = 0;
};
struct StatsInfo {
  std::string station;
  std::uint64_t scans = 0, overruns = 0, skipped_deadlines = 0;
  Quantiles latency, scan;
};

struct FaultInfo {
  std::string station;
  bool active = false;
  std::uint64_t count = 0;
  std::int64_t tick = 0;
  std::string message;
};

enum class CommandKind { Set, Force, Unforce, Ack, Reload };
struct CommandMsg {
  std::string station, client;
  std::uint64_t id = 0;
  CommandKind kind = CommandKind::Set;
  std::string target, value;
};
struct ReplyMsg {
  std::string station, client;
  std::uint64_t id = 0;
  bool accepted = false;
  std::string reason, old_value, new_value;
};

// DDS Security (OMG DDS-SECURITY 1.1) for one participant: the files of one identity, as
// tools/dds_certs.sh makes them (docs/dds.md, "Secure mode"; plcrt::dds_security_files maps a
// folder and an identity name onto them). Empty, the default: no security. With it, the
// participant authenticates every remote one against the identity CA (DDS:Auth:PKI-DH, 9.3),
// checks the remote permissions against the governance (DDS:Access:Permissions, 9.4) and
// encrypts what the governance says (DDS:Crypto:AES-GCM-GMAC, 9.5); a participant without a
// certificate of the same CA, or without a grant signed by the same permissions CA, is never
// matched, so it sees no topic of ours and cannot write one.
struct Security {
  std::string identity;                                         // the name, for messages
  std::string identity_ca, identity_certificate, private_key;  // PEM files (authentication)
  std::string permissions_ca;                                   // PEM file (access control)
  std::string governance, permissions;                          // S/MIME signed XML documents
  bool enabled() const { return !identity_certificate.empty(); }
};

// A participant and the topics, with the QoS of each topic. Throws std::runtime_error with
// Cyclone's reason when the domain cannot be joined.
class Domain {
 public:
  explicit Domain(int domain_id, const Security& security = {});
  ~Domain();
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The runtime's side: publishes, takes the commands addressed to its station, replies.
class RuntimeEndpoint {
 public:
  // `wake_signal` (0 = none): raised at the process when a command arrives, so that a service
  // thread waiting in sigtimedwait handles it at once.
  RuntimeEndpoint(int domain_id, std::string station, int wake_signal = 0, const Security& security = {});
  ~RuntimeEndpoint();
  const std::string& station() const { return station_; }
  void publish(const DirectoryInfo& d);
  void publish(const TelemetryBatch& t);
  void publish(const StatsInfo& s);
  void publish(const FaultInfo& f);
  // Commands for this station that arrived since the last call (others' are dropped).
  std::vector<CommandMsg> take_commands();
  void reply(const ReplyMsg& r);
  // Clients whose command writers are matched (for the log).
  int matched_clients() const;

  struct Ends;  // the entities (link.cpp)

 private:
  std::string station_;
  std::unique_ptr<Domain> dom_;
  std::unique_ptr<Ends> e_;
};

// A client's side: finds a station, sends commands and waits for their replies, reads telemetry,
// statistics and faults.
class ClientEndpoint {
 public:
  ClientEndpoint(int domain_id, std::string client_name, const Security& security = {});
  ~ClientEndpoint();
  const std::string& client() const { return client_; }
  // The station's directory (transient-local: there as soon as the runtime is discovered);
  // false after `timeout_s` without it. An empty station takes the only one on the domain
  // (false, with the names, when there are several).
  bool find(std::string& station, DirectoryInfo& out, double timeout_s, std::string& error);
  // Sends a command and waits for its reply; false with `error` after `timeout_s`.
  bool request(CommandMsg cmd, ReplyMsg& reply, double timeout_s, std::string& error);
  // The next telemetry batch of `station` within `timeout_s`.
  bool next_telemetry(const std::string& station, TelemetryBatch& out, double timeout_s);
  // The latest statistics and fault state seen for `station` (false when none came yet).
  bool latest_stats(const std::string& station, StatsInfo& out);
  bool latest_fault(const std::string& station, FaultInfo& out);

  struct Ends;  // the entities and what they received (link.cpp)

 private:
  std::string client_;
  std::unique_ptr<Domain> dom_;
  std::unique_ptr<Ends> e_;
  std::uint64_t next_id_ = 1;
};

}  // namespace plcrt::dds
