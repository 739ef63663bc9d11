// Module `canopen.master`: the CANopen master of a machine's buses (CiA 301 NMT master, SYNC producer,
// SDO client at activation, PDO consumer/producer, heartbeat consumer and producer, EMCY consumer).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <time.h>

#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/io/can/socketcan.hpp"
#include "plcrt/io/module_base.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::can {

namespace {

std::string hex(std::uint32_t v, int w) {
  char b[16];
  std::snprintf(b, sizeof b, "%0*Xh", w, v);
  return b;
}

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * x);
  return b;
}

// The plant of an `emulate:` value ({plant: {type: ..., params...}}).
std::unique_ptr<IoModule> build_emulate(const Node& emulate, const IoContext& ctx, Diagnostics& d) {
  if (!emulate.is_map()) {
    d.error(emulate.mark(), std::string("'emulate': expected a mapping {plant: {type: emulator..., ...}}, found a ") + emulate.kind_name());
    return nullptr;
  }
  for (const auto& e : emulate.entries())
    if (e.key != "plant") d.error(e.key_mark, "unknown key '" + e.key + "' in 'emulate' (expected 'plant')");
  const Node* plant = emulate.find("plant");
  if (!plant) {
    d.error(emulate.mark(), "'emulate' needs 'plant': {type: emulator.ph_ldr, ...}");
    return nullptr;
  }
  return build_plant_module(*plant, ctx, d);
}

class CanopenMaster final : public ModuleBase {
 public:
  CanopenMaster(const ParamSet& p, const IoContext& ctx, Diagnostics& d) : ModuleBase(ctx.instance, p, ctx, d), period_(ctx.base_period) {
    const std::size_t before = d.error_count();
    if (!parse_can_map(p.tree("map"), ctx.base_dir, map_, d)) return;
    if (!layout_pdos(map_, tpdos_, rpdos_, d, p.mark("map"))) return;
    bitrate_ = static_cast<std::uint32_t>(p.integer("bitrate"));
    hb_s_ = p.real("heartbeat");
    hb_timeout_s_ = p.real("heartbeat_timeout");
    sdo_timeout_s_ = p.real("sdo_timeout");
    master_id_ = static_cast<std::uint8_t>(p.integer("master_id"));
    rx_budget_ = static_cast<int>(p.integer("rx_budget"));
    sync_wait_ns_ = static_cast<std::int64_t>(p.real("sync_wait") * 1e9);
    // SYNC per task: every n-th scan (a master whose devices serve a slower task); the PDOs,
    // the emulated plant's step and the bus load go with it.
    const double sync_period = p.real("sync_period") > 0 ? p.real("sync_period") : period_;
    const double ratio = sync_period / period_;
    sync_every_ = static_cast<std::int64_t>(std::llround(ratio));
    if (!(ratio <= 1e6) || sync_every_ < 1 || std::abs(ratio - static_cast<double>(sync_every_)) > 1e-6 * ratio) {
      d.error(p.mark("sync_period"), "'sync_period' (" + format_seconds(sync_period) + ") must be a whole multiple of the base period (" +
                                         format_seconds(period_) + "), at most 1e6 of it");
      return;
    }
    const std::string reset = p.text("nmt_reset");
    nmt_reset_ = reset == "node" ? 2 : reset == "communication" ? 1 : 0;
    if (hb_timeout_s_ <= hb_s_) {
      d.error(p.mark("heartbeat_timeout"), "'heartbeat_timeout' (" + format_seconds(hb_timeout_s_) + ") must be longer than 'heartbeat' (" +
                                               format_seconds(hb_s_) + "): a consumer must allow the producer's period and some jitter");
    }
    if (hb_s_ * 1000 > 65535 || hb_timeout_s_ * 1000 > 65535) d.error(p.mark("heartbeat_timeout"), "heartbeat times above 65.535 s do not fit 1016h/1017h");
    for (const auto& n : map_.nodes)
      if (n.id == master_id_) d.error(n.mark, "node '" + n.name + "' has the master's node id " + std::to_string(master_id_) + " ('master_id')");
    // Interfaces: `bus` binds the first logical bus, `buses` any by name; unbound ones are
    // in-memory hubs named after the logical bus.
    for (const auto& b : map_.buses) ifaces_.push_back("mem:" + b);
    if (p.has("bus") && !p.text("bus").empty()) ifaces_[0] = p.text("bus");
    if (p.has("buses") && !p.tree("buses").is_null()) {
      const Node& bs = p.tree("buses");
      if (!bs.is_map()) d.error(bs.mark(), "'buses': expected a mapping of the map's bus names to interfaces ({field: can0, lab: can1})");
      for (const auto& e : bs.entries()) {
        const auto it = std::find(map_.buses.begin(), map_.buses.end(), e.key);
        if (it == map_.buses.end()) {
          d.error(e.key_mark, "'buses': the map has no bus '" + e.key + "' (its buses: " + quoted_list(map_.buses, " and ") + ")");
          continue;
        }
        if (!e.value.is_scalar() || e.value.text().empty()) { d.error(e.value.mark(), "'buses." + e.key + "': expected an interface name"); continue; }
        ifaces_[static_cast<std::size_t>(it - map_.buses.begin())] = e.value.text();
      }
    }
    // The bus load at the scan rate (item of `plcrt check`): a configuration that cannot fit is refused.
    loads_ = bus_load(map_, tpdos_, rpdos_, sync_s(), bitrate_, hb_s_, true);
    for (std::size_t i = 0; i < loads_.size(); ++i) {
      const auto& l = loads_[i];
      const std::string msg = "bus '" + l.bus + "' (" + ifaces_[i] + "): " + std::to_string(static_cast<long long>(std::ceil(l.bits_per_period))) + " bits in " +
                              std::to_string(l.frames_per_period) + " frames per " + format_seconds(sync_s()) + " SYNC period, " + pct(l.load()) + " of " +
                              std::to_string(bitrate_ / 1000) + " kbit/s";
      if (l.load() > 1.0) d.error(p.mark("map"), msg + ": the PDOs do not fit; lower the scan rate, raise the bit rate or split the nodes over more buses");
      else if (l.load() > 0.8) d.warning(p.mark("map"), msg + ": above 80 %, no room left for SDO, EMCY and retries");
      notes_.push_back(msg);
    }
    if (p.has("emulate") && !(p.tree("emulate").is_map() && p.tree("emulate").entries().empty()) && !p.tree("emulate").is_null()) {
      if (!emulate_allowed()) {
        d.error(p.mark("emulate"), "'emulate' puts the machine on the same in-memory bus: every bus of the map must be mem:NAME");
      } else if (auto plant = build_emulate(p.tree("emulate"), IoContext{ctx.instance + ".plant", ctx.mark, sync_s(), ctx.base_dir}, d)) {
        MachineOptions mo;
        mo.period = sync_s();
        machine_ = std::make_unique<EmulatedMachine>(std::move(plant), map_, mo);
        machine_->check(d);
      }
    }
    if (d.error_count() != before) return;
    for (std::size_t ci = 0; ci < map_.channels.size(); ++ci) {
      const auto& c = map_.channels[ci];
      std::string doc = "CANopen:";
      for (const auto& r : c.objs) doc += " " + r.node + "." + hex(r.index, 4) + "." + std::to_string(r.sub) + (r.bit >= 0 ? ":" + std::to_string(r.bit) : "");
      ch_.push_back(c.to_machine ? add_out(c.name, static_cast<int>(c.objs.size()), c.unit, doc, c.safe)
                                 : add_in(c.name, static_cast<int>(c.objs.size()), c.unit, doc));
    }
    finish_channels(p);
    for (const auto& n : map_.nodes) nodes_.push_back(NodeRt{static_cast<std::uint8_t>(n.id), bus_index(n.bus)});
    for (auto& l : tpdos_) rx_.push_back(Rx{&l, {}, -1});
    for (auto& l : rpdos_) {
      Frame f;
      f.id = l.cob;
      f.len = static_cast<std::uint8_t>(l.len);
      tx_.push_back(Tx{&l, f});
    }
  }

