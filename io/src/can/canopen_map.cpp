// The bus map of a machine (nodes, channels, objects), its PDO layout and its bus load.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/io/can/socketcan.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::can {

namespace {

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04Xh", v);
  return b;
}

std::string dir_of(const SourceMark& m, const std::string& base_dir) {
  if (m.file && !m.file->empty() && m.file->front() != '<') {
    const auto p = std::filesystem::path(*m.file).parent_path();
    return p.string();
  }
  return base_dir;
}

bool check_keys(const Node& n, const std::vector<std::string>& allowed, const std::string& what, Diagnostics& d) {
  bool ok = true;
  for (const auto& e : n.entries()) {
    if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
    std::string msg = "unknown key '" + e.key + "' in " + what + " (expected " + quoted_list(allowed) + ")";
    const std::string s = closest_match(e.key, allowed);
    if (!s.empty()) msg += "; did you mean '" + s + "'?";
    d.error(e.key_mark, msg);
    ok = false;
  }
  return ok;
}

bool quantity(const Node& v, const std::string& unit, double& out, const std::string& what, Diagnostics& d) {
  if (!v.is_scalar()) {
    d.error(v.mark(), what + ": expected a number or a quantity in " + unit + ", found a " + v.kind_name());
    return false;
  }
  std::string err;
  if (!parse_quantity(v.text(), unit, out, err) || !std::isfinite(out)) {
    d.error(v.mark(), what + ": " + (err.empty() ? "expected a finite number" : err));
    return false;
  }
  return true;
}

// Parses the object part of "node.object" for node `n`.
bool parse_object(const std::string& text, const MapNode& n, ObjRef& r, Diagnostics& d, const SourceMark& m) {
  auto profile_index = [&](const std::string& prefix, int& k) {
    if (text.rfind(prefix, 0) != 0 || text.size() == prefix.size()) return false;
    const std::string num = text.substr(prefix.size());
    if (!std::all_of(num.begin(), num.end(), [](char c) { return c >= '0' && c <= '9'; }) || num.size() > 2) return false;
    k = std::stoi(num);
    return true;
  };
  int k = 0;
  if (n.profile == 401) {
    if (profile_index("ai", k) && k >= 1 && k <= 254) { r.index = 0x6401; r.sub = static_cast<std::uint8_t>(k); return true; }
    if (profile_index("ao", k) && k >= 1 && k <= 254) { r.index = 0x6411; r.sub = static_cast<std::uint8_t>(k); return true; }
    if (profile_index("di", k) && k >= 1 && k <= 8) { r.index = 0x6000; r.sub = 1; r.bit = k - 1; return true; }
    if (profile_index("do", k) && k >= 1 && k <= 8) { r.index = 0x6200; r.sub = 1; r.bit = k - 1; return true; }
  }
  if (n.profile == 406) {
    if (text == "position") { r.index = 0x6004; r.sub = 0; return true; }
    if (text == "speed") { r.index = 0x6030; r.sub = 1; return true; }
  }
  // index[.sub] in hex, with or without 0x
  std::string idx = text, sub = "0";
  if (const auto dot = text.find('.'); dot != std::string::npos) {
    idx = text.substr(0, dot);
    sub = text.substr(dot + 1);
  }
  auto hexval = [](std::string s, unsigned long max, unsigned long& out) {
    if (s.rfind("0x", 0) == 0 || s.rfind("0X", 0) == 0) s = s.substr(2);
    if (s.empty() || s.size() > 4 || !std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; }))
      return false;
    out = std::stoul(s, nullptr, 16);
    return out <= max;
  };
  unsigned long iv = 0, sv = 0;
  if (hexval(idx, 0xFFFF, iv) && hexval(sub, 0xFF, sv) && idx.size() >= 4) {
    r.index = static_cast<std::uint16_t>(iv);
    r.sub = static_cast<std::uint8_t>(sv);
    return true;
  }
  std::string names = n.profile == 401 ? "ai1..ai8, ao1..ao8, di1..di8, do1..do8 (CiA 401), "
                      : n.profile == 406 ? "position, speed (CiA 406), "
                                         : "";
  d.error(m, "object '" + text + "' of node '" + n.name + "': expected " + names + "or an index and sub-index in hex like 6401.1 or 0x2000.3");
  return false;
}

}  // namespace

