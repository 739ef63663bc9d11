// The node side: emulated CANopen devices in front of a plant module (CiA 301 slave behaviour:
// NMT, SDO server, synchronous PDOs, heartbeat producer and consumer, EMCY; CiA 401 analogue
// output error mode and value).
#include <algorithm>
#include <cmath>

#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::can {

bool parse_node_file(const Node& root, const std::string& dir, NodeFile& out, Diagnostics& d) {
  if (!root.is_map()) {
    d.error(root.mark(), std::string("a node file: expected a mapping with 'plant', 'map' and 'period', found a ") + root.kind_name());
    return false;
  }
  const std::vector<std::string> keys{"plant", "map", "period"};
  for (const auto& e : root.entries())
    if (std::find(keys.begin(), keys.end(), e.key) == keys.end()) {
      std::string msg = "unknown key '" + e.key + "' in a node file (expected " + quoted_list(keys) + ")";
      const std::string s = closest_match(e.key, keys);
      if (!s.empty()) msg += "; did you mean '" + s + "'?";
      d.error(e.key_mark, msg);
    }
  for (const auto& k : keys)
    if (!root.find(k)) d.error(root.mark(), "a node file needs '" + k + "'");
  if (d.has_errors()) return false;
  const Node& per = *root.find("period");
  std::string err;
  if (!per.is_scalar() || !parse_quantity(per.text(), "s", out.period, err) || !(out.period >= kMinPeriod) || !(out.period <= kMaxPeriod)) {
    d.error(per.mark(), "'period': " + (err.empty() ? "expected a time between 1 ns and 1 h, like 1 ms" : err));
    return false;
  }
  out.plant = build_plant_module(*root.find("plant"), IoContext{"plant", root.find("plant")->mark(), out.period, dir}, d);
  const bool map_ok = parse_can_map(*root.find("map"), dir, out.map, d);
  return out.plant && map_ok && !d.has_errors();
}

class EmulatedNode {
 public:
  EmulatedNode(const MapNode& n, int bus)
      : name(n.name), id(static_cast<std::uint8_t>(n.id)), bus_ix(bus), pristine(ObjectDictionary::from_eds(n.eds)), sdo(od, id) {
    reset_od();
  }

  struct Tpdo {
    bool valid = false;
    std::uint32_t cob = 0;
    int trans = 1;
    int count = 0;
    int len = 0;
    std::vector<OdEntry*> ents;
  };
  struct Rpdo {
    bool valid = false;
    std::uint32_t cob = 0;
    int len = 0;
    std::vector<OdEntry*> ents;
    std::array<std::uint8_t, 8> latched{};
    bool pending = false;
  };

  std::string name;
  std::uint8_t id;
  int bus_ix;
  ObjectDictionary pristine, od;
  SdoServer sdo;
  NmtState state = NmtState::PreOperational;
  std::array<Tpdo, 4> tpdo;
  std::array<Rpdo, 4> rpdo;
  std::int64_t hb_ns = 0, next_hb_ns = 0;
  std::uint8_t master_id = 0;
  std::int64_t consumer_ns = 0, last_master_ns = -1;
  bool master_lost = false;
  std::uint64_t generation = 0;  // bumped whenever OdEntry pointers may have changed

  void reset_od() {
    od = pristine;
    od.check = [this](std::uint16_t i, std::uint8_t s, std::span<const std::uint8_t> d) { return check_write(i, s, d); };
    od.written = [this](std::uint16_t i, std::uint8_t s) { on_written(i, s); };
    for (auto& r : rpdo) r.pending = false;
    master_lost = false;
    last_master_ns = -1;
    rebuild();
    ++generation;
  }

  static bool pdo_param(std::uint16_t i, std::uint16_t base) { return i >= base && i < base + 4; }