  ~CanopenMaster() override { cleanup(); }

  std::vector<std::string> check_notes() const override { return notes_; }

  std::vector<std::pair<std::string, std::string>> counters() const override {
    std::vector<std::pair<std::string, std::string>> out;
    for (std::size_t i = 0; i < buses_.size(); ++i) {
      const auto& b = buses_[i];
      const BusStats& st = b.open.bus->stats();
      out.push_back({"bus " + map_.buses[i] + " (" + b.open.bus->name() + ")",
                     std::to_string(st.rx) + " frames in, " + std::to_string(st.tx) + " out, " + std::to_string(b.unknown) + " unknown, " +
                         std::to_string(b.malformed) + " malformed, " + std::to_string(st.error_frames) + " error frames, " +
                         std::to_string(st.rx_overflow) + " lost on receive, " + std::to_string(b.tx_failed + st.tx_dropped) + " not sent, " +
                         std::to_string(st.bus_off) + " bus-off, " + std::to_string(b.over_budget) + " scans at the rx budget; " +
                         bus_state_name(b.open.bus->state())});
    }
    for (std::size_t ni = 0; ni < nodes_.size(); ++ni) {
      const auto& n = nodes_[ni];
      if (!n.lost && n.emcys == 0) continue;
      std::string v = n.lost ? std::string("lost (") + n.lost_reason + ")" : "ok";
      if (n.emcys) v += ", " + std::to_string(n.emcys) + " EMCY, last " + hex(n.emcy_code, 4) + " (" + emcy_class(n.emcy_code) + ")";
      out.push_back({"node " + map_.nodes[ni].name, v});
    }
    return out;
  }

  std::vector<std::pair<std::string, std::string>> derived() const override {
    std::vector<std::pair<std::string, std::string>> out;
    for (std::size_t i = 0; i < loads_.size(); ++i)
      out.push_back({"bus " + loads_[i].bus, ifaces_[i] + ", " + std::to_string(static_cast<long long>(std::ceil(loads_[i].bits_per_period))) + " bits per SYNC, " +
                                                 pct(loads_[i].load()) + " of " + std::to_string(bitrate_ / 1000) + " kbit/s"});
    for (const auto* set : {&tpdos_, &rpdos_})
      for (const auto& l : *set) {
        const auto& n = map_.nodes[static_cast<std::size_t>(l.node_ix)];
        std::string m;
        for (const auto& e : l.mapping) m += (m.empty() ? "" : " ") + hex(e.index, 4) + "." + std::to_string(e.sub);
        out.push_back({std::string(set == &tpdos_ ? "TPDO" : "RPDO") + std::to_string(l.number + 1) + " " + n.name,
                       "COB-ID " + hex(l.cob, 3) + ", " + std::to_string(l.len) + " bytes: " + m});
      }
    if (machine_) out.push_back({"emulate", machine_->plant().name() + " on the in-memory bus, stepped once per SYNC"});
    return out;
  }

