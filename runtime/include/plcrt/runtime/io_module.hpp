#pragma once
// I/O modules: DAQ cards, valves, the plant emulator, later the CANopen and DDS backends.
//
// In a diagram a module is written like a block (in the `io:` section): its *output channels*
// (towards the machine) are wired with `in:` from diagram signals, and its *input channels*
// (from the machine) are read by blocks as `module.channel`. The compiler gives every module a
// port block with no direct feedthrough, so the arena holds the channel values like any other
// signal, and a loop through the machine is never an algebraic loop.
//
// Ownership: a compiled diagram only declares its modules (ModuleDecl: type, parameters,
// channels). The IoHost owns the module instances, drives their lifecycle and keeps them alive
// across diagram swaps. Each module owns its process image, one slot per channel: the executor
// copies input channels image -> arena after read() and output channels arena -> image before
// write(), at the scan boundaries. A module whose device is served by a driver thread
// double-buffers behind that image; the scan thread only ever sees the image.
//
// The executor calls read() for every module at the start of a scan (inputs latched before any
// block runs) and write() at its end; write_safe() instead of write() while the diagram is
// faulted, which must drive every output to its declared safe value. A module must never pass
// a non-finite value to a device: write() falls back to the safe value and reports the
// channel's health. Constructing a module never opens a device (configure() does), so `check`,
// `graph` and `inspect` can build modules to learn their channels without touching hardware.
#include <atomic>
#include <cstdint>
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

// What read()/write() report on the scan path (never an exception): Degraded = the exchange
// happened but some channel is not Ok (its health says which); Failed = the device did not
// answer this scan (values are the last good ones, channels Stale or Lost).
enum class IoStatus : unsigned char { Ok = 0, Degraded, Failed };
const char* io_status_name(IoStatus s);

// The host-driven lifecycle (as ros2_control's hardware components):
//   Unconfigured --configure--> Inactive --activate--> Active --deactivate--> Inactive
//   any --error--> Error;  Inactive|Error --cleanup--> Finalized
enum class ModuleState : unsigned char { Unconfigured = 0, Inactive, Active, Error, Finalized };
const char* module_state_name(ModuleState s);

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

  // Lifecycle, off the scan path, driven by the IoHost; report problems into diag and return
  // false. configure: open the device and check it; activate: start the cyclic exchange;
  // deactivate: stop it (the host has written the safe values just before); cleanup: close.
  virtual bool configure(Diagnostics& diag) { (void)diag; return true; }
  virtual bool activate(Diagnostics& diag) { (void)diag; return true; }
  virtual void deactivate() {}
  virtual void cleanup() {}
  // Scan path: no allocation, no exceptions, no clock reads (time comes in `si`).
  virtual IoStatus read(const ScanInfo& si) = 0;
  virtual IoStatus write(const ScanInfo& si) = 0;
  virtual IoStatus write_safe(const ScanInfo& si) = 0;
  // Called from the watchdog thread or a crash handler while the scan thread may be stuck in
  // the middle of a scan: drive the outputs to their safe values by a path that does not race
  // with the scan (async-signal-safe: no allocation, no lock). The default latches a flag that
  // makes every later write() a write_safe(); a module with a device of its own (a CANopen
  // node) also sends the safe values over its own handle.
  virtual void emergency_safe() noexcept { emergency_.store(true, std::memory_order_relaxed); }
  bool emergency() const { return emergency_.load(std::memory_order_relaxed); }
  // A module may ask for the diagram to fault (a lost device with policy "fault").
  virtual bool fault_requested() const { return false; }
  virtual const char* fault_reason() const { return ""; }
  // What the module derived at configuration (for `plcrt inspect`).
  virtual std::vector<std::pair<std::string, std::string>> derived() const { return {}; }
  // What `plcrt check` prints under a diagram's "ok", one line each: what an integrator should
  // see before running (a CAN bus's load at the scan rate).
  virtual std::vector<std::string> check_notes() const { return {}; }
  // What the module counted while running (frames, errors, lost devices), for the summary of
  // `sim` and `run`: the scan path only counts, this reports, off the scan thread, once.
  virtual std::vector<std::pair<std::string, std::string>> counters() const { return {}; }
  // Resets the module's own state to its initial condition (the executor's reset()).
  virtual void reset() {}

  // The process image: one slot of channels()[c].size values per channel. The executor fills
  // the output channels' slots before write() and takes the input channels' slots after read().
  std::span<double> image(int channel) {
    const auto c = static_cast<std::size_t>(channel);
    return {image_.data() + image_off_[c], static_cast<std::size_t>(channels_[c].size)};
  }
  std::span<const double> image(int channel) const {
    const auto c = static_cast<std::size_t>(channel);
    return {image_.data() + image_off_[c], static_cast<std::size_t>(channels_[c].size)};
  }

 protected:
  explicit IoModule(std::string name) : name_(std::move(name)) {}
  int add_channel(ChannelSpec c) {
    image_off_.push_back(image_.size());
    image_.resize(image_.size() + static_cast<std::size_t>(c.size > 0 ? c.size : 0), 0.0);
    channels_.push_back(std::move(c));
    return static_cast<int>(channels_.size()) - 1;
  }
  // In channels: write here in read(). Out channels: read here in write().
  std::span<double> slot(int channel) { return image(channel); }
  std::span<const double> slot(int channel) const { return image(channel); }
  void clear_emergency() { emergency_.store(false, std::memory_order_relaxed); }

 private:
  std::string name_;
  std::vector<ChannelSpec> channels_;
  std::vector<double> image_;
  std::vector<std::size_t> image_off_;
  std::atomic<bool> emergency_{false};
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
  // A type this build leaves out (an optional part built OFF): a diagram that uses it is told
  // why, not that the type does not exist.
  void add_missing(const std::string& name, std::string why) { missing_[name] = std::move(why); }
  const std::string* missing(const std::string& name) const {
    auto it = missing_.find(name);
    return it == missing_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::string, IoModuleType> types_;
  std::map<std::string, std::string> missing_;
};

std::unique_ptr<IoModule> build_example(const IoModuleType& t, double period, Diagnostics& diag,
                                        const std::string& base_dir = {});

}  // namespace plcrt