  std::uint32_t check_write(std::uint16_t i, std::uint8_t s, std::span<const std::uint8_t> d) {
    const bool tmap = pdo_param(i, 0x1A00), rmap = pdo_param(i, 0x1600);
    if (!tmap && !rmap) return 0;
    // CiA 301 §7.5.2.36/38: the mapping may change only while the PDO is invalid (COB-ID bit 31).
    const std::uint16_t comm = static_cast<std::uint16_t>(i - 0x200);
    if ((od.u(comm, 1, kPdoInvalid) & kPdoInvalid) == 0) return abort_code::kState;
    const std::uint64_t v = get_le(d.data(), static_cast<int>(d.size()));
    if (s == 0) {
      if (v > 8) return abort_code::kValue;
      int bits = 0;
      for (std::uint8_t k = 1; k <= v; ++k) bits += static_cast<int>(od.u(i, k) & 0xFF);
      return bits > 64 ? abort_code::kPdoTooLong : 0;
    }
    const PdoEntry e = mapping_entry(static_cast<std::uint32_t>(v));
    const OdEntry* o = od.find(e.index, e.sub);
    if (!o) return abort_code::kNoObject;
    if (!o->pdo_mapping || data_type_bits(o->type) != e.bits) return abort_code::kNotMappable;
    if (tmap ? !readable(o->access) : !writable(o->access)) return abort_code::kNotMappable;
    return 0;
  }

  void on_written(std::uint16_t i, std::uint8_t s) {
    (void)s;
    if (pdo_param(i, 0x1400) || pdo_param(i, 0x1600) || pdo_param(i, 0x1800) || pdo_param(i, 0x1A00)) rebuild();
    if (i == 0x1017 || i == 0x1016) rebuild();
    // A new producer time starts at once (the next poll sends), not after the old period.
    if (i == 0x1017) next_hb_ns = 0;
  }

  void rebuild() {
    for (int n = 0; n < 4; ++n) {
      auto& t = tpdo[static_cast<std::size_t>(n)];
      const auto comm = static_cast<std::uint16_t>(0x1800 + n), map = static_cast<std::uint16_t>(0x1A00 + n);
      t = Tpdo{};
      if (od.find(comm, 1)) {
        const std::uint64_t cob = od.u(comm, 1, kPdoInvalid);
        t.valid = (cob & kPdoInvalid) == 0;
        t.cob = static_cast<std::uint32_t>(cob & 0x7FF);
        t.trans = static_cast<int>(od.u(comm, 2, 1));
        const auto cnt = static_cast<std::uint8_t>(od.u(map, 0, 0));
        for (std::uint8_t k = 1; k <= cnt && k <= 8; ++k) {
          const PdoEntry e = mapping_entry(static_cast<std::uint32_t>(od.u(map, k)));
          OdEntry* o = od.find(e.index, e.sub);
          if (!o) { t.valid = false; break; }
          t.ents.push_back(o);
          t.len += e.bits / 8;
        }
        if (t.len > 8) t.valid = false;
      }
      auto& r = rpdo[static_cast<std::size_t>(n)];
      const auto rcomm = static_cast<std::uint16_t>(0x1400 + n), rmap = static_cast<std::uint16_t>(0x1600 + n);
      r.valid = false;
      r.ents.clear();
      r.len = 0;
      if (od.find(rcomm, 1)) {
        const std::uint64_t cob = od.u(rcomm, 1, kPdoInvalid);
        r.valid = (cob & kPdoInvalid) == 0;
        r.cob = static_cast<std::uint32_t>(cob & 0x7FF);
        const auto cnt = static_cast<std::uint8_t>(od.u(rmap, 0, 0));
        for (std::uint8_t k = 1; k <= cnt && k <= 8; ++k) {
          const PdoEntry e = mapping_entry(static_cast<std::uint32_t>(od.u(rmap, k)));
          OdEntry* o = od.find(e.index, e.sub);
          if (!o) { r.valid = false; break; }
          r.ents.push_back(o);
          r.len += e.bits / 8;
        }
        if (r.len > 8) r.valid = false;
      }
    }
    hb_ns = static_cast<std::int64_t>(od.u(0x1017, 0, 0)) * 1000000;
    const std::uint64_t c = od.u(0x1016, 1, 0);
    master_id = static_cast<std::uint8_t>((c >> 16) & 0x7F);
    consumer_ns = static_cast<std::int64_t>(c & 0xFFFF) * 1000000;
    ++generation;
  }

  Frame tpdo_frame(const Tpdo& t) const {
    Frame f;
    f.id = t.cob;
    f.len = static_cast<std::uint8_t>(t.len);
    int at = 0;
    for (const OdEntry* e : t.ents) {
      std::copy(e->bytes.begin(), e->bytes.end(), f.data.begin() + at);
      at += static_cast<int>(e->bytes.size());
    }
    return f;
  }

