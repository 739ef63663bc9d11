#include "plcrt/diagrams/station.hpp"

#include <cctype>
#include <filesystem>

#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string>& station_keys() {
  static const std::vector<std::string> k{"station", "doc", "diagram", "set", "io", "realtime", "stats", "trace", "retain", "dds"};
  return k;
}
const std::vector<std::string>& realtime_keys() {
  static const std::vector<std::string> k{"priority", "cpu", "lock_memory", "overrun", "fault_after", "watchdog_periods",
                                          "require_rt"};
  return k;
}

bool read_int(const Node& n, long long lo, long long hi, const std::string& what, int& out, Diagnostics& diag) {
  long long v = 0;
  if (!n.is_scalar() || !n.as_int(v)) {
    diag.error(n.mark(), what + ": expected an integer, found " + (n.is_scalar() ? "'" + n.text() + "'" : std::string("a ") + n.kind_name()));
    return false;
  }
  if (v < lo || v > hi) {
    diag.error(n.mark(), what + ": " + std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool read_bool(const Node& n, const std::string& what, bool& out, Diagnostics& diag) {
  if (!n.is_scalar() || !n.as_bool(out)) {
    diag.error(n.mark(), what + ": expected true or false");
    return false;
  }
  return true;
}

bool read_text(const Node& n, const std::string& what, std::string& out, Diagnostics& diag) {
  if (!n.is_scalar() || n.text().empty()) {
    diag.error(n.mark(), what + ": expected a text, found " + (n.is_scalar() ? "nothing" : std::string("a ") + n.kind_name()));
    return false;
  }
  out = n.text();
  return true;
}

std::string resolve(const std::string& base, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(base) / p).lexically_normal().string();
}

// `dds.security` and `dds.identity`: both or neither; the folder and every file of the
// identity there (a missing one is an error here, at load time, so `plcrt check` finds it
// without joining a domain).
void read_dds_security(const Node& dds, const std::string& base, StationSpec::Dds& out, Diagnostics& diag) {
  const Node* sec = dds.find("security");
  const Node* id = dds.find("identity");
  if (!sec && !id) return;
  if (!sec) {
    diag.error(id->mark(), "'dds.identity' needs 'dds.security: DIR', the folder tools/dds_certs.sh made (relative to the station file)");
    return;
  }
  if (!id) {
    diag.error(sec->mark(), "'dds.security' needs 'dds.identity: NAME', this station's identity in that folder (tools/dds_certs.sh DIR NAME makes DIR/NAME/)");
    return;
  }
  std::string dir, name;
  const bool ok_dir = read_text(*sec, "'dds.security'", dir, diag);
  const bool ok_name = read_text(*id, "'dds.identity'", name, diag);
  if (!ok_dir || !ok_name) return;
  if (!is_dds_identity_name(name)) {
    diag.error(id->mark(), "'dds.identity': '" + name + "' is not an identity name; expected letters, digits, '_', '-' and '.', "
                           "starting with a letter or digit (as tools/dds_certs.sh takes them)");
    return;
  }
  // The domain ids a governance or permissions document can name: 0..230 (the XML schema of
  // DDS-SECURITY 1.1, which Cyclone's parser follows), two fewer than DDS itself has.
  if (out.domain > 230) {
    const Node* d = dds.find("domain");
    diag.error(d ? d->mark() : sec->mark(), "'dds.domain': " + std::to_string(out.domain) +
                                                " is outside 0..230, the domains DDS Security's governance and permissions documents can name");
    return;
  }
  dir = resolve(base, dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    diag.error(sec->mark(), "'dds.security': " + std::string(fs::exists(dir, ec) ? "'" + dir + "' is not a folder" : "no folder '" + dir + "'") +
                                "; expected the folder tools/dds_certs.sh makes (tools/dds_certs.sh " + dir + " " + name + ")");
    return;
  }
  const DdsSecurityFiles f = dds_security_files(dir, name);
  auto listed = [](const std::vector<std::string>& v) {
    std::string all;
    for (std::size_t i = 0; i < v.size(); ++i) all += (i == 0 ? "" : i + 1 == v.size() ? " and " : ", ") + v[i];
    return all;
  };
  const auto of_dir = missing_dds_security_files(f, false);
  if (!of_dir.empty())
    diag.error(sec->mark(), "'dds.security': '" + dir + "' lacks " + listed(of_dir) + "; expected the output of tools/dds_certs.sh " + dir + " NAME...");
  const auto of_id = missing_dds_security_files(f, true);
  if (!of_id.empty())
    diag.error(id->mark(), "'dds.identity': identity '" + name + "' lacks " + listed(of_id) + "; tools/dds_certs.sh " + dir + " " + name +
                               " makes it (with the CA already in that folder)");
  if (!of_dir.empty() || !of_id.empty()) return;
  // The key is the identity: a key others can read is another's identity too.
  const auto perms = fs::status(f.private_key, ec).permissions();
  if (!ec && (perms & (fs::perms::group_read | fs::perms::others_read)) != fs::perms::none)
    diag.warning(id->mark(), "'dds.identity': the private key " + f.private_key + " is readable by other users; chmod 600 it");
  out.security = f;
}

}  // namespace

DdsSecurityFiles dds_security_files(const std::string& dir, const std::string& identity) {
  const fs::path d(dir), i = d / identity;
  DdsSecurityFiles f;
  f.dir = dir;
  f.identity = identity;
  f.identity_ca = (d / "identity_ca.pem").string();
  f.permissions_ca = (d / "permissions_ca.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.certificate = (i / "identity.pem").string();
  f.private_key = (i / "identity.key").string();
  f.permissions = (i / "permissions.p7s").string();
  return f;
}

std::vector<std::string> missing_dds_security_files(const DdsSecurityFiles& f, bool identity) {
  std::vector<std::string> out;
  auto need = [&](const char* what, const std::string& p) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) out.push_back(std::string("the ") + what + " " + p);
  };
  if (identity) {
    need("identity certificate", f.certificate);
    need("private key", f.private_key);
    need("signed permissions", f.permissions);
  } else {
    need("identity CA certificate", f.identity_ca);
    need("permissions CA certificate", f.permissions_ca);
    need("signed governance", f.governance);
  }
  return out;
}