  bool configure(Diagnostics& d) override {
    for (std::size_t i = 0; i < ifaces_.size(); ++i) {
      OpenBus ob;
      std::string err;
      // With `emulate` the machine lives in this module: its hubs are private, so two diagrams
      // of one process (a test comparing two runs) never share a wire.
      if (!open_bus(ifaces_[i], bitrate_, ob, err, machine_ != nullptr)) {
        d.error({}, "I/O module '" + name() + "': bus '" + map_.buses[i] + "': " + err);
        cleanup();
        return false;
      }
      buses_.push_back(BusRt{std::move(ob), {}, 0, 0, 0, 0});
      auto& b = buses_.back();
      b.cob.fill(-1);
    }
    for (std::size_t i = 0; i < rx_.size(); ++i) buses_[static_cast<std::size_t>(bus_of(rx_[i].l->node_ix))].cob[rx_[i].l->cob] = static_cast<int>(i);
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      auto& b = buses_[static_cast<std::size_t>(nodes_[n].bus)];
      b.cob[kCobHeartbeat + nodes_[n].id] = kHeartbeatTag + static_cast<int>(n);
      b.cob[kCobEmcy + nodes_[n].id] = kEmcyTag + static_cast<int>(n);
      b.cob[kCobSdoTx + nodes_[n].id] = kIgnoreTag;
    }
    if (machine_) {
      std::vector<std::pair<std::string, Bus*>> bind;
      // The emulated machine has its own endpoints on the same hubs.
      for (std::size_t i = 0; i < buses_.size(); ++i) {
        emu_ends_.push_back(&buses_[i].open.hub->endpoint());
        bind.push_back({map_.buses[i], emu_ends_.back()});
      }
      Diagnostics pd;
      if (!machine_->plant().configure(pd) || !machine_->plant().activate(pd)) {
        d.append(pd);
        cleanup();
        return false;
      }
      std::string err;
      if (!machine_->attach(bind, 0, err)) {
        d.error({}, "I/O module '" + name() + "': " + err);
        cleanup();
        return false;
      }
      for (auto& b : buses_) responders_.push_back(b.open.hub->add_responder([this] { machine_->poll(hub_time()); }));
    }
    return true;
  }

  bool activate(Diagnostics& d) override {
    const auto tmo = static_cast<std::int64_t>(sdo_timeout_s_ * 1e9);
    for (std::size_t ni = 0; ni < map_.nodes.size(); ++ni) {
      const auto& n = map_.nodes[ni];
      Bus& bus = *buses_[static_cast<std::size_t>(nodes_[ni].bus)].open.bus;
      const auto id = static_cast<std::uint8_t>(n.id);
      std::string err;
      auto fail = [&](const std::string& why) {
        d.error(n.mark, "I/O module '" + name() + "': node '" + n.name + "' (id " + std::to_string(n.id) + " on " + bus.name() + "): " + why);
        return false;
      };
      // A reset first (CiA 302-2's boot-up of a managed node), so that whatever a previous master
      // left in the node's communication objects is gone; the node answers with its boot-up.
      if (nmt_reset_ != 0) {
        const NmtCommand c = nmt_reset_ == 2 ? NmtCommand::ResetNode : NmtCommand::ResetComm;
        (void)bus.send(nmt_frame(c, id));
        if (!wait_boot_up(bus, id, tmo)) {
          return fail(std::string("no boot-up within ") + format_seconds(sdo_timeout_s_) + " of the NMT command '" + nmt_command_name(c) +
                      "' (nmt_reset: none skips the reset for a node that does not answer it)");
        }
      }
      // The node goes to pre-operational first: CiA 301 allows PDO mapping changes there.
      (void)bus.send(nmt_frame(NmtCommand::PreOperational, id));
      std::vector<std::uint8_t> v;
      if (sdo_read(bus, id, 0x1000, 0, v, tmo, err)) return fail(err);
      const std::uint64_t devtype = v.size() == 4 ? get_le(v.data(), 4) : 0;
      if (auto want = n.eds.integer_default(0x1000, 0); want && static_cast<std::uint64_t>(*want) != devtype)
        return fail("device type " + hex(static_cast<std::uint32_t>(devtype), 8) + ", its EDS " + n.eds_path + " says " + hex(static_cast<std::uint32_t>(*want), 8));
      const std::uint32_t ident[3] = {n.eds.device.vendor_number, n.eds.device.product_number, n.eds.device.revision_number};
      const char* what[3] = {"vendor id", "product code", "revision number"};
      for (std::uint8_t s = 1; s <= 3; ++s) {
        if (!n.eds.find(0x1018, s)) continue;
        if (sdo_read(bus, id, 0x1018, s, v, tmo, err)) return fail(err);
        const auto got = static_cast<std::uint32_t>(v.size() == 4 ? get_le(v.data(), 4) : 0);
        if (got != ident[s - 1]) return fail(std::string(what[s - 1]) + " (1018h sub " + std::to_string(s) + ") is " + hex(got, 8) + ", the EDS says " + hex(ident[s - 1], 8));
      }
      // PDOs: disable, map, set the transmission type, enable (CiA 301 §7.2.2.4 procedure).
      for (int dir = 0; dir < 2; ++dir) {
        const bool rpdo = dir == 1;
        const auto& set = rpdo ? rpdos_ : tpdos_;
        for (int k = 0; k < 4; ++k) {
          const auto comm = static_cast<std::uint16_t>((rpdo ? 0x1400 : 0x1800) + k);
          const auto mapi = static_cast<std::uint16_t>((rpdo ? 0x1600 : 0x1A00) + k);
          const PdoLayout* l = nullptr;
          for (const auto& x : set)
            if (x.node_ix == static_cast<int>(ni) && x.number == k) l = &x;
          if (!n.eds.find(comm, 1)) {
            if (l) return fail(std::string(rpdo ? "RPDO" : "TPDO") + std::to_string(k + 1) + " is needed but its EDS has no " + hex(comm, 4));
            continue;
          }
          const std::uint32_t cob = l ? l->cob : (rpdo ? kCobRpdo : kCobTpdo)[k] + id;
          if (sdo_write_u(bus, id, comm, 1, cob | kPdoInvalid, 4, tmo, err)) return fail(err);
          if (!l) continue;
          if (sdo_write_u(bus, id, mapi, 0, 0, 1, tmo, err)) return fail(err);
          for (std::size_t e = 0; e < l->mapping.size(); ++e)
            if (sdo_write_u(bus, id, mapi, static_cast<std::uint8_t>(e + 1), mapping_word(l->mapping[e]), 4, tmo, err)) return fail(err);
          if (sdo_write_u(bus, id, mapi, 0, l->mapping.size(), 1, tmo, err)) return fail(err);
          if (n.eds.find(comm, 2) && sdo_write_u(bus, id, comm, 2, 1, 1, tmo, err)) return fail(err);  // synchronous, every SYNC
          if (sdo_write_u(bus, id, comm, 1, cob, 4, tmo, err)) return fail(err);
        }
      }
      // CiA 401: the analogue outputs' own fail-safe = the channel's safe value, so the device
      // drives it by itself when it loses this master (heartbeat) or leaves operational.
      for (std::size_t ci = 0; ci < map_.channels.size(); ++ci) {
        const auto& c = map_.channels[ci];
        if (!c.to_machine) continue;
        for (std::size_t e = 0; e < c.objs.size(); ++e) {
          const auto& r = c.objs[e];
          if (r.node_ix != static_cast<int>(ni) || r.index != 0x6411 || !n.eds.find(0x6443, r.sub) || !n.eds.find(0x6444, r.sub)) continue;
          const double counts = (safe_value(ch_[ci], static_cast<int>(e)) - c.offset_of(e)) / c.scale_of(e);
          if (sdo_write_u(bus, id, 0x6444, r.sub, encode_value(DataType::Integer32, counts), 4, tmo, err)) return fail(err);
          if (sdo_write_u(bus, id, 0x6443, r.sub, 1, 1, tmo, err)) return fail(err);
        }
      }
      // CiA 406: the position step the map assumes is the device's.
      for (const auto& c : map_.channels)
        for (const auto& r : c.objs)
          if (r.node_ix == static_cast<int>(ni) && r.index == 0x6004 && !c.scale_given && n.eds.find(0x6005, 1)) {
            if (sdo_read(bus, id, 0x6005, 1, v, tmo, err)) return fail(err);
            const auto step = v.size() == 4 ? get_le(v.data(), 4) : 0;
            if (std::fabs(static_cast<double>(step) * 1e-9 - c.scale) > 1e-15)
              return fail("position step (6005h sub 1) is " + std::to_string(step) + " nm, the map assumes " + std::to_string(c.scale * 1e9) + " nm: give 'scale'");
          }
      if (n.eds.find(0x1017, 0) && sdo_write_u(bus, id, 0x1017, 0, static_cast<std::uint64_t>(std::llround(hb_s_ * 1000)), 2, tmo, err)) return fail(err);
      if (n.eds.find(0x1016, 1) &&
          sdo_write_u(bus, id, 0x1016, 1, (static_cast<std::uint64_t>(master_id_) << 16) | static_cast<std::uint64_t>(std::llround(hb_timeout_s_ * 1000)), 4, tmo, err))
        return fail(err);
    }
    for (std::size_t ni = 0; ni < nodes_.size(); ++ni) {
      (void)buses_[static_cast<std::size_t>(nodes_[ni].bus)].open.bus->send(nmt_frame(NmtCommand::Start, nodes_[ni].id));
      nodes_[ni].started = true;
    }
    restart_watch();
    return first_exchange(d, tmo);
  }

  // One exchange before the first scan: the safe outputs and a SYNC, then every TPDO awaited,
  // so the diagram's first scan reads the machine as it is (not zeros: a kinematics block would
  // fault on them). The machine sees one period of safe outputs before the diagram's first.
  bool first_exchange(Diagnostics& d, std::int64_t tmo) {
    for (const auto& t : tx_) (void)buses_[static_cast<std::size_t>(bus_of(t.l->node_ix))].open.bus->send(t.safe);
    for (auto& b : buses_) (void)b.open.bus->send(sync_frame());
    std::size_t missing = rx_.size();
    std::vector<char> got(rx_.size(), 0);
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const std::int64_t deadline = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec + tmo;
    std::array<Frame, 64> buf;
    for (;;) {
      for (auto& b : buses_) {
        const std::size_t n = b.open.bus->receive(buf);
        for (std::size_t i = 0; i < n; ++i) {
          const int tag = take_first_tpdo(b, buf[i]);
          if (tag >= 0 && !got[static_cast<std::size_t>(tag)]) { got[static_cast<std::size_t>(tag)] = 1; --missing; }
        }
      }
      if (missing == 0) return true;
      clock_gettime(CLOCK_MONOTONIC, &ts);
      if (static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec > deadline) break;
      buses_[0].open.bus->wait(1000000);
      for (std::size_t i = 1; i < buses_.size(); ++i) buses_[i].open.bus->wait(0);
    }
    for (std::size_t i = 0; i < rx_.size(); ++i) {
      if (got[i]) continue;
      const auto& n = map_.nodes[static_cast<std::size_t>(rx_[i].l->node_ix)];
      d.error(n.mark, "I/O module '" + name() + "': node '" + n.name + "' (id " + std::to_string(n.id) + "): TPDO" + std::to_string(rx_[i].l->number + 1) +
                          " (COB-ID " + hex(rx_[i].l->cob, 3) + ") did not arrive within " + format_seconds(static_cast<double>(tmo) * 1e-9) +
                          " of the first SYNC");
    }
    return false;
  }

  void deactivate() override {
    // The host wrote the safe values just before; the nodes go pre-operational, where a
    // CiA 401 device holds its error values (= the safe values written at activation).
    for (std::size_t ni = 0; ni < nodes_.size(); ++ni) {
      if (static_cast<std::size_t>(nodes_[ni].bus) < buses_.size())
        (void)buses_[static_cast<std::size_t>(nodes_[ni].bus)].open.bus->send(nmt_frame(NmtCommand::PreOperational, nodes_[ni].id));
      nodes_[ni].started = false;
    }
    if (machine_ && !buses_.empty()) buses_[0].open.hub->run_responders();
  }

  void cleanup() override {
    for (std::size_t i = 0; i < responders_.size() && i < buses_.size(); ++i) buses_[i].open.hub->remove_responder(responders_[i]);
    responders_.clear();
    emu_ends_.clear();
    buses_.clear();
  }

  void emergency_safe() noexcept override {
    IoModule::emergency_safe();
    // From the watchdog while the scan may be stuck: the safe RPDOs over the socket directly
    // (a write(2) per frame: async-signal-safe, no allocation). The in-memory bus is not
    // shared across threads; there the next write() goes safe by the latched flag.
    for (const auto& t : tx_) {
      auto& b = buses_[static_cast<std::size_t>(bus_of(t.l->node_ix))];
      if (!b.open.owned) continue;
      Frame f = t.safe;
      (void)b.open.bus->send(f);
    }
  }

 protected:
  void sample(const ScanInfo& si) override {
    now_ns_ = si.t_ns;
    if (first_ns_ < 0) first_ns_ = si.t_ns;
    if (machine_) buses_[0].open.hub->set_time(si.t_ns);
    std::array<Frame, 64> buf;
    if (sync_wait_ns_ > 0 && si.k > 0 && (si.k - 1) % sync_every_ == 0) lockstep_wait(si);
    for (std::size_t bi = 0; bi < buses_.size(); ++bi) {
      auto& b = buses_[bi];
      int budget = rx_budget_;
      while (budget > 0) {
        const std::size_t n = b.open.bus->receive(std::span<Frame>(buf.data(), std::min<std::size_t>(buf.size(), static_cast<std::size_t>(budget))));
        if (n == 0) break;
        budget -= static_cast<int>(n);
        for (std::size_t i = 0; i < n; ++i) dispatch(b, buf[i], si);
      }
      if (budget <= 0) ++b.over_budget;
    }
    // Heartbeat consumer and bus state: a node is lost when its heartbeat is overdue, its bus
    // is off or down, or it booted again (a reset node lost its PDO mapping): latched.
    for (std::size_t ni = 0; ni < nodes_.size(); ++ni) {
      auto& n = nodes_[ni];
      const Bus& bus = *buses_[static_cast<std::size_t>(n.bus)].open.bus;
      const std::int64_t ref = n.last_hb_ns >= 0 ? n.last_hb_ns : first_ns_;
      const bool off = bus.state() == BusState::Off || bus.state() == BusState::Down;
      if (!n.lost && (off || n.rebooted || si.t_ns - ref > static_cast<std::int64_t>(hb_timeout_s_ * 1e9))) {
        n.lost = true;
        n.lost_reason = off ? "bus-off" : n.rebooted ? "rebooted" : "heartbeat lost";
        ++lost_events_;
      }
    }
    for (std::size_t ci = 0; ci < map_.channels.size(); ++ci) {
      const auto& c = map_.channels[ci];
      if (c.to_machine) {
        Health h = Health::Ok;
        for (const auto& r : c.objs)
          if (nodes_[static_cast<std::size_t>(r.node_ix)].lost) h = Health::Lost;
        mark_device_fault(ch_[ci], h);
      }
    }
    for (std::size_t i = 0; i < rx_.size(); ++i) {
      const auto& x = rx_[i];
      const PdoLayout& l = *x.l;
      const auto& node = nodes_[static_cast<std::size_t>(l.node_ix)];
      // Fresh: it answers the last SYNC (sent in the scan before the answer's, when SYNC goes
      // every n-th scan the answer stays fresh until the next SYNC's is due).
      const bool fresh = x.tick >= answer_k(si.k);
      for (const auto& s : l.slots) {
        const auto& c = map_.channels[static_cast<std::size_t>(s.channel)];
        auto v = in(ch_[static_cast<std::size_t>(s.channel)]);
        if (x.tick >= 0) {
          const std::uint64_t raw = get_le(x.data.data() + s.byte, s.bytes);
          v[static_cast<std::size_t>(s.element)] = s.bit >= 0 ? static_cast<double>((raw >> s.bit) & 1) : c.offset_of(static_cast<std::size_t>(s.element)) + c.scale_of(static_cast<std::size_t>(s.element)) * decode_value(s.type, raw);
        }
        set_health(ch_[static_cast<std::size_t>(s.channel)], node.lost ? Health::Lost : node.emcy ? Health::OutOfRange : fresh ? Health::Ok : Health::Stale);
      }
    }
    if (policy() == FaultPolicy::Fault && lost_events_ > 0) {
      for (std::size_t ni = 0; ni < nodes_.size(); ++ni)
        if (nodes_[ni].lost) {
          std::snprintf(why_, sizeof why_, "CANopen node '%s' (id %d): %s", map_.nodes[ni].name.c_str(), nodes_[ni].id, nodes_[ni].lost_reason);
          request_module_fault(why_);
          break;
        }
    }
  }

  void apply(const ScanInfo& si) override {
    if (si.k % sync_every_ == 0) send_pdos_and_sync();
    if (si.t_ns >= next_hb_ns_) {
      for (auto& b : buses_) (void)b.open.bus->send(heartbeat_frame(master_id_, NmtState::Operational));
      next_hb_ns_ = si.t_ns + static_cast<std::int64_t>(hb_s_ * 1e9);
    }
    // The emulated machine answers at once: RPDOs and SYNC are handled, the plant steps, its
    // TPDOs wait for the next scan's read().
    if (machine_) machine_->poll(si.t_ns);
  }

  // The scan in which the TPDOs answering the last SYNC before scan k arrive (the first
  // exchange's are scan 0's).
  std::int64_t answer_k(std::int64_t k) const { return k <= 0 ? 0 : ((k - 1) / sync_every_) * sync_every_ + 1; }
  double sync_s() const { return period_ * static_cast<double>(sync_every_); }

  void send_pdos_and_sync() {
    for (auto& t : tx_) {
      const PdoLayout& l = *t.l;
      Frame& f = t.frame;
      for (const auto& s : l.slots) {
        const auto& c = map_.channels[static_cast<std::size_t>(s.channel)];
        const double x = cmd(ch_[static_cast<std::size_t>(s.channel)], s.element);
        if (s.bit >= 0) {
          std::uint64_t raw = get_le(f.data.data() + s.byte, 1);
          raw = x > 0.5 ? (raw | (1u << s.bit)) : (raw & ~(std::uint64_t{1} << s.bit));
          put_le(f.data.data() + s.byte, 1, raw);
          continue;
        }
        bool clipped = false;
        put_le(f.data.data() + s.byte, s.bytes, encode_value(s.type, (x - c.offset_of(static_cast<std::size_t>(s.element))) / c.scale_of(static_cast<std::size_t>(s.element)), &clipped));
        if (clipped) set_health(ch_[static_cast<std::size_t>(s.channel)], Health::OutOfRange);
      }
      auto& b = buses_[static_cast<std::size_t>(bus_of(l.node_ix))];
      if (b.open.bus->send(f) != BusError::None) ++b.tx_failed;
    }
    for (auto& b : buses_)
      if (b.open.bus->send(sync_frame()) != BusError::None) ++b.tx_failed;
  }

  void on_reset() override {
    for (auto& n : nodes_) {
      n.lost = n.rebooted = n.emcy = false;
      n.last_hb_ns = -1;
      n.lost_reason = "";
    }
    // The inputs received stay: the latest of each counts as scan 0's (right after activation
    // that is the first exchange's), so scan 0 reads the machine and scan 1 wants a new TPDO;
    // a tick from before the reset would otherwise look fresh to the scans counted from 0 again.
    for (auto& x : rx_)
      if (x.tick > 0) x.tick = 0;
    restart_watch();
    // With `emulate` the machine is part of this module's state: it starts over with the
    // diagram (reruns are bit-identical), and the first exchange is made again, so the run
    // begins as one over a real bus does after activation (one period of safe outputs, the
    // inputs of scan 0 sampled).
    if (machine_ && !buses_.empty()) {
      machine_->reset();
      for (auto& b : buses_) {
        std::array<Frame, 64> buf;
        while (b.open.bus->receive(buf) > 0) {}
      }
      for (const auto& t : tx_) (void)buses_[static_cast<std::size_t>(bus_of(t.l->node_ix))].open.bus->send(t.safe);
      for (auto& b : buses_) (void)b.open.bus->send(sync_frame());
      machine_->poll(0);
      std::array<Frame, 64> buf;
      for (auto& b : buses_)
        for (std::size_t n; (n = b.open.bus->receive(buf)) > 0;)
          for (std::size_t i = 0; i < n; ++i) (void)take_first_tpdo(b, buf[i]);
    }
  }

 private:
  static constexpr int kHeartbeatTag = 100000, kEmcyTag = 200000, kIgnoreTag = 300000;
  struct NodeRt {
    std::uint8_t id = 0;
    int bus = 0;
    std::int64_t last_hb_ns = -1;
    bool started = false, lost = false, rebooted = false, emcy = false;
    const char* lost_reason = "";
    std::uint16_t emcy_code = 0;
    std::uint64_t emcys = 0;
  };
  struct Rx {
    const PdoLayout* l;
    std::array<std::uint8_t, 8> data;
    std::int64_t tick;
  };
  struct Tx {
    const PdoLayout* l;
    Frame frame;
    Frame safe{};
  };
  struct BusRt {
    OpenBus open;
    std::array<int, 2048> cob;
    std::uint64_t unknown, malformed, over_budget, tx_failed;
  };

  bool emulate_allowed() const {
    for (const auto& f : ifaces_)
      if (f.rfind("mem:", 0) != 0) return false;
    return true;
  }
  int bus_index(const std::string& logical) const {
    return static_cast<int>(std::find(map_.buses.begin(), map_.buses.end(), logical) - map_.buses.begin());
  }
  int bus_of(int node_ix) const { return nodes_[static_cast<std::size_t>(node_ix)].bus; }
  std::int64_t hub_time() const { return buses_.empty() || !buses_[0].open.hub ? 0 : buses_[0].open.hub->time(); }

  void restart_watch() {
    first_ns_ = -1;
    next_hb_ns_ = 0;
    lost_events_ = 0;
    for (auto& t : tx_) {
      // The safe frame of each RPDO, for emergency_safe().
      t.safe = t.frame;
      for (const auto& s : t.l->slots) {
        const auto& c = map_.channels[static_cast<std::size_t>(s.channel)];
        const double x = safe_value(ch_[static_cast<std::size_t>(s.channel)], s.element);
        if (s.bit >= 0) {
          std::uint64_t raw = get_le(t.safe.data.data() + s.byte, 1);
          raw = x > 0.5 ? (raw | (1u << s.bit)) : (raw & ~(std::uint64_t{1} << s.bit));
          put_le(t.safe.data.data() + s.byte, 1, raw);
        } else {
          put_le(t.safe.data.data() + s.byte, s.bytes, encode_value(s.type, (x - c.offset_of(static_cast<std::size_t>(s.element))) / c.scale_of(static_cast<std::size_t>(s.element))));
        }
      }
    }
  }

  // Lockstep (sync_wait > 0, never on a real-time scan: it blocks and reads the clock): wait
  // until every TPDO answering the last SYNC is here, so a run on the virtual clock over a real
  // bus to another process is as deterministic as one on the in-memory bus.
  void lockstep_wait(const ScanInfo& si) {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const std::int64_t deadline = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec + sync_wait_ns_;
    std::array<Frame, 64> buf;
    for (;;) {
      bool all = true;
      for (const auto& x : rx_) all = all && x.tick >= si.k;
      if (all) return;
      for (auto& b : buses_) {
        const std::size_t n = b.open.bus->receive(buf);
        for (std::size_t i = 0; i < n; ++i) dispatch(b, buf[i], si);
      }
      clock_gettime(CLOCK_MONOTONIC, &ts);
      const std::int64_t now = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      if (now >= deadline) return;
      buses_[0].open.bus->wait(std::min<std::int64_t>(deadline - now, 1000000));
    }
  }

  // Off the scan path (activation): waits for node `id`'s boot-up (700h + id, state 00h), the
  // other frames read meanwhile dropped as a just-reset node's bus carries nothing else of use.
  static bool wait_boot_up(Bus& bus, std::uint8_t id, std::int64_t timeout_ns) {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const std::int64_t deadline = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec + timeout_ns;
    std::array<Frame, 32> buf;
    for (int polls = 0; polls < 100000; ++polls) {
      const std::size_t n = bus.receive(buf);
      for (std::size_t i = 0; i < n; ++i)
        if (!buf[i].err && !buf[i].rtr && !buf[i].ext && buf[i].id == kCobHeartbeat + id && buf[i].len >= 1 && buf[i].data[0] == 0) return true;
      if (n > 0) continue;
      clock_gettime(CLOCK_MONOTONIC, &ts);
      if (static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec > deadline) return false;
      bus.wait(std::min<std::int64_t>(timeout_ns, 1000000));
    }
    return false;
  }

  // A TPDO of the first exchange, stored as scan 0's input; its index, or -1 for any other
  // frame (heartbeats are timed from the first scan on, so they are not taken here).
  int take_first_tpdo(const BusRt& b, const Frame& f) {
    if (f.err || f.ext || f.rtr || f.id > 0x7FF) return -1;
    const int tag = b.cob[f.id];
    if (tag < 0 || tag >= kHeartbeatTag) return -1;
    auto& x = rx_[static_cast<std::size_t>(tag)];
    if (f.len != x.l->len) return -1;
    x.data = f.data;
    x.tick = 0;
    return tag;
  }

  void dispatch(BusRt& b, const Frame& f, const ScanInfo& si) {
    if (f.err) return;  // the bus's own state and counters have it
    if (f.ext || f.rtr || f.id > 0x7FF) { ++b.unknown; return; }
    const int tag = b.cob[f.id];
    if (tag < 0) {
      if (f.id != kCobSync && f.id != kCobNmt && f.id != kCobHeartbeat + master_id_) ++b.unknown;
      return;
    }
    if (tag >= kIgnoreTag) return;
    if (tag >= kEmcyTag) {
      auto& n = nodes_[static_cast<std::size_t>(tag - kEmcyTag)];
      Emcy e;
      if (!decode_emcy(f, e)) { ++b.malformed; return; }
      n.emcy_code = e.code;
      n.emcy = e.code != kEmcyReset;
      ++n.emcys;
      return;
    }
    if (tag >= kHeartbeatTag) {
      auto& n = nodes_[static_cast<std::size_t>(tag - kHeartbeatTag)];
      if (f.len != 1) { ++b.malformed; return; }
      n.last_hb_ns = si.t_ns;
      if (static_cast<NmtState>(f.data[0] & 0x7F) == NmtState::BootUp && n.started) n.rebooted = true;
      return;
    }
    auto& x = rx_[static_cast<std::size_t>(tag)];
    if (f.len != x.l->len) { ++b.malformed; return; }
    x.data = f.data;
    x.tick = si.k;
  }

  double period_;
  CanMap map_;
  std::vector<PdoLayout> tpdos_, rpdos_;
  std::vector<BusLoad> loads_;
  std::vector<std::string> notes_;
  std::vector<std::string> ifaces_;
  std::uint32_t bitrate_ = 1000000;
  double hb_s_ = 0.05, hb_timeout_s_ = 0.15, sdo_timeout_s_ = 0.5;
  std::uint8_t master_id_ = 127;
  int rx_budget_ = 512;
  std::int64_t sync_wait_ns_ = 0;
  int nmt_reset_ = 1;
  std::int64_t sync_every_ = 1;  // SYNC every n-th scan  // 0 none, 1 reset communication, 2 reset node
  std::vector<int> ch_;
  std::vector<NodeRt> nodes_;
  std::vector<Rx> rx_;
  std::vector<Tx> tx_;
  std::vector<BusRt> buses_;
  std::unique_ptr<EmulatedMachine> machine_;
  std::vector<MemBus*> emu_ends_;
  std::vector<int> responders_;
  std::int64_t now_ns_ = 0, first_ns_ = -1, next_hb_ns_ = 0;
  std::uint64_t lost_events_ = 0;
  char why_[160] = {0};
};

}  // namespace