  void latch_to_od() {
    for (auto& r : rpdo) {
      if (!r.pending) continue;
      r.pending = false;
      int at = 0;
      for (OdEntry* e : r.ents) {
        std::copy(r.latched.begin() + at, r.latched.begin() + at + static_cast<int>(e->bytes.size()), e->bytes.begin());
        at += static_cast<int>(e->bytes.size());
      }
    }
  }

  // What an output object holds for the machine: its value, or, while the node is not
  // operational or has lost its master, the CiA 401 error value (6443h mode 1 -> 6444h) of an
  // analogue output.
  bool output_counts(const ObjRef& r, double& counts) const {
    const OdEntry* e = od.find(r.index, r.sub);
    if (!e) return false;
    const bool failsafe = state != NmtState::Operational || master_lost;
    if (failsafe && r.index == 0x6411 && od.u(0x6443, r.sub, 0) == 1 && od.find(0x6444, r.sub)) {
      counts = decode_value(DataType::Integer32, od.u(0x6444, r.sub));
      return true;
    }
    const std::uint64_t raw = get_le(e->bytes.data(), static_cast<int>(e->bytes.size()));
    if (r.bit >= 0) {
      counts = failsafe ? 0.0 : ((raw >> r.bit) & 1) ? 1.0 : 0.0;
      return true;
    }
    counts = decode_value(r.type, raw);
    return true;
  }
};

EmulatedMachine::EmulatedMachine(std::unique_ptr<IoModule> plant, CanMap map, MachineOptions o)
    : plant_(std::move(plant)), map_(std::move(map)), opt_(o) {
  for (const auto& n : map_.nodes) {
    const auto b = std::find(map_.buses.begin(), map_.buses.end(), n.bus) - map_.buses.begin();
    nodes_.push_back(std::make_unique<EmulatedNode>(n, static_cast<int>(b)));
  }
  for (const auto& c : map_.channels) plant_ch_.push_back(plant_->channel_index(c.name));
  buses_.assign(map_.buses.size(), nullptr);
}

EmulatedMachine::~EmulatedMachine() = default;

bool EmulatedMachine::check(Diagnostics& d) const {
  bool ok = true;
  for (std::size_t i = 0; i < map_.channels.size(); ++i) {
    const auto& c = map_.channels[i];
    const int pc = plant_ch_[i];
    if (pc < 0) {
      std::vector<std::string> names;
      for (const auto& ch : plant_->channels()) names.push_back(ch.name);
      std::string msg = "channel '" + c.name + "' is not a channel of the plant '" + plant_->name() + "'";
      const std::string s = closest_match(c.name, names);
      msg += s.empty() ? " (its channels: " + quoted_list(names, " and ") + ")" : "; did you mean '" + s + "'?";
      d.error(c.mark, msg);
      ok = false;
      continue;
    }
    const auto& pch = plant_->channels()[static_cast<std::size_t>(pc)];
    const bool plant_out = pch.dir == Direction::Output;
    if (plant_out != c.to_machine) {
      d.error(c.mark, "channel '" + c.name + "': the plant's channel " + (plant_out ? "is driven by the controller: map it with 'to'" : "is measured: map it with 'from'"));
      ok = false;
    } else if (static_cast<int>(c.objs.size()) != pch.size) {
      d.error(c.mark, "channel '" + c.name + "' maps " + std::to_string(c.objs.size()) + " objects, the plant's channel has " + std::to_string(pch.size) + " elements");
      ok = false;
    }
  }
  return ok;
}

bool EmulatedMachine::attach(const std::vector<std::pair<std::string, Bus*>>& buses, std::int64_t now_ns, std::string& error) {
  for (std::size_t i = 0; i < map_.buses.size(); ++i) {
    for (const auto& [name, b] : buses)
      if (name == map_.buses[i]) buses_[i] = b;
    if (!buses_[i]) {
      error = "the map's bus '" + map_.buses[i] + "' is not bound to an interface";
      return false;
    }
  }
  for (auto& n : nodes_) {
    n->state = NmtState::PreOperational;
    (void)buses_[static_cast<std::size_t>(n->bus_ix)]->send(heartbeat_frame(n->id, NmtState::BootUp));
    n->next_hb_ns = now_ns;
  }
  last_sync_ns_ = now_ns;
  return true;
}

