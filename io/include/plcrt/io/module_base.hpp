#pragma once
// ModuleBase: what every plcrt I/O module has in common, on top of IoModule.
//
// - Health. Every module has an input channel `health` with 1 + N elements: element 0 is the
//   module's health (the worst of its channels), element 1 + i is the health of channel i in
//   declaration order (the `health` channel itself excluded; `plcrt modules` lists the order).
//   Values are the Health enum as numbers: 0 ok, 1 stale, 2 out of range, 3 open wire, 4 lost,
//   so a diagram can compare them (`health > 0` = something is wrong). Published by read().
// - Safe values. Every output channel declares one (ChannelSpec::safe_value), overridable by a
//   parameter `safe_<channel>` when the module type declares it (safe_param()).
// - Fault policy (`fault_policy: hold | safe | fault`), applied per output element whenever the
//   diagram's value is not finite or the module marked the channel's device faulty
//   (mark_device_fault()): hold keeps the last good value (the safe value before the first),
//   safe drives the safe value, fault drives the safe value and asks the executor to fault the
//   diagram (fault_requested(), latched until reset()). A non-finite value never reaches the
//   device model: apply() only sees the sanitised command image cmd().
// - write_safe() (diagram faulted) drives every output's safe value; so does write() once the
//   watchdog or a crash handler called emergency_safe() (latched until reset()).
// - read()/write() return Ok, Degraded (some channel not Ok) or Failed (some channel Lost).
// Derived classes implement sample() (fill the input channels at the start of a scan) and
// apply() (act on the command image at the end of a scan); both run on the scan path.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

enum class FaultPolicy : unsigned char { Hold, Safe, Fault };

class ModuleBase : public IoModule {
 public:
  // fault_policy; append to a module type's own params.
  static std::vector<ParamSpec> common_params(const std::string& default_policy = "safe");
  // A `safe_<channel>` parameter with the channel's unit and default.
  static ParamSpec safe_param(const std::string& channel, const std::string& unit, const std::string& def);

  IoStatus read(const ScanInfo& si) final;
  IoStatus write(const ScanInfo& si) final;
  IoStatus write_safe(const ScanInfo& si) final;
  bool fault_requested() const final { return fault_; }
  const char* fault_reason() const final { return reason_; }
  void reset() final;

  FaultPolicy policy() const { return policy_; }
  Health channel_health(int ch) const { return health_[static_cast<std::size_t>(ch)]; }
  int health_channel() const { return health_ch_; }

 protected:
  ModuleBase(std::string name, const ParamSet& p, const IoContext& ctx, Diagnostics& d);
  int add_in(const std::string& name, int size, const std::string& unit, const std::string& doc);
  int add_out(const std::string& name, int size, const std::string& unit, const std::string& doc, double safe);
  // Call once after the last add_in/add_out: adds `health`, reads `safe_<channel>` overrides
  // from p when present, allocates the command images.
  void finish_channels(const ParamSet& p);

  virtual void sample(const ScanInfo& si) = 0;
  virtual void apply(const ScanInfo& si) = 0;
  virtual void on_reset() {}

  // Sanitised command of output channel ch, element e (valid in apply()).
  double cmd(int ch, int e = 0) const { return cmd_[static_cast<std::size_t>(off_[static_cast<std::size_t>(ch)] + e)]; }
  double safe_value(int ch, int e = 0) const { return safe_[static_cast<std::size_t>(off_[static_cast<std::size_t>(ch)] + e)]; }
  // True inside apply() when the values are the safe values because the diagram is faulted or
  // the watchdog latched an emergency (write_safe()), not the diagram's commands.
  bool applying_safe() const { return applying_safe_; }
  // Input channel ch's arena slot (write in sample()).
  std::span<double> in(int ch) { return slot(ch); }
  // Health of a channel for this scan (inputs: set in sample(); outputs: set in apply(), merged
  // with the non-finite check). Cleared to the device fault state at every read()/write().
  void set_health(int ch, Health h);
  // A persistent device fault on an output channel (lost device, open wire): the policy acts on
  // it at every write until cleared with Health::Ok.
  void mark_device_fault(int ch, Health h) { device_fault_[static_cast<std::size_t>(ch)] = h; }
  // A device fault that no output channel carries (a lost encoder): with fault_policy: fault
  // the executor faults the diagram, with `why` (copied; latched until reset()). Scan path.
  void request_module_fault(const char* why);

 private:
  void request_fault(int ch, const char* why);
  FaultPolicy policy_ = FaultPolicy::Safe;
  int health_ch_ = -1;
  std::vector<int> off_;            // per channel: offset into the command images (outputs)
  std::vector<double> cmd_, last_good_, safe_;
  std::vector<Health> health_, device_fault_;
  bool fault_ = false;
  bool applying_safe_ = false;
  char reason_[192] = {0};
};

}  // namespace plcrt
