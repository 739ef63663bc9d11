#pragma once
// I/O modules: DAQ cards, valves, the plant emulator, later the CANopen and DDS backends.
//
// In a diagram a module is written like a block (in the `io:` section): its *output channels*
// (towards the machine) are wired with `in:` from diagram signals, and its *input channels*
// (from the machine) are read by blocks as `module.channel`. The compiler gives every module a
// port block with no direct feedthrough, so the arena holds the channel values like any other
// signal, and a loop through the machine is never an algebraic loop.
//
// The executor calls read() for every module at the start of a scan (inputs latched into the
// arena before any block runs) and write() at its end (outputs taken from the arena after every
// block ran); write_safe() instead of write() while the diagram is faulted, which must drive
// every output to its declared safe value. A module must never pass a non-finite value to a
// device: write() falls back to the safe value and reports the channel's health.
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/block.hpp"
#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/param.hpp"

namespace plcrt {

enum class Health : unsigned char { Ok = 0, Stale, OutOfRange, OpenWire, Lost };
const char* health_name(Health h);

enum class Direction : unsigned char { Input, Output };  // Input: machine -> diagram; Output: diagram -> machine

struct ChannelSpec {
  std::string name;
  Direction dir = Direction::Input;
  int size = 1;
  std::string unit;
  std::string doc;
  double safe_value = 0.0;  // Out channels: what write_safe() drives
  // In channels only: emulator ground truth (true_* channels: the plant's real state, which no
  // sensor of the real machine delivers). For metrics and displays; the compiler refuses a
  // diagram in which one reaches an output channel (a controller that would not exist on the
  // machine).
  bool ground_truth = false;
};

class IoModule {
 public:
  virtual ~IoModule() = default;
  IoModule(const IoModule&) = delete;
  IoModule& operator=(const IoModule&) = delete;

  const std::string& name() const { return name_; }
  const std::vector<ChannelSpec>& channels() const { return channels_; }
  int channel_index(const std::string& n) const;

  // Lifecycle, off the scan path; report problems into diag and return false.
  virtual bool configure(Diagnostics& diag) { (void)diag; return true; }
  virtual bool activate(Diagnostics& diag) { (void)diag; return true; }
  virtual void deactivate() {}
  // Scan path: no allocation, no exceptions, no clock reads (time comes in `si`).
  virtual void read(const ScanInfo& si) = 0;
  virtual void write(const ScanInfo& si) = 0;
  virtual void write_safe(const ScanInfo& si) = 0;
  // A module may ask for the diagram to fault (a lost device with policy "fault").
  virtual bool fault_requested() const { return false; }
  virtual const char* fault_reason() const { return ""; }
  // What the module derived at configuration (for `plcrt inspect`).
  virtual std::vector<std::pair<std::string, std::string>> derived() const { return {}; }
  // Resets the module's own state to its initial condition (the executor's reset()).
  virtual void reset() {}

  // Where each channel lives in the signal arena; set by the executor before the first scan.
  void bind(int channel, std::span<double> slot) { slots_.at(static_cast<std::size_t>(channel)) = slot; }

 protected:
  explicit IoModule(std::string name) : name_(std::move(name)) {}
  int add_channel(ChannelSpec c) {
    channels_.push_back(std::move(c));
    slots_.emplace_back();
    return static_cast<int>(channels_.size()) - 1;
  }
  // In channels: write here in read(). Out channels: read here in write().
  std::span<double> slot(int channel) const { return slots_[static_cast<std::size_t>(channel)]; }

 private:
  std::string name_;
  std::vector<ChannelSpec> channels_;
  std::vector<std::span<double>> slots_;
};

struct IoContext {
  std::string instance;
  SourceMark mark;
  double base_period = 0;
  std::string base_dir;
};

using IoFactory = std::function<std::unique_ptr<IoModule>(const ParamSet&, const IoContext&, Diagnostics&)>;

struct IoModuleType {
  std::string name;       // "ni.9263", "emulator.ph_ldr"
  std::string summary;
  std::string doc;
  std::string reference;  // datasheet / model source
  std::vector<ParamSpec> params;
  std::vector<std::pair<std::string, std::string>> example;
  IoFactory factory;
};

class IoRegistry {
 public:
  void add(IoModuleType t);  // throws std::logic_error on duplicates
  const IoModuleType* find(const std::string& name) const;
  std::vector<std::string> names() const;
  std::size_t size() const { return types_.size(); }

 private:
  std::map<std::string, IoModuleType> types_;
};

std::unique_ptr<IoModule> build_example(const IoModuleType& t, double period, Diagnostics& diag,
                                        const std::string& base_dir = {});

}  // namespace plcrt