void EmulatedMachine::reset() {
  plant_->reset();
  syncs_ = 0;
  plant_fault_ = false;
  // Time starts over with the run: the heartbeat schedules and the watch of the master too.
  for (auto& n : nodes_) {
    n->next_hb_ns = 0;
    n->last_master_ns = -1;
    n->master_lost = false;
    for (auto& r : n->rpdo) r.pending = false;
    for (auto& t : n->tpdo) t.count = 0;
  }
}

int EmulatedMachine::poll(std::int64_t now_ns) {
  int syncs = 0;
  std::array<Frame, 64> buf;
  // The first bus last: its SYNC steps the machine, and the nodes of the other buses must have
  // seen what came for them first (an NMT start, their RPDOs).
  for (std::size_t bj = buses_.size(); bj-- > 0;) {
    const std::size_t bi = bj;
    Bus* bus = buses_[bi];
    for (;;) {
      const std::size_t n = bus->receive(buf);
      if (n == 0) break;
      for (std::size_t i = 0; i < n; ++i) {
        const Frame& f = buf[i];
        ++stats_.frames;
        if (f.err || f.ext || f.rtr) { ++stats_.unknown; continue; }
        if (f.id == kCobNmt) {
          if (f.len != 2) { ++stats_.bad_frames; continue; }
          const auto cmd = static_cast<NmtCommand>(f.data[0]);
          for (auto& nd : nodes_) {
            if (nd->bus_ix != static_cast<int>(bi) || (f.data[1] != 0 && f.data[1] != nd->id)) continue;
            switch (cmd) {
              case NmtCommand::Start: nd->state = NmtState::Operational; break;
              case NmtCommand::Stop: nd->state = NmtState::Stopped; break;
              case NmtCommand::PreOperational: nd->state = NmtState::PreOperational; break;
              case NmtCommand::ResetNode:
              case NmtCommand::ResetComm:
                nd->reset_od();
                nd->state = NmtState::PreOperational;
                (void)bus->send(heartbeat_frame(nd->id, NmtState::BootUp));
                nd->next_hb_ns = now_ns;
                break;
              default: ++stats_.bad_frames; break;
            }
          }
          continue;
        }
        if (f.id == kCobSync) {
          if (f.len != 0) { ++stats_.bad_frames; continue; }
          // One SYNC source steps the machine: the first bus. SYNCs on the others only pace
          // those buses' PDOs, which go out with the first bus's.
          if (bi == 0) {
            step(now_ns, true);
            ++syncs;
          }
          continue;
        }
        bool handled = false;
        for (auto& nd : nodes_) {
          if (nd->bus_ix != static_cast<int>(bi)) continue;
          if (f.id == kCobSdoRx + nd->id) {
            Frame resp;
            ++stats_.sdo;
            if (nd->state != NmtState::Stopped && nd->sdo.on_frame(f, resp)) (void)bus->send(resp);
            handled = true;
            break;
          }
          if (nd->master_id != 0 && f.id == kCobHeartbeat + nd->master_id) {
            nd->last_master_ns = now_ns;
            if (nd->master_lost) {
              nd->master_lost = false;
              (void)bus->send(emcy_frame(nd->id, Emcy{kEmcyReset, 0, {}}));
              ++stats_.emcy;
            }
            handled = true;
            continue;  // every node of this bus consumes the master's heartbeat
          }
          for (auto& r : nd->rpdo) {
            if (!r.valid || f.id != r.cob) continue;
            handled = true;
            if (nd->state != NmtState::Operational) break;
            if (f.len != r.len) {
              ++stats_.bad_frames;
              (void)bus->send(emcy_frame(nd->id, Emcy{kEmcyPdoLength, 0x11, {}}));
              ++stats_.emcy;
              break;
            }
            r.latched = f.data;
            r.pending = true;
            ++stats_.rpdo;
            break;
          }
          if (handled && f.id != kCobHeartbeat + nd->master_id) break;
        }
        if (!handled) ++stats_.unknown;
      }
    }
  }
  for (auto& nd : nodes_) {
    Bus* bus = buses_[static_cast<std::size_t>(nd->bus_ix)];
    if (nd->hb_ns > 0 && now_ns >= nd->next_hb_ns) {
      (void)bus->send(heartbeat_frame(nd->id, nd->state));
      nd->next_hb_ns = std::max(nd->next_hb_ns + nd->hb_ns, now_ns - nd->hb_ns);
    }
    if (nd->consumer_ns > 0 && nd->last_master_ns >= 0 && !nd->master_lost && now_ns - nd->last_master_ns > nd->consumer_ns) {
      nd->master_lost = true;
      ++stats_.master_lost;
      (void)bus->send(emcy_frame(nd->id, Emcy{kEmcyHeartbeat, 0x11, {}}));
      ++stats_.emcy;
    }
  }
  return syncs;
}

