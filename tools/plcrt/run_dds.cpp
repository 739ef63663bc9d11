#include "run_dds.hpp"

#include "output.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>

#include "plcrt/runtime/remote.hpp"
#include "plcrt/runtime/tuning.hpp"
#if PLCRT_WITH_DDS
#include "plcrt/dds/link.hpp"
#include "plcrt/dds/modules.hpp"
#endif

namespace plcrt::cli {

int dds_wake_signal() { return SIGRTMIN + 1; }

namespace {
RemotePolicy policy_of(const StationSpec::Dds& c) {
  RemotePolicy p;
  for (const auto& w : c.writable) p.writable.push_back(w.name);
  for (const auto& f : c.forcible) p.forcible.push_back(f.name);
  p.rate_limit = c.rate_limit;
  return p;
}
}  // namespace

bool check_station_dds(const StationSpec& st, const Diagram& d, Diagnostics& diag, std::vector<std::string>* columns) {
  if (!st.dds.enabled) return true;
  const std::size_t before = diag.error_count();
  // Telemetry columns: a whole signal of one element, one element, or every element of a wider
  // signal ("sig[0]", "sig[1]", ...), as plcrt sim --trace names them.
  for (const auto& t : st.dds.telemetry) {
    int s = -1, e = -1;
    std::string err;
    if (!d.resolve_signal(t.name, s, e, err)) {
      diag.error(t.mark, "'dds.telemetry.signals': " + err);
      continue;
    }
    const auto& si = d.signals()[static_cast<std::size_t>(s)];
    if (!columns) continue;
    if (e >= 0 || si.size == 1) columns->push_back(t.name);
    else
      for (int k = 0; k < si.size; ++k) columns->push_back(si.name + "[" + std::to_string(k) + "]");
  }
  for (const auto& pe : RemoteGate::check(policy_of(st.dds), d)) {
    const auto& list = pe.writable ? st.dds.writable : st.dds.forcible;
    diag.error(list[pe.index].mark, std::string(pe.writable ? "'dds.writable'" : "'dds.forcible'") + ": " + pe.message);
  }
  return diag.error_count() == before;
}

#if PLCRT_WITH_DDS


namespace {

// The station's secure mode (its `dds.security` and `dds.identity`, checked when it was loaded).
dds::Security security_of(const StationSpec::Dds& c) { return c.security ? dds::security_of(*c.security) : dds::Security{}; }

double mono_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

dds::Quantiles wire_quantiles(const Histogram& h) {
  return {static_cast<double>(h.min()),
          static_cast<double>(h.percentile(0.5)),
          static_cast<double>(h.percentile(0.99)),
          static_cast<double>(h.percentile(0.999)),
          static_cast<double>(h.max()),
          h.mean()};
}

}  // namespace

// Gathers snapshots into batches of `batch` and publishes each (service thread).
class TelemetryOut final : public Observer {
 public:
  TelemetryOut(dds::RuntimeEndpoint& ep, std::size_t width, int batch) : ep_(ep), width_(width), batch_(batch) {
    b_.tick.reserve(static_cast<std::size_t>(batch));
    b_.t.reserve(static_cast<std::size_t>(batch));
    b_.values.reserve(static_cast<std::size_t>(batch) * width);
  }
  void on_snapshot(const Snapshot& s) override {
    b_.tick.push_back(s.tick);
    b_.t.push_back(s.t);
    b_.values.insert(b_.values.end(), s.values.begin(), s.values.end());
    if (++b_.count >= batch_) flush();
  }
  void flush() override {
    if (b_.count == 0) return;
    ++b_.seq;
    ep_.publish(b_);
    b_.count = 0;
    b_.tick.clear();
    b_.t.clear();
    b_.values.clear();
  }
  dds::TelemetryBatch& batch() { return b_; }

