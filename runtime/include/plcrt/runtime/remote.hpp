#pragma once
// Remote commands to a running diagram (they arrive over DDS, dds/): set a tunable parameter,
// force or unforce a signal, acknowledge a fault. Each is validated against what the station
// allows (only the parameters it lists as writable and the signals it lists as forcible; the
// rest is read-only), rate limited per client, applied through the executor's lock-free paths
// (ParamStager's staged swap, Executor::post), answered with accepted or refused and why, and
// written as an audit line. A reload (online change) is the caller's: it runs the same steps as
// SIGHUP.
//
// Threading: one RemoteGate per running executor, used from the service thread only.
#include <map>
#include <string>
#include <vector>

#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/tuning.hpp"

namespace plcrt {

enum class RemoteKind { Set, Force, Unforce, Ack, Reload };
const char* remote_kind_name(RemoteKind k);

struct RemoteCommand {
  std::string client;   // who: user@host:pid
  RemoteKind kind = RemoteKind::Set;
  std::string target;   // block.param (Set), signal or signal[i] (Force, Unforce)
  std::string value;    // diagram syntax (Set), a number with an optional unit (Force)
};

struct RemoteOutcome {
  bool accepted = false;
  std::string reason;   // why it was refused, or what will happen
  std::string old_value, new_value;
};

struct RemotePolicy {
  std::vector<std::string> writable;  // block.param
  std::vector<std::string> forcible;  // signal names
  double rate_limit = 20;             // commands per second and client (a burst of as many)
};

class RemoteGate {
 public:
  // Checks the policy against the diagram; each error names the entry (index into writable or
  // forcible) and what is wrong with it. Empty when the policy fits.
  struct PolicyError {
    bool writable = true;  // else forcible
    std::size_t index = 0;
    std::string message;
  };
  static std::vector<PolicyError> check(const RemotePolicy& p, const Diagram& d);

  explicit RemoteGate(RemotePolicy p) : p_(std::move(p)) {}

  // Validates and applies one command; `now_s` is the service thread's monotonic time, for the
  // rate limit. Set, Force, Unforce and Ack take effect at the next scan boundary.
  RemoteOutcome handle(const RemoteCommand& c, Executor& ex, ParamStager& stager, double now_s);
  // Counts `c` against its client's rate; false (and the refusal) when over the limit. handle()
  // calls it; a caller handling Reload itself calls it first.
  bool admit(const RemoteCommand& c, double now_s, RemoteOutcome& refused);

  // "audit: <client> set ax1/pid.kp 1.2 -> 1.5: accepted" (or "refused: <reason>").
  static std::string audit_line(const RemoteCommand& c, const RemoteOutcome& o);

 private:
  struct Bucket {
    double tokens = 0, last = 0;
  };
  RemotePolicy p_;
  std::map<std::string, Bucket> buckets_;
  std::map<std::pair<int, int>, double> forced_;  // what this gate forced: (signal, element) -> value
};

}  // namespace plcrt