void EmulatedMachine::free_step(std::int64_t now_ns) { step(now_ns, false); }

void EmulatedMachine::step(std::int64_t now_ns, bool from_sync) {
  ScanInfo si;
  si.k = syncs_;
  si.t = static_cast<double>(syncs_) * opt_.period;
  si.dt = opt_.period;
  si.t_ns = static_cast<std::int64_t>(std::llround(si.t * 1e9));
  if (from_sync) last_sync_ns_ = now_ns;
  for (auto& nd : nodes_) nd->latch_to_od();
  // CiA 301 §7.2.2.2: at a SYNC a synchronous TPDO samples its inputs; RPDO data received
  // since the previous SYNC takes effect. The plant is sampled first, then driven for a period.
  const IoStatus st = plant_->read(si);
  for (std::size_t ci = 0; ci < map_.channels.size(); ++ci) {
    const auto& c = map_.channels[ci];
    if (c.to_machine) continue;
    const auto v = plant_->image(plant_ch_[ci]);
    for (std::size_t e = 0; e < c.objs.size(); ++e) {
      const ObjRef& r = c.objs[e];
      auto& nd = *nodes_[static_cast<std::size_t>(r.node_ix)];
      OdEntry* o = nd.od.find(r.index, r.sub);
      if (!o) continue;
      const int nb = static_cast<int>(o->bytes.size());
      if (r.bit >= 0) {
        std::uint64_t raw = get_le(o->bytes.data(), nb);
        raw = v[e] > 0.5 ? (raw | (1u << r.bit)) : (raw & ~(std::uint64_t{1} << r.bit));
        put_le(o->bytes.data(), nb, raw);
      } else {
        put_le(o->bytes.data(), nb, encode_value(r.type, (v[e] - c.offset_of(e)) / c.scale_of(e)));
      }
    }
  }
  if (from_sync) {
    for (auto& nd : nodes_) {
      if (nd->state != NmtState::Operational) continue;
      Bus* bus = buses_[static_cast<std::size_t>(nd->bus_ix)];
      for (auto& t : nd->tpdo) {
        if (!t.valid || t.ents.empty()) continue;
        // Transmission types 1..240: every n-th SYNC; 0 (acyclic synchronous) and the event
        // types 254/255 are sent at every SYNC by these nodes.
        const int every = t.trans >= 1 && t.trans <= 240 ? t.trans : 1;
        if (++t.count < every) continue;
        t.count = 0;
        (void)bus->send(nd->tpdo_frame(t));
        ++stats_.tpdo;
      }
    }
  }
  const bool fault = st == IoStatus::Failed || plant_->fault_requested();
  if (fault != plant_fault_ && !nodes_.empty()) {
    plant_fault_ = fault;
    auto& nd = *nodes_.front();
    (void)buses_[static_cast<std::size_t>(nd.bus_ix)]->send(emcy_frame(nd.id, Emcy{fault ? kEmcyDevice : kEmcyReset, static_cast<std::uint8_t>(fault ? 0x01 : 0), {}}));
    ++stats_.emcy;
  }
  for (std::size_t ci = 0; ci < map_.channels.size(); ++ci) {
    const auto& c = map_.channels[ci];
    if (!c.to_machine) continue;
    auto v = plant_->image(plant_ch_[ci]);
    for (std::size_t e = 0; e < c.objs.size(); ++e) {
      const ObjRef& r = c.objs[e];
      double counts = 0;
      if (nodes_[static_cast<std::size_t>(r.node_ix)]->output_counts(r, counts)) v[e] = c.offset_of(e) + c.scale_of(e) * counts;
    }
  }
  (void)plant_->write(si);
  ++syncs_;
}

}  // namespace plcrt::can