std::unique_ptr<IoModule> build_plant_module(const Node& plant, const IoContext& ctx, Diagnostics& d) {
  if (!plant.is_map()) {
    d.error(plant.mark(), std::string("a plant: expected a mapping {type: emulator.ph_ldr, ...}, found a ") + plant.kind_name());
    return nullptr;
  }
  const Node* type = plant.find("type");
  if (!type || !type->is_scalar()) {
    d.error(plant.mark(), "a plant needs a 'type' (an emulator module type)");
    return nullptr;
  }
  IoRegistry reg;
  register_standard_io(reg);
  const IoModuleType* t = reg.find(type->text());
  if (!t || t->name.rfind("canopen", 0) == 0) {
    std::vector<std::string> names;
    for (const auto& n : reg.names())
      if (n.rfind("canopen", 0) != 0) names.push_back(n);
    std::string msg = "unknown plant type '" + type->text() + "'";
    const std::string s = closest_match(type->text(), names);
    msg += s.empty() ? " (the module types: " + quoted_list(names) + ")" : "; did you mean '" + s + "'?";
    d.error(type->mark(), msg);
    return nullptr;
  }
  std::vector<Node::Entry> given;
  for (const auto& e : plant.entries())
    if (e.key != "type") given.push_back(e);
  ParamSet ps;
  std::string base = ctx.base_dir;
  if (plant.mark().file && !plant.mark().file->empty() && plant.mark().file->front() != '<')
    base = std::filesystem::path(*plant.mark().file).parent_path().string();
  ps.base_dir = base;
  if (!build_params(t->params, given, plant.mark(), "plant '" + ctx.instance + "' (" + t->name + ")", ps, d)) return nullptr;
  IoContext pc{ctx.instance, plant.mark(), ctx.base_period, base};
  return t->factory(ps, pc, d);
}