int CanMap::node_index(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

bool parse_can_map(const Node& map, const std::string& base_dir, CanMap& out, Diagnostics& d) {
  const std::size_t errors_before = d.error_count();
  if (!map.is_map()) {
    d.error(map.mark(), std::string("a CAN map: expected a mapping with 'nodes' and 'channels', found a ") + map.kind_name());
    return false;
  }
  check_keys(map, {"nodes", "channels"}, "a CAN map", d);
  const Node* nodes = map.find("nodes");
  const Node* channels = map.find("channels");
  if (!nodes || !nodes->is_map() || nodes->entries().empty()) {
    d.error(nodes ? nodes->mark() : map.mark(), "a CAN map needs 'nodes': a mapping of node names to {id, eds}");
    return false;
  }
  if (!channels || !channels->is_map() || channels->entries().empty()) {
    d.error(channels ? channels->mark() : map.mark(), "a CAN map needs 'channels': a mapping of channel names to {to: [...]} or {from: [...]}");
    return false;
  }
  std::set<std::pair<std::string, int>> ids;
  for (const auto& e : nodes->entries()) {
    MapNode n;
    n.name = e.key;
    n.mark = e.key_mark;
    const Node& v = e.value;
    if (!v.is_map()) {
      d.error(v.mark(), "node '" + e.key + "': expected a mapping {id: 1..127, eds: FILE}, found a " + v.kind_name());
      continue;
    }
    check_keys(v, {"id", "eds", "bus"}, "node '" + e.key + "'", d);
    const Node* id = v.find("id");
    long long idv = 0;
    if (!id || !id->as_int(idv) || idv < 1 || idv > 127) {
      d.error(id ? id->mark() : v.mark(), "node '" + e.key + "': 'id' must be a CANopen node id 1..127" +
                                              (id && id->is_scalar() ? ", found '" + id->text() + "'" : std::string()));
      continue;
    }
    n.id = static_cast<int>(idv);
    if (const Node* b = v.find("bus")) {
      if (!b->is_scalar() || b->text().empty()) { d.error(b->mark(), "node '" + e.key + "': 'bus' must be a bus name"); continue; }
      n.bus = b->text();
    }
    if (!ids.insert({n.bus, n.id}).second) {
      d.error(id->mark(), "node '" + e.key + "': node id " + std::to_string(n.id) + " is already used on bus '" + n.bus + "'");
      continue;
    }
    const Node* eds = v.find("eds");
    if (!eds || !eds->is_scalar() || eds->text().empty()) {
      d.error(eds ? eds->mark() : v.mark(), "node '" + e.key + "': 'eds' must name the device's EDS or DCF file");
      continue;
    }
    std::filesystem::path p(eds->text());
    if (p.is_relative()) p = std::filesystem::path(dir_of(eds->mark(), base_dir)) / p;
    n.eds_path = p.lexically_normal().string();
    if (!load_eds(n.eds_path, n.eds, d, n.id)) continue;
    if (auto t = n.eds.integer_default(0x1000, 0)) n.profile = static_cast<int>(*t & 0xFFFF);
    if (std::find(out.buses.begin(), out.buses.end(), n.bus) == out.buses.end()) out.buses.push_back(n.bus);
    out.nodes.push_back(std::move(n));
  }
  if (d.error_count() != errors_before) return false;
  for (const auto& e : channels->entries()) {
    MapChannel c;
    c.name = e.key;
    c.mark = e.key_mark;
    const Node& v = e.value;
    const std::string what = "channel '" + e.key + "'";
    if (!v.is_map()) {
      d.error(v.mark(), what + ": expected a mapping {to: [node.object, ...]} or {from: [...]}, found a " + v.kind_name());
      continue;
    }
    check_keys(v, {"to", "from", "scale", "offset", "unit", "safe"}, what, d);
    const Node* to = v.find("to");
    const Node* from = v.find("from");
    if ((to != nullptr) == (from != nullptr)) {
      d.error(v.mark(), what + ": give exactly one of 'to' (towards the machine) or 'from' (from the machine)");
      continue;
    }
    c.to_machine = to != nullptr;
    const Node& list = to ? *to : *from;
    if (const Node* u = v.find("unit")) {
      std::string err;
      if (!u->is_scalar() || !parse_unit(u->text(), &err)) {
        d.error(u->mark(), what + ": 'unit' " + (err.empty() ? "must be a unit like V, Pa, m" : err));
        continue;
      }
      c.unit = u->text();
    }
    // A quantity, or a list of them (one per object; a list's elements are taken as SI when
    // the channel's unit is "1", as for a pose of radians and metres).
    auto quantities = [&](const Node& s, double& one, std::vector<double>& many, const char* key) {
      if (!s.is_list()) return quantity(s, c.unit, one, what + " " + key, d);
      for (const Node& x : s.items()) {
        double q = 0;
        if (!quantity(x, c.unit, q, what + " " + key, d)) return false;
        many.push_back(q);
      }
      return true;
    };
    if (const Node* s = v.find("scale")) {
      if (!quantities(*s, c.scale, c.scales, "scale")) continue;
      if (c.scale == 0 || std::find(c.scales.begin(), c.scales.end(), 0.0) != c.scales.end()) {
        d.error(s->mark(), what + ": 'scale' must not be zero");
        continue;
      }
      c.scale_given = true;
    }
    if (const Node* s = v.find("offset"); s && !quantities(*s, c.offset, c.offsets, "offset")) continue;
    if (const Node* s = v.find("safe")) {
      if (!c.to_machine) { d.error(s->mark(), what + ": 'safe' is for channels towards the machine ('to')"); continue; }
      if (!quantity(*s, c.unit, c.safe, what + " safe", d)) continue;
    }
    std::vector<Node> items;
    if (list.is_scalar()) items.push_back(list);
    else if (list.is_list()) items = list.items();
    if (items.empty() || items.size() > 64) {
      d.error(list.mark(), what + ": expected a list of 1..64 objects like io.ai1 or enc1.position");
      continue;
    }
    bool ok = true;
    for (const Node& it : items) {
      ObjRef r;
      r.mark = it.mark();
      const std::string t = it.is_scalar() ? it.text() : "";
      const auto dot = t.find('.');
      if (dot == std::string::npos || dot == 0) {
        d.error(it.mark(), what + ": expected node.object (like io.ai1), found '" + t + "'");
        ok = false;
        continue;
      }
      r.node = t.substr(0, dot);
      r.node_ix = out.node_index(r.node);
      if (r.node_ix < 0) {
        std::vector<std::string> names;
        for (const auto& n : out.nodes) names.push_back(n.name);
        std::string msg = what + ": unknown node '" + r.node + "'";
        const std::string s = closest_match(r.node, names);
        msg += s.empty() ? " (the map's nodes: " + quoted_list(names, " and ") + ")" : "; did you mean '" + s + "'?";
        d.error(it.mark(), msg);
        ok = false;
        continue;
      }
      const MapNode& n = out.nodes[static_cast<std::size_t>(r.node_ix)];
      if (!parse_object(t.substr(dot + 1), n, r, d, it.mark())) { ok = false; continue; }
      const EdsObject* o = n.eds.find(r.index, r.sub);
      const std::string obj = hex4(r.index) + " sub " + std::to_string(r.sub);
      if (!o) {
        d.error(it.mark(), what + ": node '" + n.name + "' has no object " + obj + " in " + n.eds_path);
        ok = false;
        continue;
      }
      r.type = o->type;
      r.bits = data_type_bits(o->type);
      if (!o->pdo_mapping) {
        d.error(it.mark(), what + ": object " + obj + " ('" + o->name + "') of node '" + n.name + "' cannot be mapped to a PDO (its EDS says PDOMapping=0)");
        ok = false;
      } else if (r.bits <= 0 || r.bits % 8 != 0 || r.bits > 64) {
        d.error(it.mark(), what + ": object " + obj + " is a " + data_type_name(o->type) + "; a PDO carries whole numbers of bytes here");
        ok = false;
      } else if (r.bit >= 0 && r.bits != 8) {
        d.error(it.mark(), what + ": a digital channel needs an 8-bit object, " + obj + " is a " + data_type_name(o->type));
        ok = false;
      } else if (c.to_machine ? !writable(o->access) : !readable(o->access)) {
        d.error(it.mark(), what + ": object " + obj + " of node '" + n.name + "' is " + access_name(o->access) + ", a '" + (c.to_machine ? "to" : "from") +
                               "' channel needs it " + (c.to_machine ? "writable" : "readable"));
        ok = false;
      }
      c.objs.push_back(r);
    }
    if (!ok) continue;
    for (const auto* per : {&c.scales, &c.offsets})
      if (!per->empty() && per->size() != c.objs.size()) {
        d.error(c.mark, what + ": " + std::to_string(per->size()) + (per == &c.scales ? " scales" : " offsets") + " for " +
                            std::to_string(c.objs.size()) + " objects: give one, or one per object");
        ok = false;
      }
    if (!ok) continue;
    // A CiA 406 position without a scale: the step the EDS declares (6005h sub 1, nanometres).
    if (!c.scale_given) {
      const ObjRef& r0 = c.objs.front();
      const MapNode& n0 = out.nodes[static_cast<std::size_t>(r0.node_ix)];
      if (n0.profile == 406 && r0.index == 0x6004) {
        if (auto step = n0.eds.integer_default(0x6005, 1); step && *step > 0) c.scale = static_cast<double>(*step) * 1e-9;
      }
    }
    for (const auto& r : c.objs) {
      for (const auto& other : out.channels)
        for (const auto& q : other.objs)
          if (q.node_ix == r.node_ix && q.index == r.index && q.sub == r.sub && q.bit == r.bit) {
            d.error(r.mark, what + ": object " + hex4(r.index) + " sub " + std::to_string(r.sub) + " of node '" + r.node +
                                "' is already channel '" + other.name + "'");
            ok = false;
          }
    }
    if (ok) out.channels.push_back(std::move(c));
  }
  return d.error_count() == errors_before;
}

bool layout_pdos(const CanMap& m, std::vector<PdoLayout>& tpdos, std::vector<PdoLayout>& rpdos, Diagnostics& d, const SourceMark& where) {
  tpdos.clear();
  rpdos.clear();
  bool ok = true;
  for (int dir = 0; dir < 2; ++dir) {
    const bool to = dir == 1;
    auto& out = to ? rpdos : tpdos;
    for (std::size_t ni = 0; ni < m.nodes.size(); ++ni) {
      std::vector<PdoLayout> mine;
      // (index, sub) -> (pdo, byte) of objects already placed: digital bits share their byte
      std::vector<std::pair<std::pair<std::uint16_t, std::uint8_t>, std::pair<int, int>>> placed;
      for (std::size_t ci = 0; ci < m.channels.size(); ++ci) {
        const auto& c = m.channels[ci];
        if (c.to_machine != to) continue;
        for (std::size_t e = 0; e < c.objs.size(); ++e) {
          const ObjRef& r = c.objs[e];
          if (r.node_ix != static_cast<int>(ni)) continue;
          PdoSlot s;
          s.channel = static_cast<int>(ci);
          s.element = static_cast<int>(e);
          s.bytes = r.bits / 8;
          s.bit = r.bit;
          s.type = r.type;
          int pdo = -1, byte = 0;
          for (const auto& pl : placed)
            if (pl.first == std::make_pair(r.index, r.sub)) { pdo = pl.second.first; byte = pl.second.second; }
          if (pdo < 0) {
            if (mine.empty() || mine.back().len + s.bytes > 8) {
              PdoLayout l;
              l.node_ix = static_cast<int>(ni);
              l.number = static_cast<int>(mine.size());
              mine.push_back(l);
            }
            auto& l = mine.back();
            pdo = static_cast<int>(mine.size()) - 1;
            byte = l.len;
            l.len += s.bytes;
            l.mapping.push_back({r.index, r.sub, static_cast<std::uint8_t>(r.bits)});
            placed.push_back({{r.index, r.sub}, {pdo, byte}});
          }
          s.byte = byte;
          mine[static_cast<std::size_t>(pdo)].slots.push_back(s);
        }
      }
      const auto& n = m.nodes[ni];
      if (mine.size() > 4) {
        d.error(where, "node '" + n.name + "' needs " + std::to_string(mine.size()) + (to ? " RPDOs" : " TPDOs") +
                           " for its channels; the predefined connection set has 4: split its channels across two nodes");
        ok = false;
        continue;
      }
      for (auto& l : mine) {
        l.cob = (to ? kCobRpdo : kCobTpdo)[l.number] + static_cast<std::uint32_t>(n.id);
        out.push_back(std::move(l));
      }
    }
  }
  return ok;
}

std::vector<BusLoad> bus_load(const CanMap& m, const std::vector<PdoLayout>& tpdos, const std::vector<PdoLayout>& rpdos, double period,
                              double bitrate, double heartbeat, bool master_heartbeat) {
  std::vector<BusLoad> out;
  for (const auto& b : m.buses) {
    BusLoad l;
    l.bus = b;
    l.capacity_bits = bitrate * period;
    l.bits_per_period = frame_bits(0);  // SYNC
    l.frames_per_period = 1;
    const double hb_share = heartbeat > 0 ? period / heartbeat : 0.0;
    int nodes = 0;
    for (const auto& n : m.nodes) nodes += n.bus == b ? 1 : 0;
    l.bits_per_period += (nodes + (master_heartbeat ? 1 : 0)) * frame_bits(1) * hb_share;
    for (const auto* set : {&tpdos, &rpdos})
      for (const auto& p : *set)
        if (m.nodes[static_cast<std::size_t>(p.node_ix)].bus == b) {
          l.bits_per_period += frame_bits(p.len);
          ++l.frames_per_period;
        }
    out.push_back(l);
  }
  return out;
}

bool open_bus(const std::string& iface, std::uint32_t bitrate, OpenBus& out, std::string& error, bool private_hub) {
  if (iface.rfind("mem:", 0) == 0) {
    if (iface.size() == 4) { error = "'mem:' needs a name (mem:field)"; return false; }
    out.hub = private_hub ? std::make_shared<MemHub>(iface.substr(4), bitrate) : mem_hub(iface.substr(4), bitrate);
    out.bus = &out.hub->endpoint();
    return true;
  }
#if PLCRT_WITH_SOCKETCAN
  SocketCanOptions o;
  o.iface = iface;
  o.bitrate = bitrate;
  auto b = SocketCanBus::open(o, error);
  if (!b) return false;
  out.bus = b.get();
  out.owned = std::move(b);
  return true;
#else
  (void)bitrate;
  error = "interface '" + iface + "': this plcrt is built without SocketCAN (-DPLCRT_WITH_SOCKETCAN=OFF); only in-memory buses (mem:NAME) are there";
  return false;
#endif
}

}  // namespace plcrt::can