bool is_dds_identity_name(const std::string& name) {
  if (name.empty() || !std::isalnum(static_cast<unsigned char>(name[0]))) return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
  return true;
}

bool is_station_file(const std::string& path) {
  const std::string suffix = ".station.yaml";
  return path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool load_station(const std::string& path, StationSpec& out, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  Node root;
  if (!read_yaml_file(path, root, diag)) return false;
  out = StationSpec();
  out.path = path;
  if (!root.is_map()) {
    diag.error(root.mark(), "a station file is a mapping with 'diagram:' and optional 'io:', 'set:', 'realtime:', 'stats:', "
                            "'trace:'; found a " + std::string(root.kind_name()));
    return false;
  }
  check_keys(root, station_keys(), "the station file", diag);
  const std::string base = fs::path(path).parent_path().string();
  std::string fname = fs::path(path).filename().string();
  out.name = fname.substr(0, fname.size() - std::string(".station.yaml").size());
  if (const Node* n = root.find("station")) read_text(*n, "'station'", out.name, diag);
  if (const Node* n = root.find("diagram")) {
    std::string d;
    if (read_text(*n, "'diagram'", d, diag)) out.diagram = resolve(base, d);
    out.diagram_mark = n->mark();
  } else {
    diag.error(root.mark(), "the station file names no diagram; add 'diagram: path/to/diagram.yaml' (relative to the station file)");
  }
  if (const Node* n = root.find("set")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'set': expected a mapping of block.param: value");
    } else {
      for (const auto& e : n->entries()) {
        if (e.key.find('.') == std::string::npos) {
          diag.error(e.key_mark, "'set': '" + e.key + "' is not block.param (like pid.kp)");
          continue;
        }
        out.sets.emplace_back(e.key, e.value);
      }
    }
  }
  if (const Node* n = root.find("io")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'io': expected a mapping of module name: {type: ..., parameters}");
    } else {
      for (const auto& e : n->entries()) {
        if (!e.value.is_map() || !e.value.find("type")) {
          diag.error(e.value.mark(), "'io." + e.key + "': expected a mapping with 'type:' and the module's parameters");
          continue;
        }
        if (e.value.find("in")) {
          diag.error(e.value.find_entry("in")->key_mark,
                     "'io." + e.key + "': the wiring ('in:') belongs to the diagram; a station rebinds a module's type and parameters only");
          continue;
        }
        out.io.push_back({e.key, e.key_mark, e.value});
      }
    }
  }
  if (const Node* n = root.find("realtime")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'realtime': expected a mapping");
    } else {
      check_keys(*n, realtime_keys(), "'realtime'", diag);
      int v = 0;
      bool b = false;
      std::string t;
      if (const Node* x = n->find("priority"); x && read_int(*x, 0, 99, "'realtime.priority'", v, diag)) out.realtime.priority = v;
      if (const Node* x = n->find("cpu"); x && read_int(*x, 0, 4095, "'realtime.cpu'", v, diag)) out.realtime.cpu = v;
      if (const Node* x = n->find("fault_after"); x && read_int(*x, 1, 1000000, "'realtime.fault_after'", v, diag))
        out.realtime.fault_after = v;
      if (const Node* x = n->find("watchdog_periods"); x && read_int(*x, 0, 1000000, "'realtime.watchdog_periods'", v, diag))
        out.realtime.watchdog_periods = v;
      if (const Node* x = n->find("lock_memory"); x && read_bool(*x, "'realtime.lock_memory'", b, diag)) out.realtime.lock_memory = b;
      if (const Node* x = n->find("require_rt"); x && read_bool(*x, "'realtime.require_rt'", b, diag)) out.realtime.require_rt = b;
      if (const Node* x = n->find("overrun"); x && read_text(*x, "'realtime.overrun'", t, diag)) {
        if (t != "log" && t != "skip" && t != "fault")
          diag.error(x->mark(), "'realtime.overrun': '" + t + "' is not a policy; expected 'log', 'skip' or 'fault'");
        else
          out.realtime.overrun = t;
      }
    }
  }
  if (const Node* n = root.find("stats")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'stats': expected a mapping with 'file:' and optional 'every:'");
    } else {
      check_keys(*n, {"file", "every"}, "'stats'", diag);
      std::string f;
      if (const Node* x = n->find("file"); x && read_text(*x, "'stats.file'", f, diag)) out.stats_file = resolve(base, f);
      double every = 0;
      if (const Node* x = n->find("every"); x && read_quantity(*x, "s", every, diag, "'stats.every'")) {
        if (!(every > 0) || every > 86400 * 365.0)
          diag.error(x->mark(), "'stats.every': expected a positive duration up to a year");
        else
          out.stats_every = every;
      }
    }
  }
  if (const Node* n = root.find("retain")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'retain': expected a mapping with 'file:' and optional 'period:'");
    } else {
      check_keys(*n, {"file", "period"}, "'retain'", diag);
      std::string f;
      if (const Node* x = n->find("file"); x && read_text(*x, "'retain.file'", f, diag)) out.retain_file = resolve(base, f);
      else if (!x) diag.error(n->mark(), "'retain' needs 'file:', the path of the retain file (e.g. /var/lib/plcrt/NAME.retain)");
      double period = 0;
      if (const Node* x = n->find("period"); x && read_quantity(*x, "s", period, diag, "'retain.period'")) {
        if (!(period >= 0.001) || period > 86400.0)
          diag.error(x->mark(), "'retain.period': expected a duration from 1 ms to a day, found " + x->text());
        else
          out.retain_period = period;
      }
    }
  }
  if (const Node* n = root.find("trace")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'trace': expected a mapping with 'file:', optional 'signals:' and 'decimate:'");
    } else {
      check_keys(*n, {"file", "signals", "decimate"}, "'trace'", diag);
      std::string f;
      if (const Node* x = n->find("file"); x && read_text(*x, "'trace.file'", f, diag)) out.trace_file = resolve(base, f);
      if (const Node* x = n->find("signals")) {
        if (!x->is_list()) diag.error(x->mark(), "'trace.signals': expected a list of signal names");
        else
          for (const auto& it : x->items()) {
            std::string s;
            if (read_text(it, "'trace.signals'", s, diag)) out.trace_signals.push_back(s);
          }
      }
      int dec = 1;
      if (const Node* x = n->find("decimate"); x && read_int(*x, 1, 1000000, "'trace.decimate'", dec, diag)) out.trace_decimate = dec;
    }
  }
  if (const Node* n = root.find("dds")) {
    if (!n->is_map()) {
      diag.error(n->mark(), "'dds': expected a mapping with 'domain:', 'telemetry:', 'writable:', 'forcible:', 'rate_limit:', "
                            "'security:', 'identity:'");
    } else {
      check_keys(*n, {"domain", "telemetry", "writable", "forcible", "rate_limit", "security", "identity"}, "'dds'", diag);
      out.dds.enabled = true;
      out.dds.mark = n->mark();
      // DDS domain ids run from 0 to 232 (the RTPS port mapping of the DDSI spec, 9.6.1.1).
      if (const Node* x = n->find("domain")) read_int(*x, 0, 232, "'dds.domain'", out.dds.domain, diag);
      auto names = [&](const Node& x, const std::string& what, std::vector<StationSpec::Named>& to) {
        if (!x.is_list()) {
          diag.error(x.mark(), what + ": expected a list of names");
          return;
        }
        for (const auto& it : x.items()) {
          std::string s;
          if (read_text(it, what, s, diag)) to.push_back({s, it.mark()});
        }
      };
      if (const Node* t = n->find("telemetry")) {
        if (!t->is_map()) {
          diag.error(t->mark(), "'dds.telemetry': expected a mapping with 'signals:', optional 'decimate:' and 'batch:'");
        } else {
          check_keys(*t, {"signals", "decimate", "batch"}, "'dds.telemetry'", diag);
          if (const Node* x = t->find("signals")) names(*x, "'dds.telemetry.signals'", out.dds.telemetry);
          if (const Node* x = t->find("decimate")) read_int(*x, 1, 1000000, "'dds.telemetry.decimate'", out.dds.decimate, diag);
          if (const Node* x = t->find("batch")) read_int(*x, 1, 10000, "'dds.telemetry.batch'", out.dds.batch, diag);
        }
      }
      if (const Node* x = n->find("writable")) names(*x, "'dds.writable'", out.dds.writable);
      if (const Node* x = n->find("forcible")) names(*x, "'dds.forcible'", out.dds.forcible);
      if (const Node* x = n->find("rate_limit")) {
        double r = 0;
        if (!x->is_scalar() || !x->as_double(r) || !(r >= 0.1 && r <= 10000))
          diag.error(x->mark(), "'dds.rate_limit': expected commands per second and client, from 0.1 to 10000; found " +
                                    (x->is_scalar() ? "'" + x->text() + "'" : std::string("a ") + x->kind_name()));
        else
          out.dds.rate_limit = r;
      }
      read_dds_security(*n, base, out.dds, diag);
    }
  }
  return diag.error_count() == before;
}

