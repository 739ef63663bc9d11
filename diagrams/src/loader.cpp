#include "plcrt/diagrams/loader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_set>

#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt {
namespace fs = std::filesystem;

const std::vector<std::string>& diagram_top_keys() {
  static const std::vector<std::string> k = {"plcrt", "name", "doc", "period", "duration", "tasks",
                                             "subsystems", "blocks", "io", "metrics", "plots", "retain"};
  return k;
}
const std::vector<std::string>& block_reserved_keys() {
  static const std::vector<std::string> k = {"type", "in", "task", "doc"};
  return k;
}

bool read_quantity(const Node& n, const std::string& unit, double& out, Diagnostics& diag, const std::string& what) {
  if (!n.is_scalar()) {
    diag.error(n.mark(), what + ": expected a quantity in " + unit + " (e.g. " + unit_examples(unit) + "), found a " + n.kind_name());
    return false;
  }
  std::string err;
  if (!parse_quantity(n.text(), unit, out, err)) {
    diag.error(n.mark(), what + ": " + err);
    return false;
  }
  return true;
}

void check_keys(const Node& map, const std::vector<std::string>& allowed, const std::string& where, Diagnostics& diag) {
  for (const auto& e : map.entries()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == e.key;
    if (ok) continue;
    std::string sug = closest_match(e.key, allowed);
    diag.error(e.key_mark, "unknown key '" + e.key + "' in " + where + (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                               " (expected " + quoted_list(allowed) + ")");
  }
}

void check_window(const Node& map, double from, double to, const std::string& what, Diagnostics& diag) {
  if (from < 0) {
    const Node* f = map.find("from");
    diag.error(f ? f->mark() : map.mark(), what + ": 'from' is negative (" + format_seconds(from) + "); a run starts at t = 0");
  }
  if (map.find("to") && !(from <= to)) {
    const Node* t = map.find("to");
    diag.error(t->mark(), what + ": the window is reversed: 'to' " + format_seconds(to) + " is before 'from' " +
                              format_seconds(from) + "; expected from <= to");
  }
}

namespace {

std::string fmt_si(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

struct SubsystemDef {
  std::string name;
  const Node* node = nullptr;
  std::vector<std::string> inputs;
  std::vector<std::pair<std::string, const Node*>> params;  // default (nullptr = required)
};

struct Scope {
  std::string prefix;                       // "" at top level, "ax1/" inside instance ax1
  std::string subsystem;                    // name of the definition being expanded
  std::map<std::string, Node> params;       // $name -> value
  std::map<std::string, PortRef> inputs;    // $name -> outer source
  std::string task;                         // inherited task
  int depth = 0;
  const SubsystemDef* def = nullptr;        // the definition, for messages
};

class Loader {
 public:
  Loader(const Registry& reg, DiagramDoc& out, Diagnostics& diag) : reg_(reg), out_(out), diag_(diag) {}

  bool load(const Node& root, const std::string& path) {
    const std::size_t before = diag_.error_count();
    out_.path = path;
    base_dir_ = fs::path(path).parent_path().string();
    auto file = std::make_shared<const std::string>(path);
    if (root.is_null()) {
      diag_.error(root.mark().known() ? root.mark() : SourceMark{file, 1, 1},
                  "the file is empty; expected a mapping with a 'blocks' key");
      return false;
    }
    if (!root.is_map()) {
      diag_.error(root.mark(), std::string("expected a mapping with a 'blocks' key at the top level, found a ") + root.kind_name());
      return false;
    }
    check_keys(root, diagram_top_keys(), "the diagram", diag_);
    if (const Node* v = root.find("plcrt")) {
      long long ver = 0;
      if (!v->as_int(ver) || ver != 1) diag_.error(v->mark(), "format version '" + v->text() + "' is not supported; expected plcrt: 1");
    }
    out_.spec.mark = root.mark();
    if (const Node* n = root.find("name")) {
      if (!n->is_scalar()) diag_.error(n->mark(), "'name' must be text");
      else out_.spec.name = n->text();
    } else {
      out_.spec.name = fs::path(path).stem().string();
    }
    if (const Node* n = root.find("doc")) {
      if (!n->is_scalar()) diag_.error(n->mark(), "'doc' must be text");
      else out_.doc = n->text();
    }
    if (const Node* n = root.find("period")) {
      double p;
      if (read_quantity(*n, "s", p, diag_, "'period'")) {
        if (!(p > 0)) diag_.error(n->mark(), "'period' must be positive, found " + n->text());
        else if (p < kMinPeriod)
          diag_.error(n->mark(), "'period' " + n->text() + " is shorter than " + format_seconds(kMinPeriod) +
                                     "; no scan cycle can run that fast (expected e.g. '1 ms')");
        else if (p > kMaxPeriod)
          diag_.error(n->mark(), "'period' " + n->text() + " is longer than " + format_seconds(kMaxPeriod) +
                                     "; a scan cycle that slow is not a control loop (expected e.g. '1 ms')");
        else out_.spec.base_period = p;
      }
      out_.spec.period_mark = n->mark();
    } else {
      out_.spec.period_mark = root.mark();
    }
    if (const Node* n = root.find("duration")) {
      double d;
      if (read_quantity(*n, "s", d, diag_, "'duration'")) {
        std::int64_t scans = 0;
        std::string err;
        if (!(d > 0)) diag_.error(n->mark(), "'duration' must be positive, found " + n->text());
        else if (!whole_scans(d, out_.spec.base_period, kMaxRunScans, scans, err))
          diag_.error(n->mark(), "'duration' " + err);
        else out_.duration = d;
      }
    }
    if (const Node* n = root.find("tasks")) read_tasks(*n);
    if (const Node* n = root.find("subsystems")) read_subsystems(*n);
    const Node* blocks = root.find("blocks");
    if (!blocks) {
      diag_.error(root.mark(), "missing 'blocks': a diagram is a mapping with a 'blocks' key (block name -> {type: ..., in: ..., parameters})");
    } else if (!blocks->is_map()) {
      diag_.error(blocks->mark(), std::string("'blocks' must be a mapping of block name -> block, found a ") + blocks->kind_name());
    } else {
      Scope top;
      out_.spec.blocks.reserve(blocks->entries().size());
      for (const auto& e : blocks->entries()) add_block(e.key, e.key_mark, e.value, top);
    }
    if (const Node* n = root.find("io")) read_io(*n);
    if (const Node* n = root.find("metrics")) read_metrics(*n);
    if (const Node* n = root.find("plots")) read_plots(*n);
    if (const Node* n = root.find("retain")) read_retain(*n);
    resolve_aliases();
    for (const auto& [k, v] : aliases_) out_.aliases[k] = v.str();
    return diag_.error_count() == before;
  }

 private:
  void read_tasks(const Node& n) {
    if (!n.is_map()) {
      diag_.error(n.mark(), "'tasks' must be a mapping of task name -> period, like {slow: 10 ms} or "
                            "{planner: {period: 20 ms, thread: true}}");
      return;
    }
    for (const auto& e : n.entries()) {
      if (!is_identifier(e.key)) diag_.error(e.key_mark, "invalid task name '" + e.key + "'");
      if (!e.value.is_map()) {
        double p;
        if (read_quantity(e.value, "s", p, diag_, "period of task '" + e.key + "'"))
          out_.spec.tasks.push_back({e.key, p, e.key_mark});
        continue;
      }
      // The long form: {period: 10 ms, thread: true, priority: 30, cpu: 1}.
      const std::string what = "task '" + e.key + "'";
      check_keys(e.value, {"period", "thread", "priority", "cpu"}, what, diag_);
      TaskSpec t{e.key, 0, e.key_mark};
      const Node* per = e.value.find("period");
      if (!per) {
        diag_.error(e.value.mark(), what + ": 'period' is missing (like {period: 10 ms, thread: true})");
        continue;
      }
      bool ok = read_quantity(*per, "s", t.period, diag_, "period of " + what);
      if (const Node* x = e.value.find("thread")) {
        if (!x->is_scalar() || !x->as_bool(t.thread)) {
          diag_.error(x->mark(), what + ": 'thread' expects true or false, found " +
                                     (x->is_scalar() ? "'" + x->text() + "'" : std::string("a ") + x->kind_name()));
          ok = false;
        }
      }
      auto read_int_in = [&](const char* key, long long lo, long long hi, int& out) {
        const Node* x = e.value.find(key);
        if (!x) return;
        long long v = 0;
        if (!x->is_scalar() || !x->as_int(v) || v < lo || v > hi) {
          diag_.error(x->mark(), what + ": '" + key + "' expects an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                                     ", found " + (x->is_scalar() ? "'" + x->text() + "'" : std::string("a ") + x->kind_name()));
          ok = false;
          return;
        }
        out = static_cast<int>(v);
        if (!t.thread) {
          diag_.error(x->mark(), what + ": '" + key + "' is a setting of the task's own thread; add 'thread: true' or remove it");
          ok = false;
        }
      };
      read_int_in("priority", 1, 99, t.priority);
      read_int_in("cpu", 0, 4095, t.cpu);
      if (ok) out_.spec.tasks.push_back(t);
    }
  }

  void read_subsystems(const Node& n) {
    if (!n.is_map()) {
      diag_.error(n.mark(), "'subsystems' must be a mapping of name -> definition");
      return;
    }
    for (const auto& e : n.entries()) {
      SubsystemDef def;
      def.name = e.key;
      def.node = &e.value;
      if (e.key.find('.') != std::string::npos || !is_identifier(e.key)) {
        diag_.error(e.key_mark, "invalid subsystem name '" + e.key + "'; it may not contain '.' (dots are for block types)");
        continue;
      }
      if (!e.value.is_map()) {
        diag_.error(e.value.mark(), "subsystem '" + e.key + "' must be a mapping with 'blocks' (and 'inputs', 'outputs', 'params')");
        continue;
      }
      check_keys(e.value, {"doc", "inputs", "outputs", "params", "blocks"}, "subsystem '" + e.key + "'", diag_);
      if (const Node* in = e.value.find("inputs")) {
        if (!in->is_list()) diag_.error(in->mark(), "'inputs' of subsystem '" + e.key + "' must be a list of names");
        else
          for (const auto& i : in->items()) {
            if (!i.is_scalar() || !is_identifier(i.text())) diag_.error(i.mark(), "invalid input name");
            else def.inputs.push_back(i.text());
          }
      }
      if (const Node* ps = e.value.find("params")) {
        if (!ps->is_map()) diag_.error(ps->mark(), "'params' of subsystem '" + e.key + "' must be a mapping of name -> default (~ = required)");
        else
          for (const auto& p : ps->entries()) def.params.emplace_back(p.key, p.value.is_null() ? nullptr : &p.value);
      }
      const Node* bl = e.value.find("blocks");
      if (!bl || !bl->is_map()) diag_.error(bl ? bl->mark() : e.value.mark(), "subsystem '" + e.key + "' needs a 'blocks' mapping");
      if (const Node* o = e.value.find("outputs"); o && !o->is_map())
        diag_.error(o->mark(), "'outputs' of subsystem '" + e.key + "' must be a mapping of output name -> inner signal");
      if (reg_.find(e.key)) diag_.error(e.key_mark, "subsystem '" + e.key + "' has the name of a block type");
      subsystems_[e.key] = def;
    }
  }

  // Substitutes `$name` scalars by the instance's parameter values, recursively.
  Node substitute(const Node& n, const Scope& sc) {
    if (n.is_scalar() && !n.quoted() && n.text().size() > 1 && n.text()[0] == '$') {
      std::string key = n.text().substr(1);
      auto it = sc.params.find(key);
      if (it != sc.params.end()) return it->second;
      bool declared = false;
      if (sc.def) for (const auto& [k, v] : sc.def->params) declared = declared || k == key;
      if (declared) return n;  // missing at the instance: already reported there
      if (sc.subsystem.empty()) {
        diag_.error(n.mark(), "'" + n.text() + "' refers to a subsystem parameter, but this is not inside a subsystem");
      } else {
        std::vector<std::string> names;
        if (sc.def) for (const auto& [k, v] : sc.def->params) names.push_back("$" + k);
        diag_.error(n.mark(), "unknown parameter '" + n.text() + "' in subsystem '" + sc.subsystem + "'; parameters: " +
                                  quoted_list(names, " and "));
      }
      return n;
    }
    if (n.is_list()) {
      Node l = Node::list(n.mark());
      for (const auto& i : n.items()) l.push(substitute(i, sc));
      return l;
    }
    if (n.is_map()) {
      Node m = Node::map(n.mark());
      for (const auto& e : n.entries()) m.entries().push_back({e.key, e.key_mark, substitute(e.value, sc)});
      return m;
    }
    return n;
  }

  bool parse_ref(const Node& n, const Scope& sc, PortRef& out) {
    if (!n.is_scalar() || n.text().empty()) {
      diag_.error(n.mark(), std::string("expected a signal reference like 'block.port', found a ") + n.kind_name());
      return false;
    }
    const std::string& t = n.text();
    if (t[0] == '$') {
      auto it = sc.inputs.find(t.substr(1));
      bool declared = false;
      if (sc.def) for (const auto& i : sc.def->inputs) declared = declared || i == t.substr(1);
      if (it == sc.inputs.end() && declared) return false;  // not connected: reported at the instance
      if (it == sc.inputs.end()) {
        std::vector<std::string> names;
        if (sc.def) for (const auto& i : sc.def->inputs) names.push_back("$" + i);
        diag_.error(n.mark(), sc.subsystem.empty()
                                  ? "'" + t + "' refers to a subsystem input, but this is not inside a subsystem"
                                  : "unknown input '" + t + "' of subsystem '" + sc.subsystem + "'; inputs: " + quoted_list(names, " and "));
        return false;
      }
      out = it->second;
      return true;
    }
    auto dot = t.rfind('.');
    std::string b = dot == std::string::npos ? t : t.substr(0, dot);
    std::string p = dot == std::string::npos ? std::string() : t.substr(dot + 1);
    if (b.empty() || (dot != std::string::npos && p.empty()) || t.find(' ') != std::string::npos) {
      diag_.error(n.mark(), "malformed signal reference '" + t + "'; expected 'block.port' or 'block'");
      return false;
    }
    out = PortRef{sc.prefix + b, p, n.mark()};
    return true;
  }

  void parse_inputs(const Node& in, const Scope& sc, std::vector<InputSpec>& out) {
    auto one = [&](const Node& src, const std::string& port, int index) {
      PortRef r;
      if (!parse_ref(src, sc, r)) return;
      r.mark = src.mark();
      out.push_back({port, index, r});
    };
    if (in.is_scalar()) {
      one(in, "", 0);
    } else if (in.is_list()) {
      int i = 0;
      for (const auto& s : in.items()) one(s, "", i++);
    } else if (in.is_map()) {
      for (const auto& e : in.entries()) one(e.value, e.key, -1);
    } else {
      diag_.error(in.mark(), "'in' must be a signal ('block.port'), a list of signals, or a mapping port -> signal");
    }
  }

  void add_block(const std::string& name, const SourceMark& key_mark, const Node& node, const Scope& sc) {
    if (!is_identifier(name)) {
      diag_.error(key_mark, "invalid block name '" + name + "'; expected letters, digits, '_' or '-', starting with a letter or '_'");
      return;
    }
    if (!node.is_map()) {
      diag_.error(node.mark().known() ? node.mark() : key_mark,
                  "block '" + name + "' must be a mapping like {type: math.gain, k: 2, in: src.y}, found a " + node.kind_name());
      return;
    }
    const Node* type = node.find("type");
    if (!type || !type->is_scalar() || type->text().empty()) {
      diag_.error(type ? type->mark() : key_mark, "block '" + name + "' needs a 'type' (a block type like 'math.gain', or a subsystem)");
      return;
    }
    const std::string full = sc.prefix + name;
    if (!names_.insert(full).second) {
      diag_.error(key_mark, "block '" + full + "' defined twice");
      return;
    }
    std::string task = sc.task;
    SourceMark task_mark;
    if (const Node* t = node.find("task")) {
      if (!t->is_scalar()) diag_.error(t->mark(), "'task' must be a task name");
      else { task = t->text(); task_mark = t->mark(); }
    }
    if (const Node* d = node.find("doc"); d && !d->is_scalar()) diag_.error(d->mark(), "'doc' must be text");

    auto sub = subsystems_.find(type->text());
    if (sub != subsystems_.end()) {
      instantiate(full, key_mark, node, sub->second, sc, task);
      return;
    }
    BlockSpec bs;
    bs.name = full;
    bs.type = type->text();
    bs.mark = key_mark;
    bs.type_mark = type->mark();
    bs.task = task;
    bs.task_mark = task_mark.known() ? task_mark : key_mark;
    bs.base_dir = node.mark().file ? dir_of(node.mark().file) : base_dir_;
    for (const auto& e : node.entries()) {
      bool reserved = false;
      for (const auto& r : block_reserved_keys()) reserved = reserved || r == e.key;
      if (reserved) continue;
      bs.params.push_back({e.key, e.key_mark, substitute(e.value, sc)});
    }
    if (const Node* in = node.find("in")) parse_inputs(*in, sc, bs.inputs);
    out_.spec.blocks.push_back(std::move(bs));
  }

  void instantiate(const std::string& full, const SourceMark& key_mark, const Node& node, const SubsystemDef& def,
                   const Scope& outer, const std::string& task) {
    instances_[full] = &def;
    if (outer.depth >= 16) {
      diag_.error(key_mark, "subsystems nested deeper than 16 levels (does '" + def.name + "' contain itself?)");
      return;
    }
    Scope sc;
    sc.prefix = full + "/";
    sc.subsystem = def.name;
    sc.depth = outer.depth + 1;
    sc.task = task;
    sc.def = &def;
    // Parameters: declared ones only; defaults fill the rest.
    std::vector<std::string> pnames;
    for (const auto& [k, v] : def.params) pnames.push_back(k);
    for (const auto& e : node.entries()) {
      bool reserved = false;
      for (const auto& r : block_reserved_keys()) reserved = reserved || r == e.key;
      if (reserved) continue;
      bool known = false;
      for (const auto& p : pnames) known = known || p == e.key;
      if (!known) {
        std::string sug = closest_match(e.key, pnames);
        diag_.error(e.key_mark, "unknown parameter '" + e.key + "' for subsystem '" + def.name + "'" +
                                    (sug.empty() ? "" : "; did you mean '" + sug + "'?") + " (parameters: " +
                                    (pnames.empty() ? std::string("none") : quoted_list(pnames, " and ")) + ")");
        continue;
      }
      sc.params[e.key] = substitute(e.value, outer);
    }
    for (const auto& [k, v] : def.params) {
      if (sc.params.count(k)) continue;
      if (!v) {
        diag_.error(key_mark, "instance '" + full + "' of subsystem '" + def.name + "' is missing parameter '" + k + "'");
        continue;
      }
      sc.params[k] = *v;
    }
    // Inputs.
    if (const Node* in = node.find("in")) {
      std::vector<InputSpec> given;
      parse_inputs(*in, outer, given);
      for (auto& g : given) {
        std::string port = g.port;
        if (port.empty()) {
          if (g.index < 0 || static_cast<std::size_t>(g.index) >= def.inputs.size()) {
            diag_.error(g.source.mark, "subsystem '" + def.name + "' has " + std::to_string(def.inputs.size()) +
                                           " inputs (" + quoted_list(def.inputs, " and ") + "); input #" +
                                           std::to_string(g.index + 1) + " is one too many");
            continue;
          }
          port = def.inputs[static_cast<std::size_t>(g.index)];
        }
        bool known = false;
        for (const auto& i : def.inputs) known = known || i == port;
        if (!known) {
          std::string sug = closest_match(port, def.inputs);
          diag_.error(g.source.mark, "subsystem '" + def.name + "' has no input '" + port + "'" +
                                         (sug.empty() ? "" : "; did you mean '" + sug + "'?") + "; inputs: " + quoted_list(def.inputs, " and "));
          continue;
        }
        if (sc.inputs.count(port)) {
          diag_.error(g.source.mark, "input '" + port + "' of instance '" + full + "' is given twice");
          continue;
        }
        sc.inputs[port] = g.source;
      }
    }
    for (const auto& i : def.inputs)
      if (!sc.inputs.count(i)) diag_.error(key_mark, "input '" + i + "' of instance '" + full + "' (subsystem '" + def.name + "') is not connected");
    if (const Node* bl = def.node->find("blocks"); bl && bl->is_map())
      for (const auto& e : bl->entries()) add_block(e.key, e.key_mark, e.value, sc);
    if (const Node* o = def.node->find("outputs"); o && o->is_map()) {
      for (const auto& e : o->entries()) {
        PortRef r;
        if (!parse_ref(e.value, sc, r)) continue;
        aliases_[full + "." + e.key] = r;
      }
      if (o->entries().size() == 1) {
        PortRef r;
        if (parse_ref(o->entries()[0].value, sc, r)) aliases_[full] = r;
      }
    }
  }

  void read_io(const Node& n) {
    if (!n.is_map()) {
      diag_.error(n.mark(), "'io' must be a mapping of module name -> {type: ..., in: {channel: signal}, parameters}");
      return;
    }
    Scope top;
    for (const auto& e : n.entries()) {
      if (!is_identifier(e.key)) {
        diag_.error(e.key_mark, "invalid module name '" + e.key + "'");
        continue;
      }
      if (!e.value.is_map()) {
        diag_.error(e.value.mark(), "I/O module '" + e.key + "' must be a mapping with a 'type'");
        continue;
      }
      const Node* type = e.value.find("type");
      if (!type || !type->is_scalar()) {
        diag_.error(type ? type->mark() : e.key_mark, "I/O module '" + e.key + "' needs a 'type' (`plcrt modules` lists them)");
        continue;
      }
      if (!names_.insert(e.key).second) {
        diag_.error(e.key_mark, "'" + e.key + "' names both a block and an I/O module; names must be unique");
        continue;
      }
      ModuleSpec ms;
      ms.name = e.key;
      ms.type = type->text();
      ms.mark = e.key_mark;
      ms.type_mark = type->mark();
      ms.base_dir = e.value.mark().file ? fs::path(*e.value.mark().file).parent_path().string() : base_dir_;
      for (const auto& p : e.value.entries()) {
        if (p.key == "type" || p.key == "in" || p.key == "doc") continue;
        if (p.key == "task") {
          ms.task = p.value.text();
          ms.task_mark = p.value.mark();
          continue;
        }
        ms.params.push_back({p.key, p.key_mark, p.value});
      }
      if (const Node* in = e.value.find("in")) parse_inputs(*in, top, ms.inputs);
      out_.spec.modules.push_back(std::move(ms));
    }
  }

  void read_metrics(const Node& n) {
    if (!n.is_map()) {
      diag_.error(n.mark(), "'metrics' must be a mapping of metric name -> {<kind>: signal, ...}");
      return;
    }
    const auto kinds = metric_kind_names();
    std::vector<std::string> allowed = kinds;
    for (const char* k : {"minus", "from", "to", "target", "band", "hold", "at", "doc"}) allowed.emplace_back(k);
    for (const auto& e : n.entries()) {
      if (!e.value.is_map()) {
        diag_.error(e.value.mark(), "metric '" + e.key + "' must be a mapping like {max: block.port}");
        continue;
      }
      check_keys(e.value, allowed, "metric '" + e.key + "'", diag_);
      MetricSpec m;
      m.name = e.key;
      m.mark = e.key_mark;
      int nkinds = 0;
      for (const auto& k : kinds) {
        if (const Node* s = e.value.find(k)) {
          ++nkinds;
          m.kind = *metric_kind_from(k);
          if (!s->is_scalar()) diag_.error(s->mark(), "metric '" + e.key + "': '" + k + "' takes a signal like 'block.port'");
          else { m.signal = s->text(); m.mark = s->mark(); }
        }
      }
      if (nkinds != 1) {
        diag_.error(e.key_mark, "metric '" + e.key + "' needs exactly one kind, found " + std::to_string(nkinds) +
                                    "; kinds: " + quoted_list(kinds));
        continue;
      }
      if (const Node* s = e.value.find("minus")) m.minus = s->text();
      if (const Node* s = e.value.find("from")) read_quantity(*s, "s", m.from, diag_, "metric '" + e.key + "' 'from'");
      if (const Node* s = e.value.find("to")) read_quantity(*s, "s", m.to, diag_, "metric '" + e.key + "' 'to'");
      if (const Node* s = e.value.find("at"); s && read_quantity(*s, "s", m.at, diag_, "metric '" + e.key + "' 'at'") && m.at < 0)
        diag_.error(s->mark(), "metric '" + e.key + "': 'at' is negative (" + format_seconds(m.at) + "); a run starts at t = 0");
      check_window(e.value, m.from, m.to, "metric '" + e.key + "'", diag_);
      if (const Node* s = e.value.find("target")) {
        if (!s->as_double(m.target)) diag_.error(s->mark(), "metric '" + e.key + "': 'target' must be a number (SI)");
      }
      if (const Node* s = e.value.find("band")) {
        if (!s->as_double(m.band) || m.band < 0) diag_.error(s->mark(), "metric '" + e.key + "': 'band' must be a non-negative number (SI)");
      }
      if (const Node* s = e.value.find("hold")) {
        if (m.kind != MetricKind::SettlingTime)
          diag_.error(s->mark(), "metric '" + e.key + "': 'hold' is for settling_time (how long the final in-band run must last)");
        else if (read_quantity(*s, "s", m.hold, diag_, "metric '" + e.key + "' 'hold'") && m.hold < 0)
          diag_.error(s->mark(), "metric '" + e.key + "': 'hold' is negative (" + format_seconds(m.hold) + "); expected a duration >= 0");
      }
      if (m.kind == MetricKind::SettlingTime && !e.value.find("band"))
        diag_.error(e.key_mark, "metric '" + e.key + "': settling_time needs 'band' (and 'target', default 0)");
      if (m.kind == MetricKind::ValueAt && !e.value.find("at"))
        diag_.error(e.key_mark, "metric '" + e.key + "': value_at needs 'at' (a time)");
      // Metric signals may name subsystem outputs: resolve aliases now.
      m.signal = resolve_text(m.signal);
      if (!m.minus.empty()) m.minus = resolve_text(m.minus);
      out_.metrics.push_back(std::move(m));
    }
  }

  // plots: {panel: [signal, ...]} or {panel: {signals: [...], unit: mm, doc: ...}}
  // `retain:` a block path, a pattern, `all`, or a list of them (resolved by the compiler).
  void read_retain(const Node& n) {
    const std::string shape = "a list of block paths or patterns, like [ax1/pid, 'ax*/rls'], or 'all'";
    if (n.is_scalar()) {
      if (n.text().empty()) diag_.error(n.mark(), "'retain' must be " + shape + ", found an empty value");
      else out_.spec.retain.push_back({n.text(), n.mark()});
      return;
    }
    if (!n.is_list()) {
      diag_.error(n.mark(), "'retain' must be " + shape + ", found a " + n.kind_name());
      return;
    }
    for (const auto& it : n.items()) {
      if (!it.is_scalar() || it.text().empty())
        diag_.error(it.mark(), "'retain' entries are block paths or patterns (text), found a " + std::string(it.kind_name()));
      else out_.spec.retain.push_back({it.text(), it.mark()});
    }
  }

  void read_plots(const Node& n) {
    const std::string shape = "a mapping of panel name -> list of signals, like {position: [ref.y, cyl.position]}";
    if (!n.is_map()) {
      diag_.error(n.mark(), "'plots' must be " + shape + ", found a " + n.kind_name());
      return;
    }
    for (const auto& e : n.entries()) {
      PlotSpec p;
      p.name = e.key;
      p.mark = e.key_mark;
      const Node* list = &e.value;
      if (e.value.is_map()) {
        check_keys(e.value, {"signals", "unit", "doc"}, "plot '" + e.key + "'", diag_);
        list = e.value.find("signals");
        if (!list) {
          diag_.error(e.value.mark(), "plot '" + e.key + "' needs 'signals': a list of signals drawn on one axis");
          continue;
        }
        if (const Node* u = e.value.find("unit")) {
          std::string err;
          if (!u->is_scalar() || u->text().empty()) diag_.error(u->mark(), "plot '" + e.key + "': 'unit' must be a unit like 'mm' or 'bar'");
          else if (!parse_unit(u->text(), &err)) diag_.error(u->mark(), "plot '" + e.key + "': " + err);
          else { p.unit = u->text(); p.unit_mark = u->mark(); }
        }
        if (const Node* d = e.value.find("doc"); d && !d->is_scalar()) diag_.error(d->mark(), "'doc' must be text");
      }
      if (!list->is_list() || list->items().empty()) {
        diag_.error(list->mark().known() ? list->mark() : e.key_mark,
                    "plot '" + e.key + "' must list its signals, like [ref.y, cyl.position], found " +
                        (list->is_list() ? std::string("an empty list") : std::string("a ") + list->kind_name()));
        continue;
      }
      for (const auto& s : list->items()) {
        if (!s.is_scalar() || s.text().empty()) {
          diag_.error(s.mark(), "plot '" + e.key + "': expected a signal like 'block.port', found a " + s.kind_name());
          continue;
        }
        p.signals.emplace_back(s.text(), s.mark());
      }
      out_.plots.push_back(std::move(p));
    }
  }

  // Rewrites a reference to a subsystem output as the inner signal it names.
  bool resolve_one(PortRef& r) {
    for (int guard = 0; guard < 32; ++guard) {
      auto it = aliases_.find(r.port.empty() ? r.block : r.block + "." + r.port);
      if (it == aliases_.end()) {
        // A reference to an instance that is not one of its outputs: say so, rather than let the
        // compiler call the instance an unknown block.
        auto inst = instances_.find(r.block);
        if (inst == instances_.end()) return true;
        std::vector<std::string> outs;
        if (const Node* o = inst->second->node->find("outputs"); o && o->is_map())
          for (const auto& e : o->entries()) outs.push_back(e.key);
        if (r.port.empty()) {
          diag_.error(r.mark, "'" + r.block + "' is an instance of subsystem '" + inst->second->name + "' with " +
                                  std::to_string(outs.size()) + " outputs; name one (" +
                                  (outs.empty() ? std::string("it has none") : quoted_list(outs)) + ")");
        } else {
          std::string sug = closest_match(r.port, outs);
          diag_.error(r.mark, "instance '" + r.block + "' of subsystem '" + inst->second->name + "' has no output '" +
                                  r.port + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?") + " (outputs: " +
                                  (outs.empty() ? std::string("none") : quoted_list(outs, " and ")) + ")");
        }
        return false;
      }
      SourceMark m = r.mark;
      r = it->second;
      r.mark = m;
    }
    diag_.error(r.mark, "subsystem outputs refer to each other in a circle at '" + r.str() + "'");
    return false;
  }
  std::string resolve_text(const std::string& t) {
    std::string base = t, idx;
    if (auto lb = t.find('['); lb != std::string::npos) { base = t.substr(0, lb); idx = t.substr(lb); }
    auto dot = base.rfind('.');
    PortRef r{dot == std::string::npos ? base : base.substr(0, dot), dot == std::string::npos ? "" : base.substr(dot + 1), {}};
    resolve_one(r);
    return r.str() + idx;
  }
  void resolve_aliases() {
    for (auto& b : out_.spec.blocks) for (auto& i : b.inputs) resolve_one(i.source);
    for (auto& b : out_.spec.modules) for (auto& i : b.inputs) resolve_one(i.source);
    // Every output must lead to a signal even when nothing reads it: a pass-through subsystem
    // wired to itself ({outputs: {y: $u}} with in: p.y) is a circle, not an empty diagram.
    std::set<std::string> checked;  // "x" and "x.y" of a single-output instance share a target
    for (const auto& [name, target] : aliases_) {
      if (!checked.insert(target.str() + "@" + target.mark.str()).second) continue;
      PortRef r = target;
      resolve_one(r);
    }
  }

  // The directory of a file, by its shared name: every block of a file has the same one, and a
  // std::filesystem::path per block was two fifths of the loader's instructions (callgrind).
  const std::string& dir_of(const std::shared_ptr<const std::string>& file) {
    if (file != dir_file_) {
      dir_file_ = file;
      dir_ = fs::path(*file).parent_path().string();
    }
    return dir_;
  }

  const Registry& reg_;
  DiagramDoc& out_;
  Diagnostics& diag_;
  std::string base_dir_;
  std::shared_ptr<const std::string> dir_file_;
  std::string dir_;
  std::map<std::string, SubsystemDef> subsystems_;
  std::map<std::string, PortRef> aliases_;
  std::map<std::string, const SubsystemDef*> instances_;  // instance name -> definition
  // Membership only: hashed, since an ordered set of 100,000 names walked a tree of cache misses
  // per block.
  std::unordered_set<std::string> names_;
};

}  // namespace

std::string DiagramDoc::resolve(const std::string& ref) const {
  std::string base = ref, idx;
  if (auto lb = ref.find('['); lb != std::string::npos) { base = ref.substr(0, lb); idx = ref.substr(lb); }
  for (int guard = 0; guard < 32; ++guard) {
    auto it = aliases.find(base);
    if (it == aliases.end()) break;
    base = it->second;
  }
  return base + idx;
}

bool bind_plots(const DiagramDoc& doc, const Diagram& d, std::vector<BoundPlot>& out, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  out.clear();
  for (const auto& p : doc.plots) {
    BoundPlot bp;
    bp.name = p.name;
    // The panel's dimension comes from the first signal with a declared unit; every other
    // signal with a unit must agree (a position and a pressure on one axis is the flat line
    // this section exists to avoid).
    std::optional<UnitValue> dim;
    std::string dim_unit, dim_signal;
    bool ok = true;
    for (const auto& [text, mark] : p.signals) {
      int sig = -1, elem = -1;
      std::string err;
      if (!d.resolve_signal(doc.resolve(text), sig, elem, err)) {
        diag.error(mark, "plot '" + p.name + "': " + err);
        ok = false;
        continue;
      }
      const auto& si = d.signals()[static_cast<std::size_t>(sig)];
      if (elem >= 0) bp.columns.push_back(si.name + "[" + std::to_string(elem) + "]");
      else if (si.size == 1) bp.columns.push_back(si.name);
      else for (int i = 0; i < si.size; ++i) bp.columns.push_back(si.name + "[" + std::to_string(i) + "]");
      if (si.unit.empty() || si.unit == "1") continue;
      auto u = parse_unit(si.unit);
      if (!u) continue;  // an informational unit plcrt cannot read: no check possible
      if (!dim) {
        dim = u;
        dim_unit = si.unit;
        dim_signal = text;
      } else if (!(dim->dim == u->dim)) {
        diag.error(mark, "plot '" + p.name + "': '" + text + "' is in " + si.unit + " but '" + dim_signal + "' is in " + dim_unit +
                             "; the signals of one panel share one unit (put them in two panels)");
        ok = false;
      }
    }
    if (!p.unit.empty()) {
      auto du = parse_unit(p.unit);
      if (du && dim && !(du->dim == dim->dim)) {
        diag.error(p.unit_mark, "plot '" + p.name + "': unit '" + p.unit + "' (" + du->dim.str() + ") does not fit its signals in " +
                                    dim_unit + " (" + dim->dim.str() + ")");
        ok = false;
      } else if (du && du->offset == 0) {
        bp.unit = p.unit;
        bp.scale = 1.0 / du->scale;
      } else if (du) {
        diag.error(p.unit_mark, "plot '" + p.name + "': unit '" + p.unit + "' is affine (an offset); plot in K");
        ok = false;
      }
    } else {
      bp.unit = dim_unit;
    }
    if (ok) out.push_back(std::move(bp));
  }
  return diag.error_count() == before;
}

void lint_windows(const std::vector<MetricSpec>& metrics, const Diagram& d, const std::vector<double>& extra_steps,
                  Diagnostics& diag, bool step_blocks) {
  std::vector<std::pair<double, std::string>> steps;
  for (const auto& cb : d.blocks())
    if (step_blocks && cb.type == "signal.step" && cb.params.has("time")) steps.emplace_back(cb.params.real("time"), "'" + cb.name + "' (signal.step)");
  for (double t : extra_steps) steps.emplace_back(t, "a stimulus");
  const double dt = d.base_period();
  for (const auto& m : metrics) {
    if (!std::isfinite(m.to) || m.kind == MetricKind::ValueAt) continue;
    for (const auto& [t, who] : steps) {
      if (t > 0 && std::abs(t - m.to) <= 1e-9 * std::max(1.0, std::abs(t))) {
        diag.warning(m.mark, "the window of '" + (m.name.empty() ? m.signal : m.name) + "' ends at t=" + fmt_si(m.to) + " s, where " +
                                 who + " steps; a window includes its end, so it holds the first scan after the step: end it at " +
                                 fmt_si(m.to - dt) + " s (one period earlier) to measure before the step");
        break;
      }
    }
  }
}

bool is_subsystem_file(const Node& root) {
  return root.is_map() && root.find("blocks") && (root.find("inputs") || root.find("outputs"));
}

namespace {

void find_refs(const Node& n, const std::string& text, std::vector<SourceMark>& out) {
  if (n.is_scalar() && !n.quoted() && n.text() == text) out.push_back(n.mark());
  for (const auto& i : n.items()) find_refs(i, text, out);
  for (const auto& e : n.entries()) find_refs(e.value, text, out);
}

bool same_place(const SourceMark& a, const SourceMark& b) {
  return a.file && b.file && *a.file == *b.file && a.line == b.line && a.col == b.col;
}

}  // namespace

bool check_subsystem_file(const Node& root, const std::string& path, const Registry& reg, const IoRegistry* io,
                          SubsystemCheck& out, Diagnostics& diag) {
  out = SubsystemCheck();
  out.name = fs::path(path).stem().string();
  for (auto& c : out.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
  if (out.name.empty() || std::isdigit(static_cast<unsigned char>(out.name[0]))) out.name = "_" + out.name;
  // Keys are checked here, with the subsystem's own list: the wrapper below sees the file as a
  // definition, and a definition with an unknown key would be reported as "subsystem 'x'".
  check_keys(root, {"doc", "inputs", "outputs", "params", "blocks"}, "the subsystem file (a subsystem definition)", diag);
  // A wrapper diagram: the file as the one subsystem definition, one instance of it, and a
  // stub source per input. Marks of the wrapper name the file so nothing reads "<unknown>".
  auto file = std::make_shared<const std::string>(path + " (checked as subsystem '" + out.name + "')");
  const SourceMark wm{file, 0, 0};
  const std::string inst = out.name, stub = "__input_";
  Node sub = Node::map(root.mark());
  for (const auto& e : root.entries())
    if (e.key == "doc" || e.key == "inputs" || e.key == "outputs" || e.key == "params" || e.key == "blocks") sub.entries().push_back(e);
  Node subsystems = Node::map(wm);
  subsystems.entries().push_back({inst, wm, sub});
  Node blocks = Node::map(wm);
  Node instance = Node::map(wm);
  instance.entries().push_back({"type", wm, Node::scalar(inst, wm)});
  Node in = Node::map(wm);
  std::vector<std::string> inputs;
  if (const Node* i = root.find("inputs"); i && i->is_list())
    for (const auto& x : i->items())
      if (x.is_scalar()) inputs.push_back(x.text());
  for (const auto& name : inputs) {
    Node b = Node::map(wm);
    b.entries().push_back({"type", wm, Node::scalar("signal.step", wm)});
    b.entries().push_back({"final", wm, Node::scalar("0", wm)});
    blocks.entries().push_back({stub + name, wm, b});
    in.entries().push_back({name, wm, Node::scalar(stub + name + ".y", wm)});
  }
  if (!inputs.empty()) instance.entries().push_back({"in", wm, in});
  // Parameters without a default: the places that use them are where their errors would be.
  std::vector<SourceMark> unset_uses;
  if (const Node* ps = root.find("params"); ps && ps->is_map())
    for (const auto& p : ps->entries())
      if (p.value.is_null()) {
        out.unchecked_params.push_back(p.key);
        if (const Node* bl = root.find("blocks")) find_refs(*bl, "$" + p.key, unset_uses);
      }
  blocks.entries().push_back({inst, wm, instance});
  Node top = Node::map(root.mark());
  top.entries().push_back({"name", wm, Node::scalar(out.name, wm)});
  top.entries().push_back({"subsystems", wm, subsystems});
  top.entries().push_back({"blocks", wm, blocks});

  Diagnostics raw;
  DiagramDoc doc;
  if (load_diagram_node(top, path, reg, doc, raw)) build_diagram(doc, reg, io, raw);
  for (const auto& b : doc.spec.blocks)
    if (b.name.rfind(stub, 0) != 0) ++out.blocks;
  // Keep what is the file's fault; drop what only the stand-ins cause.
  const std::size_t before = diag.error_count();
  for (const auto& it : raw.items()) {
    const bool from_wrapper = it.mark.file == file;                  // "missing parameter" of the instance
    const bool from_stub = it.message.find("'" + stub) != std::string::npos;  // a vector input on a scalar stub
    bool at_unset = false;
    for (const auto& m : unset_uses) at_unset = at_unset || same_place(m, it.mark);
    if (it.severity == Severity::Error && (from_wrapper || from_stub || at_unset)) continue;
    diag.add(it.severity, it.mark, it.message);
  }
  return diag.error_count() == before;
}

bool load_diagram_node(const Node& root, const std::string& path, const Registry& reg, DiagramDoc& out, Diagnostics& diag) {
  Loader l(reg, out, diag);
  return l.load(root, path);
}

bool load_diagram(const std::string& path, const Registry& reg, DiagramDoc& out, Diagnostics& diag) {
  Node root;
  if (!read_yaml_file(path, root, diag)) return false;
  return load_diagram_node(root, path, reg, out, diag);
}

bool parse_override(const std::string& text, const SourceMark& m, std::pair<std::string, Node>& out, Diagnostics& diag) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || text.substr(0, eq).find('.') == std::string::npos) {
    diag.error(m, "malformed override '" + text + "'; expected block.param=value, like pid.kp=2.5");
    return false;
  }
  Node v;
  if (!parse_flow(text.substr(eq + 1), m, v)) {
    diag.error(m, "malformed value in '" + text + "'; expected a number, a quantity like '10 ms', or a list like [1, 2]");
    return false;
  }
  out = {text.substr(0, eq), v};
  return true;
}

bool apply_overrides(DiagramSpec& spec, const std::vector<std::pair<std::string, Node>>& sets, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  for (const auto& [key, value] : sets) {
    auto dot = key.rfind('.');
    std::string bname = key.substr(0, dot), pname = key.substr(dot + 1);
    // tasks.<name>.<field>: a threaded task's deployment settings (priority, cpu) or its
    // thread flag, so a station sets them per machine without editing the diagram.
    std::string task_field;
    if (bname.rfind("tasks.", 0) == 0 && bname.find('.', 6) == std::string::npos) {
      task_field = pname;
      pname = bname.substr(6);
      bname = "tasks";
    }
    if (bname == "tasks") {
      // tasks.<name>=<period>: the period of a declared task (a block named 'tasks' cannot be
      // overridden this way; the task section wins because it is part of the format).
      std::vector<std::string> tnames;
      TaskSpec* task = nullptr;
      for (auto& t : spec.tasks) {
        tnames.push_back(t.name);
        if (t.name == pname) task = &t;
      }
      if (!task) {
        std::string sug = closest_match(pname, tnames);
        diag.error(value.mark(), "override '" + key + "': no task named '" + pname + "'" +
                                     (sug.empty() ? "" : "; did you mean '" + sug + "'?") + "; tasks: " +
                                     (tnames.empty() ? std::string("none declared") : quoted_list(tnames, " and ")));
        continue;
      }
      if (!task_field.empty()) {
        const std::vector<std::string> fields = {"thread", "priority", "cpu"};
        if (std::find(fields.begin(), fields.end(), task_field) == fields.end()) {
          std::string sug = closest_match(task_field, fields);
          diag.error(value.mark(), "override '" + key + "': a task has no setting '" + task_field + "'" +
                                       (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                                       "; expected tasks." + pname + "=PERIOD or tasks." + pname + ".thread / .priority / .cpu");
          continue;
        }
        if (task_field == "thread") {
          bool b = false;
          if (!value.is_scalar() || !value.as_bool(b)) {
            diag.error(value.mark(), "override '" + key + "': expected true or false, found '" + value.text() + "'");
            continue;
          }
          task->thread = b;
          continue;
        }
        const long long lo = task_field == "priority" ? 1 : 0, hi = task_field == "priority" ? 99 : 4095;
        long long v = 0;
        if (!value.is_scalar() || !value.as_int(v) || v < lo || v > hi) {
          diag.error(value.mark(), "override '" + key + "': expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                                       ", found '" + value.text() + "'");
          continue;
        }
        (task_field == "priority" ? task->priority : task->cpu) = static_cast<int>(v);
        continue;
      }
      double p = 0;
      if (!read_quantity(value, "s", p, diag, "override '" + key + "'")) continue;
      if (!(p > 0)) {
        diag.error(value.mark(), "override '" + key + "': a task period must be positive, found " + value.text());
        continue;
      }
      task->period = p;
      task->mark = value.mark();
      continue;
    }
    BlockSpec* target = nullptr;
    std::vector<std::string> names;
    for (auto* list : {&spec.blocks, &spec.modules})
      for (auto& b : *list) {
        names.push_back(b.name);
        if (b.name == bname) target = &b;
      }
    if (!target) {
      std::string sug = closest_match(bname, names);
      diag.error(value.mark(), "override '" + key + "': no block or module named '" + bname + "'" +
                                   (sug.empty() ? "" : "; did you mean '" + sug + "'?"));
      continue;
    }
    for (const auto& r : block_reserved_keys()) {
      if (r == pname) {
        diag.error(value.mark(), "override '" + key + "': '" + pname + "' is not a parameter and cannot be overridden");
        target = nullptr;
        break;
      }
    }
    if (!target) continue;
    bool replaced = false;
    for (auto& e : target->params) {
      if (e.key == pname) { e.value = value; e.key_mark = value.mark(); replaced = true; }
    }
    if (!replaced) target->params.push_back({pname, value.mark(), value});
  }
  return diag.error_count() == before;
}

std::unique_ptr<Diagram> build_diagram(const DiagramDoc& doc, const Registry& reg, const IoRegistry* io, Diagnostics& diag) {
  Compiler c(reg, io);
  return c.compile(doc.spec, diag);
}

}  // namespace plcrt