IoModuleType canopen_master_type() {
  IoModuleType t;
  t.name = "canopen.master";
  t.summary = "CANopen master of remote I/O over SocketCAN (CiA 301; CiA 401 I/O, CiA 406 encoders)";
  t.doc =
      "The machine's devices on one or more CAN buses, described by a map (nodes with their EDS files, channels "
      "with the objects that carry them and their scaling). Per scan read() takes the TPDOs, heartbeats and EMCYs "
      "that arrived, without blocking; write() sends the RPDOs, then SYNC, then the master's heartbeat when due. "
      "Activation checks device type and identity by SDO, writes the PDO mapping, the heartbeat times and the "
      "CiA 401 outputs' error values (= the safe values). A node whose heartbeat stops, a bus-off controller or a "
      "rebooted node drive the node's channels to Lost and the fault policy (latched until reset). `bus: mem:NAME` "
      "is an in-memory bus; with `emulate` the machine runs behind emulated devices on it, in the same process.";
  t.reference = "CiA 301 v4.2 (NMT, SYNC, PDO, SDO, heartbeat, EMCY); CiA 306 (EDS); CiA 401; CiA 406; Linux SocketCAN (Documentation/networking/can.rst)";
  t.params = {
      tree_param("map", "the bus map: {nodes: {NAME: {id, eds, bus}}, channels: {NAME: {to|from: [node.object, ...], scale, offset, unit, safe}}}"),
      string_param("bus", "interface of the map's first bus: can0, vcan0, or mem:NAME for an in-memory bus").def("\"\""),
      tree_param("buses", "interfaces of the map's buses by name ({field: can0, lab: can1}); unbound buses are mem:NAME").def("{}"),
      int_param("bitrate", "bit rate of every bus [bit/s], for the bus-load check").def("1000000").range(10000, 1000000),
      real_param("heartbeat", "s", "heartbeat producer time written to every node (1017h) and the master's own period").def("50 ms").above(0),
      real_param("heartbeat_timeout", "s", "a node is lost when its heartbeat is older than this; written to the nodes' 1016h for the master's").def("150 ms").above(0),
      real_param("sdo_timeout", "s", "how long an SDO request at activation waits for its answer").def("500 ms").above(0),
      int_param("master_id", "the master's node id (its heartbeat)").def("127").range(1, 127),
      int_param("rx_budget", "at most this many frames handled per bus and scan (a flood cannot stretch the scan)").def("512").range(1, 100000),
      real_param("sync_wait", "s", "lockstep over a real bus, for runs on the virtual clock (tests): read() waits up to this long for "
                                   "the TPDOs answering the last SYNC. 0 (default): never wait, as a real-time scan must not").def("0 s").at_least(0),
      real_param("sync_period", "s", "SYNC period: a whole multiple of the base period, for devices that serve a slower task "
                                     "(PDOs and the emulated plant's step go with it). 0 (default): every scan").def("0 s").at_least(0),
      enum_param("nmt_reset", {"communication", "node", "none"},
                 "NMT command sent to each node at activation before it is configured, its boot-up awaited (CiA 302-2): "
                 "reset communication (default), reset node, or none for a node that must keep running").def("communication"),
      tree_param("emulate", "run the machine here: {plant: {type: emulator..., params}} behind emulated devices on the in-memory bus").def("{}"),
  };
  for (auto& c : ModuleBase::common_params("fault")) t.params.push_back(std::move(c));
  // The example runs anywhere: the single-cylinder emulator behind a CiA 401 module and a CiA
  // 406 encoder, in process on an in-memory bus.
  t.example = {{"map", "{nodes: {io: {id: 1, eds: io/eds/plcrt_io401.eds}, enc: {id: 11, eds: io/eds/plcrt_enc406.eds}}, "
                       "channels: {valve_cmd: {to: [io.ao1], unit: V, scale: 0.00048828125 V, safe: 5 V}, position: {from: [enc.position], unit: m}}}"},
               {"bus", "mem:example"},
               {"emulate", "{plant: {type: emulator.cylinder}}"}};
  t.factory = [](const ParamSet& p, const IoContext& ctx, Diagnostics& d) -> std::unique_ptr<IoModule> {
    const std::size_t before = d.error_count();
    auto m = std::make_unique<CanopenMaster>(p, ctx, d);
    if (d.error_count() != before) return nullptr;
    return m;
  };
  return t;
}

}  // namespace plcrt::can