bool apply_station_io(const StationSpec& st, DiagramSpec& spec, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  for (const auto& b : st.io) {
    ModuleSpec* m = nullptr;
    std::vector<std::string> names;
    for (auto& ms : spec.modules) {
      names.push_back(ms.name);
      if (ms.name == b.module) m = &ms;
    }
    if (!m) {
      const std::string sug = closest_match(b.module, names);
      diag.error(b.mark, "the station rebinds module '" + b.module + "', which the diagram does not declare" +
                             (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                             (names.empty() ? std::string(" (the diagram has no I/O modules)") : " (modules: " + quoted_list(names, " and ") + ")"));
      continue;
    }
    const Node* type = b.spec.find("type");
    if (!type->is_scalar()) {
      diag.error(type->mark(), "'io." + b.module + ".type': expected a module type name");
      continue;
    }
    // The same type: the station's parameters override the diagram's one by one (a rig's
    // temperature, a card's serial number). Another type (the emulator replaced by a CANopen
    // node): the diagram's parameters belonged to the old type and are all replaced.
    const bool same_type = m->type == type->text();
    m->type = type->text();
    m->type_mark = type->mark();
    m->mark = b.mark;
    if (!same_type) m->params.clear();
    for (const auto& e : b.spec.entries()) {
      if (e.key == "type") continue;
      bool replaced = false;
      for (auto& old : m->params) {
        if (old.key == e.key) {
          old = {e.key, e.key_mark, e.value};
          replaced = true;
        }
      }
      if (!replaced) m->params.push_back({e.key, e.key_mark, e.value});
    }
    m->base_dir = fs::path(st.path).parent_path().string();
  }
  return diag.error_count() == before;
}

}  // namespace plcrt