 private:
  dds::RuntimeEndpoint& ep_;
  std::size_t width_;
  int batch_;
  dds::TelemetryBatch b_;
};

struct RunDds::Impl {
  StationSpec::Dds cfg;
  std::string station;
  std::vector<std::string> columns;  // telemetry columns: a signal, or one element of it
  std::unique_ptr<dds::RuntimeEndpoint> ep;
  std::unique_ptr<SnapshotRing> ring;
  std::unique_ptr<TelemetryOut> out;
  std::unique_ptr<RemoteGate> gate;
  std::unique_ptr<ParamStager> stager;
  Executor* ex = nullptr;
  const Diagram* d = nullptr;
  int generation = 0;
  double next_stats = 0;
  std::uint64_t fault_count = 0;

  RemotePolicy policy() const { return policy_of(cfg); }
};

RunDds::RunDds(std::unique_ptr<Impl> i) : impl_(std::move(i)) {}
RunDds::~RunDds() = default;

std::unique_ptr<RunDds> RunDds::create(const StationSpec& st, const Diagram& d, Diagnostics& diag) {
  if (!st.dds.enabled) return nullptr;
  auto im = std::make_unique<Impl>();
  im->cfg = st.dds;
  im->station = st.name;
  if (!check_station_dds(st, d, diag, &im->columns)) return nullptr;
  try {
    im->ep = std::make_unique<dds::RuntimeEndpoint>(st.dds.domain, st.name, dds_wake_signal(), security_of(st.dds));
    // The diagram's dds.publish / dds.subscribe modules that name no identity join as the station.
    dds::set_default_module_security(security_of(st.dds));
  } catch (const std::exception& ex) {
    diag.error(st.dds.mark, std::string("'dds': ") + ex.what());
    return nullptr;
  }
  std::unique_ptr<RunDds> r(new RunDds(std::move(im)));
  auto& i = *r->impl_;
  // Two seconds of snapshots at the decimated rate, as the trace's ring.
  const auto cap = static_cast<std::size_t>(std::clamp<double>(2.0 / (d.base_period() * i.cfg.decimate), 64, 1 << 16));
  i.ring = std::make_unique<SnapshotRing>(r->offsets(d), cap, i.cfg.decimate);
  i.out = std::make_unique<TelemetryOut>(*i.ep, i.columns.size(), i.cfg.batch);
  i.gate = std::make_unique<RemoteGate>(i.policy());
  return r;
}

SnapshotRing* RunDds::ring() { return impl_->columns.empty() ? nullptr : impl_->ring.get(); }

std::vector<int> RunDds::offsets(const Diagram& d) const { return column_offsets(d, impl_->columns); }

void RunDds::attach(const Diagram& d, Executor& ex) {
  auto& i = *impl_;
  i.d = &d;
  i.ex = &ex;
  const int generation = ++i.generation;
  i.stager = std::make_unique<ParamStager>(ex);
  i.out->batch().generation = generation;
  // A fresh gate: what it forced is keyed by the previous diagram's signal indices (the forces
  // themselves carry over in the executor).
  i.gate = std::make_unique<RemoteGate>(i.policy());
  dds::DirectoryInfo dir;
  dir.station = i.station;
  dir.diagram = d.name();
  dir.generation = generation;
  dir.period = d.base_period();
  dir.decimate = i.cfg.decimate;
  dir.telemetry = i.columns;
  auto listed = [](const std::vector<StationSpec::Named>& v, const std::string& n) {
    return std::any_of(v.begin(), v.end(), [&](const auto& x) { return x.name == n; });
  };
  for (const auto& s : d.signals()) dir.signals.push_back({s.name, s.size, listed(i.cfg.forcible, s.name)});
  for (const auto& cb : d.blocks()) {
    if (!cb.type_info) continue;
    for (const auto& ps : cb.type_info->params) {
      if (!cb.params.has(ps.name)) continue;
      const std::string name = cb.name + "." + ps.name;
      dir.params.push_back({name, cb.params.get(ps.name).str(), ps.tunable, listed(i.cfg.writable, name)});
    }
  }
  i.ep->publish(dir);
  i.ep->publish(dds::FaultInfo{i.station, false, i.fault_count, 0, ""});
}

void RunDds::poll(const ScanStats& stats, const Hooks& h) {
  auto& i = *impl_;
  // Commands first, each answered before its audit line is written: a client waits on the
  // reply, and neither the telemetry drain nor the log needs to come before it.
  if (i.stager) i.stager->collect();
  for (const auto& c : i.ep->take_commands()) {
    RemoteCommand rc;
    rc.client = c.client;
    rc.kind = static_cast<RemoteKind>(c.kind);
    rc.target = c.target;
    rc.value = c.value;
    RemoteOutcome o;
    if (rc.kind == RemoteKind::Reload) {
      std::string why;
      if (i.gate->admit(rc, mono_s(), o)) {
        if (!h.reload) why = "the runtime is stopping";
        o.accepted = h.reload && h.reload("reload from " + rc.client, why);
        o.reason = o.accepted ? "online change prepared; swapping at the next scan boundary" : why;
      }
    } else if (!i.ex || !i.stager) {
      o.reason = "the runtime is not running a diagram";
    } else {
      o = i.gate->handle(rc, *i.ex, *i.stager, mono_s());
      if (o.accepted && rc.kind == RemoteKind::Ack)
        i.ep->publish(dds::FaultInfo{i.station, false, i.fault_count, i.ex->tick(), "acknowledged by " + rc.client});
    }
    dds::ReplyMsg r;
    r.station = i.station;
    r.client = c.client;
    r.id = c.id;
    r.accepted = o.accepted;
    r.reason = o.reason;
    r.old_value = o.old_value;
    r.new_value = o.new_value;
    i.ep->reply(r);
    if (h.log) h.log(RemoteGate::audit_line(rc, o));
  }
  if (ring()) {
    Observer* obs[1] = {i.out.get()};
    i.ring->drain(obs);
    i.out->batch().dropped = i.ring->dropped();
  }
  const double now = mono_s();
  if (now >= i.next_stats) {
    i.next_stats = now + 1.0;
    dds::StatsInfo s;
    s.station = i.station;
    s.scans = stats.scans();
    s.overruns = stats.overruns();
    s.skipped_deadlines = stats.skipped_deadlines();
    s.latency = wire_quantiles(stats.latency_ns);
    s.scan = wire_quantiles(stats.scan_ns);
    i.ep->publish(s);
  }
}

void RunDds::fault(bool active, std::uint64_t count, std::int64_t tick, const std::string& message) {
  impl_->fault_count = count;
  impl_->ep->publish(dds::FaultInfo{impl_->station, active, count, tick, message});
}

void RunDds::finish() {
  auto& i = *impl_;
  if (ring()) {
    Observer* obs[1] = {i.out.get()};
    i.ring->drain(obs);
  }
  i.out->flush();
}

#else  // built without DDS

struct RunDds::Impl {};
RunDds::RunDds(std::unique_ptr<Impl> i) : impl_(std::move(i)) {}
RunDds::~RunDds() = default;
std::unique_ptr<RunDds> RunDds::create(const StationSpec& st, const Diagram& d, Diagnostics& diag) {
  if (st.dds.enabled && check_station_dds(st, d, diag))
    diag.error(st.dds.mark, "'dds': this plcrt was built without DDS (-DPLCRT_WITH_DDS=OFF); rebuild with it, or remove the section");
  return nullptr;
}
SnapshotRing* RunDds::ring() { return nullptr; }
std::vector<int> RunDds::offsets(const Diagram&) const { return {}; }
void RunDds::attach(const Diagram&, Executor&) {}
void RunDds::poll(const ScanStats&, const Hooks&) {}
void RunDds::fault(bool, std::uint64_t, std::int64_t, const std::string&) {}
void RunDds::finish() {}

#endif

}  // namespace plcrt::cli
