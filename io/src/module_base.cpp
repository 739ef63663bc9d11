#include "plcrt/io/module_base.hpp"

#include <algorithm>
#include <cmath>

namespace plcrt {

std::vector<ParamSpec> ModuleBase::common_params(const std::string& default_policy) {
  return {enum_param("fault_policy", {"hold", "safe", "fault"},
                     "what an output does when the diagram's value is not finite or its device is faulty: "
                     "hold the last good value, drive the safe value, or drive the safe value and fault the diagram")
              .def(default_policy)};
}

ParamSpec ModuleBase::safe_param(const std::string& channel, const std::string& unit, const std::string& def) {
  return real_param("safe_" + channel, unit, "safe value of output channel '" + channel + "' (diagram faulted, or policy)")
      .def(def);
}

ModuleBase::ModuleBase(std::string name, const ParamSet& p, const IoContext& ctx, Diagnostics& d) : IoModule(std::move(name)) {
  (void)ctx;
  (void)d;
  if (p.has("fault_policy")) {
    const std::string& s = p.text("fault_policy");
    policy_ = s == "hold" ? FaultPolicy::Hold : s == "fault" ? FaultPolicy::Fault : FaultPolicy::Safe;
  }
}

int ModuleBase::add_in(const std::string& name, int size, const std::string& unit, const std::string& doc) {
  off_.push_back(-1);
  // The project's convention for emulator ground truth (docs/devices.md): input channels named
  // true_* carry the plant's real state, for metrics only.
  ChannelSpec c{name, Direction::Input, size, unit, doc, 0.0};
  c.ground_truth = name.rfind("true_", 0) == 0;
  return add_channel(c);
}

int ModuleBase::add_out(const std::string& name, int size, const std::string& unit, const std::string& doc, double safe) {
  off_.push_back(static_cast<int>(safe_.size()));
  for (int i = 0; i < size; ++i) safe_.push_back(safe);
  return add_channel({name, Direction::Output, size, unit, doc, safe});
}

void ModuleBase::finish_channels(const ParamSet& p) {
  const int n = static_cast<int>(channels().size());
  for (int c = 0; c < n; ++c) {
    const auto& ch = channels()[static_cast<std::size_t>(c)];
    if (ch.dir != Direction::Output) continue;
    const std::string key = "safe_" + ch.name;
    if (p.has(key)) {
      for (int e = 0; e < ch.size; ++e) safe_[static_cast<std::size_t>(off_[static_cast<std::size_t>(c)] + e)] = p.real(key);
    }
  }
  std::string order = "element 0: module; then";
  for (const auto& ch : channels()) order += " " + ch.name;
  health_ch_ = add_channel({"health", Direction::Input, 1 + n, "1",
                            "health codes (0 ok, 1 stale, 2 out of range, 3 open wire, 4 lost); " + order, 0.0});
  off_.push_back(-1);
  cmd_ = safe_;
  last_good_ = safe_;
  health_.assign(static_cast<std::size_t>(n + 1), Health::Ok);
  device_fault_.assign(static_cast<std::size_t>(n + 1), Health::Ok);
}

void ModuleBase::set_health(int ch, Health h) {
  auto& cur = health_[static_cast<std::size_t>(ch)];
  cur = std::max(cur, h);
}

void ModuleBase::request_fault(int ch, const char* why) {
  if (fault_) return;
  fault_ = true;
  std::snprintf(reason_, sizeof reason_, "output channel '%s': %s (fault_policy: fault)",
                channels()[static_cast<std::size_t>(ch)].name.c_str(), why);
}

void ModuleBase::request_module_fault(const char* why) {
  if (fault_ || policy_ != FaultPolicy::Fault) return;
  fault_ = true;
  std::snprintf(reason_, sizeof reason_, "%s (fault_policy: fault)", why);
}

namespace {
IoStatus status_of(Health worst) {
  return worst == Health::Ok ? IoStatus::Ok : worst == Health::Lost ? IoStatus::Failed : IoStatus::Degraded;
}
}  // namespace

IoStatus ModuleBase::read(const ScanInfo& si) {
  const int n = health_ch_;
  for (int c = 0; c < n; ++c) {
    if (channels()[static_cast<std::size_t>(c)].dir == Direction::Input) health_[static_cast<std::size_t>(c)] = Health::Ok;
  }
  sample(si);
  std::span<double> h = slot(health_ch_);
  Health worst = Health::Ok;
  for (int c = 0; c < n; ++c) {
    const Health x = std::max(health_[static_cast<std::size_t>(c)], device_fault_[static_cast<std::size_t>(c)]);
    worst = std::max(worst, x);
    h[static_cast<std::size_t>(1 + c)] = static_cast<double>(x);
  }
  h[0] = static_cast<double>(worst);
  return status_of(worst);
}

IoStatus ModuleBase::write(const ScanInfo& si) {
  if (emergency()) return write_safe(si);
  const int n = health_ch_;
  for (int c = 0; c < n; ++c) {
    const auto& ch = channels()[static_cast<std::size_t>(c)];
    if (ch.dir != Direction::Output) continue;
    const auto ci = static_cast<std::size_t>(c);
    health_[ci] = device_fault_[ci];
    std::span<const double> v = slot(c);
    const auto base = static_cast<std::size_t>(off_[ci]);
    for (int e = 0; e < ch.size; ++e) {
      const std::size_t i = base + static_cast<std::size_t>(e);
      const double x = v[static_cast<std::size_t>(e)];
      const bool bad_value = !std::isfinite(x);
      if (!bad_value && device_fault_[ci] == Health::Ok) {
        cmd_[i] = x;
        last_good_[i] = x;
        continue;
      }
      if (bad_value) health_[ci] = std::max(health_[ci], Health::OutOfRange);
      switch (policy_) {
        case FaultPolicy::Hold: cmd_[i] = last_good_[i]; break;
        case FaultPolicy::Safe: cmd_[i] = safe_[i]; break;
        case FaultPolicy::Fault:
          cmd_[i] = safe_[i];
          request_fault(c, bad_value ? "the diagram's value is not finite" : health_name(device_fault_[ci]));
          break;
      }
    }
  }
  apply(si);
  Health worst = Health::Ok;
  for (int c = 0; c < n; ++c) {
    if (channels()[static_cast<std::size_t>(c)].dir == Direction::Output) worst = std::max(worst, health_[static_cast<std::size_t>(c)]);
  }
  return status_of(worst);
}

IoStatus ModuleBase::write_safe(const ScanInfo& si) {
  std::copy(safe_.begin(), safe_.end(), cmd_.begin());
  applying_safe_ = true;
  apply(si);
  applying_safe_ = false;
  return IoStatus::Ok;
}

void ModuleBase::reset() {
  cmd_ = safe_;  // same size: no allocation
  last_good_ = safe_;
  std::fill(health_.begin(), health_.end(), Health::Ok);
  std::fill(device_fault_.begin(), device_fault_.end(), Health::Ok);
  fault_ = false;
  reason_[0] = 0;
  clear_emergency();
  on_reset();
}

}  // namespace plcrt
