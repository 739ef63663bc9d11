#pragma once
// Distributed diagrams: I/O modules that carry signals between runtimes over DDS.
//
// - `dds.publish` sends its `values` channel (what the diagram wires to it) at the end of every
//   scan on the topic `plcrt_signal_<topic>`; the scan thread only copies the values into a
//   ring, a thread of the module writes them (a DDS write allocates and locks, which the scan
//   path must not). While its diagram is faulted it sends its safe values, flagged as such.
// - `dds.subscribe` reads the latest sample of a topic into its `values` channel at the start
//   of every scan. The reader requests a deadline (QoS): when no sample came within it, or the
//   publisher is gone, or it sends safe values, the channel is Stale (Lost before the first
//   sample once `startup_timeout` passed) and the module's fault policy decides: hold the last
//   values, use the `initial` values, or fault the diagram.
// - Secure mode: `security: DIR, identity: NAME` (as a station's dds: section) joins the
//   domain with DDS Security, so that only participants of the same CA exchange the samples.
// - Lockstep (`wait` > 0, for runs on the virtual clock only, as canopen.master's sync_wait): a
//   subscriber's scan k waits for the publisher's scan k - `lag`, so several `plcrt sim`
//   processes run as one deterministic controller whatever the machine's timing.
//
// docs/dds.md has the QoS and the reasons for them.
#include "plcrt/dds/link.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {
struct DdsSecurityFiles;
}

namespace plcrt::dds {

// Adds `dds.publish` and `dds.subscribe` to `r`.
void register_dds_modules(IoRegistry& r);

// The participant settings for the files of one identity (plcrt::dds_security_files).
Security security_of(const DdsSecurityFiles& f);

// The identity the modules that name none join with: a station's secure mode (`plcrt run` sets
// it before the modules are configured). Cyclone joins a domain in one process either secured
// or not, and refuses a participant without security beside one with it.
void set_default_module_security(const Security& s);

}  // namespace plcrt::dds
