#include <fnmatch.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <unordered_map>

#include "plcrt/runtime/compiler_phases.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt {

namespace {
// A slot of the name index: the hash's upper 32 bits beside the block index + 1, so that a probe
// compares a name only when the tags agree.
std::uint64_t name_hash(std::string_view name) { return std::hash<std::string_view>{}(name); }
std::uint32_t name_tag(std::uint64_t h) { return static_cast<std::uint32_t>(h >> 32); }
// Starts loading the slot of Diagram::name_slots_ where a lookup of `name` begins: the compiler
// issues it a few blocks ahead of the lookup (kLookAhead), so that the cache miss of a random
// slot in a large diagram's index overlaps the work on the blocks in between.
void prefetch_name(const std::vector<std::uint64_t>& slots, const std::string& name) {
  if (!slots.empty()) __builtin_prefetch(&slots[static_cast<std::size_t>(name_hash(name)) & (slots.size() - 1)]);
}
}  // namespace

int Diagram::find_block(const std::string& name) const {
  if (name_slots_.empty()) return -1;
  const std::uint64_t h = name_hash(name);
  const std::size_t mask = name_slots_.size() - 1;
  for (std::size_t i = static_cast<std::size_t>(h) & mask;; i = (i + 1) & mask) {
    const std::uint64_t slot = name_slots_[i];
    if (slot == 0) return -1;
    if (static_cast<std::uint32_t>(slot >> 32) == name_tag(h)) {
      const auto b = static_cast<std::size_t>(static_cast<std::uint32_t>(slot) - 1);
      if (blocks_[b].name == name) return static_cast<int>(b);
    }
  }
}

void Diagram::reserve_names(std::size_t n) {
  std::size_t size = 16;
  while (size < 2 * n) size *= 2;
  if (size <= name_slots_.size()) return;
  std::vector<std::uint64_t> old = std::move(name_slots_);
  name_slots_.assign(size, 0);
  names_ = 0;
  for (std::uint64_t slot : old)
    if (slot != 0) index_name(static_cast<int>(static_cast<std::uint32_t>(slot) - 1));
}

void Diagram::index_name(int block) {
  if (2 * (names_ + 1) > name_slots_.size()) reserve_names(std::max<std::size_t>(2 * names_, names_ + 1));
  const std::uint64_t h = name_hash(blocks_[static_cast<std::size_t>(block)].name);
  const std::size_t mask = name_slots_.size() - 1;
  std::size_t i = static_cast<std::size_t>(h) & mask;
  while (name_slots_[i] != 0) i = (i + 1) & mask;
  name_slots_[i] = (static_cast<std::uint64_t>(name_tag(h)) << 32) | static_cast<std::uint32_t>(block + 1);
  ++names_;
}

bool Diagram::resolve_signal(const std::string& ref_in, int& signal, int& element, std::string& error) const {
  std::string ref = ref_in;
  std::string idx;  // the index as written, for the message
  element = -1;
  auto lb = ref.find('[');
  if (lb != std::string::npos) {
    if (ref.back() != ']') {
      error = "malformed signal '" + ref_in + "'; expected block.port[index]";
      return false;
    }
    idx = ref.substr(lb + 1, ref.size() - lb - 2);
    // Digits only (no sign, no blanks, no 0x): then any length is an index, and one that does
    // not fit an int is out of range of every signal, not wrapped to a small number.
    if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos) {
      error = "malformed index in '" + ref_in + "'; expected a non-negative integer";
      return false;
    }
    errno = 0;
    const long long v = std::strtoll(idx.c_str(), nullptr, 10);
    element = errno == ERANGE || v > std::numeric_limits<int>::max() ? std::numeric_limits<int>::max() : static_cast<int>(v);
    ref = ref.substr(0, lb);
  }
  // Block names may contain '/' (sub-diagram instances) but not '.'; the port follows the last '.'.
  auto dot = ref.rfind('.');
  std::string bname = dot == std::string::npos ? ref : ref.substr(0, dot);
  std::string pname = dot == std::string::npos ? std::string() : ref.substr(dot + 1);
  int b = find_block(bname);
  if (b < 0) {
    std::vector<std::string> names;
    for (const auto& cb : blocks_) names.push_back(cb.name);
    std::string sug = closest_match(bname, names);
    error = "unknown block '" + bname + "' in signal '" + ref_in + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?");
    return false;
  }
  const auto& cb = blocks_[static_cast<std::size_t>(b)];
  const auto& outs = cb.block->outputs();
  int p = -1;
  if (pname.empty()) {
    if (outs.size() != 1) {
      std::vector<std::string> pn;
      for (const auto& o : outs) pn.push_back(o.name);
      error = "block '" + bname + "' has " + std::to_string(outs.size()) + " outputs; name one: " + quoted_list(pn);
      return false;
    }
    p = 0;
  } else {
    p = cb.block->output_index(pname);
    if (p < 0) {
      std::vector<std::string> pn;
      for (const auto& o : outs) pn.push_back(o.name);
      const std::string sug = closest_match(pname, pn);
      error = "block '" + bname + "' (" + cb.type + ") has no output '" + pname + "'" +
              (sug.empty() ? "" : "; did you mean '" + sug + "'?") + "; outputs: " + quoted_list(pn, " and ");
      return false;
    }
  }
  signal = cb.output_signal[static_cast<std::size_t>(p)];
  const auto& si = signals_[static_cast<std::size_t>(signal)];
  if (element >= si.size) {
    error = "index " + (idx.size() > 24 ? idx.substr(0, 20) + "..." : idx) + " out of range in '" + ref_in + "'; '" + si.name + "' has " +
            std::to_string(si.size) + " element" + (si.size == 1 ? "" : "s");
    return false;
  }
  return true;
}

namespace {

bool valid_name(const std::string& n) {
  if (n.empty()) return false;
  if (!(std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_')) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '-')) return false;
  return true;
}

std::string describe(const CompiledBlock& b) { return "'" + b.name + "' (" + b.type + ")"; }

// How many blocks ahead the name lookups are prefetched (prefetch_name): a block takes
// well under a microsecond to compile, a slot of a large diagram's name index a DRAM latency.
constexpr std::size_t kLookAhead = 8;

// The port block of an I/O module: inputs = the module's output channels (driven by the
// diagram), outputs = its input channels (written by the module in read()). It computes nothing
// and has no direct feedthrough: values cross it only at the scan boundaries.
class IoPortBlock final : public Block {
 public:
  explicit IoPortBlock(const std::vector<ChannelSpec>& channels) {
    for (const auto& c : channels) {
      if (c.dir == Direction::Output) add_input(c.name, c.size, c.unit, c.doc);
      else add_output(c.name, c.size, c.unit, c.doc);
    }
    set_no_feedthrough();
  }
  BlockStatus output(const ScanInfo&, In, ConstState, Out, std::span<double>) const override { return BlockStatus::Ok; }
};

}  // namespace

int Diagram::find_module(const std::string& name) const {
  auto it = by_module_.find(name);
  return it == by_module_.end() ? -1 : it->second;
}

std::unique_ptr<Diagram> Compiler::compile(const DiagramSpec& spec, Diagnostics& diag) const {
  CompileState st{spec, reg_, io_, diag, std::make_unique<Diagram>()};
  st.errors_before = diag.error_count();
  st.d->name_ = spec.name;
  st.d->base_period_ = spec.base_period;
  if (!(spec.base_period > 0) || !std::isfinite(spec.base_period)) {
    diag.error(spec.period_mark, "the base period must be a positive duration, found " + std::to_string(spec.base_period));
    return nullptr;
  }
  // Tasks, blocks and modules report every problem before wiring stops on them; the later
  // phases need a fully wired diagram.
  CompilePhases::tasks(st);
  CompilePhases::blocks(st);
  CompilePhases::modules(st);
  if (!CompilePhases::wiring(st)) return nullptr;
  if (!CompilePhases::ground_truth(st)) return nullptr;
  if (!CompilePhases::order(st)) return nullptr;
  if (!CompilePhases::layout(st)) return nullptr;
  if (!CompilePhases::retain(st)) return nullptr;
  return std::move(st.d);
}

// Tasks: every period a positive integer multiple of the base period, names unique.
bool CompilePhases::tasks(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // Tasks.
  d->tasks_.push_back({"base", spec.base_period, 1});
  auto& task_index = st.task_index;
  task_index = {{"base", 0}};
  for (const auto& t : spec.tasks) {
    double ratio = t.period / spec.base_period;
    double r = std::round(ratio);
    // The divisor is an int: a multiple past INT_MAX would wrap to a negative divisor.
    if (!(t.period > 0) || !std::isfinite(ratio) || r > static_cast<double>(std::numeric_limits<int>::max())) {
      diag.error(t.mark, "task '" + t.name + "': period " + std::to_string(t.period) + " s is " + std::to_string(r) +
                             " base periods; at most " + std::to_string(std::numeric_limits<int>::max()) +
                             " are accepted (and it must be positive)");
      continue;
    }
    if (r < 1 || std::abs(ratio - r) > 1e-9 * std::max(1.0, ratio)) {
      diag.error(t.mark, "task '" + t.name + "': period " + std::to_string(t.period) +
                             " s is not a positive integer multiple of the base period " + std::to_string(spec.base_period) + " s");
      // Keep the name known (at the base rate; the compile fails anyway) so that every block
      // of the task does not add an "unknown task" error to the one that matters.
      if (!task_index.count(t.name)) {
        task_index[t.name] = static_cast<int>(d->tasks_.size());
        d->tasks_.push_back({t.name, spec.base_period, 1});
      }
      continue;
    }
    if (task_index.count(t.name)) {
      diag.error(t.mark, "task '" + t.name + "' declared twice");
      continue;
    }
    if (!t.thread && (t.priority > 0 || t.cpu >= 0))
      diag.error(t.mark, "task '" + t.name + "': priority and cpu are settings of a task's own thread, and this task runs on the "
                         "scan thread; set its 'thread: true' (tasks." + t.name + ".thread=true) or drop them");
    task_index[t.name] = static_cast<int>(d->tasks_.size());
    d->tasks_.push_back({t.name, t.period, static_cast<int>(r), t.thread, t.priority, t.cpu});
  }

  return true;
}

// Blocks: each built by its type's factory from converted parameters; every problem reported.
bool CompilePhases::blocks(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // Blocks.
  auto& built_from = st.built_from;
  auto& task_index = st.task_index;
  // Sized once: grown by doubling, each of these vectors of 100,000 blocks kept up to twice the
  // room it needed, and three times while it moved into a larger block.
  const std::size_t n_all = spec.blocks.size() + spec.modules.size();
  d->blocks_.reserve(n_all);
  built_from.reserve(n_all);
  d->reserve_names(n_all);
  st.port_first.reserve(n_all);
  st.prewired.reserve(n_all);
  st.edges.reserve(n_all);  // a guess, as for the ports
  d->signals_.reserve(n_all);   // a guess: most blocks have one output and one input
  d->ports_.reserve(2 * n_all);
  std::vector<std::string> all_types;  // for "did you mean", listed on the first unknown type
  int& order_in_file = st.order_in_file;
  for (std::size_t i = 0; i < spec.blocks.size(); ++i) {
    const BlockSpec& bs = spec.blocks[i];
    if (i + kLookAhead < spec.blocks.size()) prefetch_name(d->name_slots_, spec.blocks[i + kLookAhead].name);
    ++order_in_file;
    if (!valid_name(bs.name)) {
      diag.error(bs.mark, "invalid block name '" + bs.name + "'; expected letters, digits, '_' or '-', starting with a letter or '_'");
      continue;
    }
    // A name is indexed once its block is built; one that failed is in `failed`.
    if (d->find_block(bs.name) >= 0 || st.failed.count(bs.name)) {
      diag.error(bs.mark, "block '" + bs.name + "' defined twice");
      continue;
    }
    auto failed = [&] { st.failed.insert(bs.name); };
    const BlockType* bt = st.reg.find(bs.type);
    if (!bt) {
      if (all_types.empty()) all_types = st.reg.names();
      std::string sug = closest_match(bs.type, all_types);
      diag.error(bs.type_mark.known() ? bs.type_mark : bs.mark,
                 "unknown block type '" + bs.type + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                     " (`plcrt blocks` lists all " + std::to_string(all_types.size()) + " types)");
      failed();
      continue;
    }
    int task = 0;
    if (!bs.task.empty()) {
      auto it = task_index.find(bs.task);
      if (it == task_index.end()) {
        std::vector<std::string> tn;
        for (const auto& t : d->tasks_) tn.push_back(t.name);
        diag.error(bs.task_mark, "block '" + bs.name + "': unknown task '" + bs.task + "'; tasks: " + quoted_list(tn, " and "));
      } else {
        task = it->second;
      }
    }
    ParamSet ps;
    ps.base_dir = bs.base_dir;
    std::string where = "block '" + bs.name + "' (" + bs.type + ")";
    if (!build_params(bt->params, bs.params, bs.mark, where, ps, diag, &st.defaults)) {
      failed();
      continue;
    }
    BlockContext ctx{bs.name, bs.mark, spec.base_period, d->tasks_[static_cast<std::size_t>(task)].period};
    Diagnostics local;
    std::unique_ptr<Block> blk;
    try {
      blk = bt->factory(ps, ctx, local);
    } catch (const std::exception& e) {
      // A factory should report into diagnostics; if one throws (an allocation that cannot be
      // made), the diagram is still refused with a message instead of a crash.
      local.error(bs.mark, where + ": could not be built: " + e.what());
      blk.reset();
    }
    diag.append(local);
    if (!blk || local.has_errors()) {
      if (!local.has_errors()) diag.error(bs.mark, where + ": could not be built");
      failed();
      continue;
    }
    CompiledBlock cb;
    cb.name = bs.name;
    cb.type = bs.type;
    cb.type_info = bt;
    cb.mark = bs.mark;
    cb.block = std::move(blk);
    cb.params = std::move(ps);
    cb.task = task;
    cb.divisor = d->tasks_[static_cast<std::size_t>(task)].divisor;
    cb.file_order = order_in_file;
    d->blocks_.push_back(std::move(cb));
    built_from.push_back(&bs);
    d->index_name(static_cast<int>(d->blocks_.size() - 1));
    add_signals(st);
    st.prewired.push_back(prewire(st) ? 1 : 0);
  }

  return true;
}

// I/O modules: declared from the I/O registry, each represented by its port block.
bool CompilePhases::modules(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // I/O modules: built from the I/O registry, each represented by its port block.
  auto& built_from = st.built_from;
  int& order_in_file = st.order_in_file;
  const IoRegistry* io_ = st.io;
  for (const auto& ms : spec.modules) {
    ++order_in_file;
    if (!valid_name(ms.name)) {
      diag.error(ms.mark, "invalid module name '" + ms.name + "'; expected letters, digits, '_' or '-'");
      continue;
    }
    if (d->find_block(ms.name) >= 0 || st.failed.count(ms.name)) {
      diag.error(ms.mark, "'" + ms.name + "' names both a block and an I/O module (or two modules); names must be unique");
      continue;
    }
    const IoModuleType* mt = io_ ? io_->find(ms.type) : nullptr;
    if (!mt && io_ && io_->missing(ms.type)) {
      diag.error(ms.type_mark.known() ? ms.type_mark : ms.mark, "I/O module type '" + ms.type + "' is not in this build: " + *io_->missing(ms.type));
      st.failed.insert(ms.name);
      continue;
    }
    if (!mt) {
      std::vector<std::string> names = io_ ? io_->names() : std::vector<std::string>{};
      std::string sug = closest_match(ms.type, names);
      diag.error(ms.type_mark.known() ? ms.type_mark : ms.mark,
                 "unknown I/O module type '" + ms.type + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                     " (`plcrt modules` lists all " + std::to_string(names.size()) + " types)");
      st.failed.insert(ms.name);
      continue;
    }
    if (!ms.task.empty()) diag.error(ms.task_mark, "I/O module '" + ms.name + "': modules run at the base rate; remove 'task'");
    ParamSet ps;
    ps.base_dir = ms.base_dir;
    std::string where = "I/O module '" + ms.name + "' (" + ms.type + ")";
    if (!build_params(mt->params, ms.params, ms.mark, where, ps, diag, &st.defaults)) {
      st.failed.insert(ms.name);
      continue;
    }
    IoContext ctx{ms.name, ms.mark, spec.base_period, ms.base_dir};
    Diagnostics local;
    std::unique_ptr<IoModule> mod;
    try {
      mod = mt->factory(ps, ctx, local);
    } catch (const std::exception& e) {
      local.error(ms.mark, where + ": could not be built: " + e.what());
      mod.reset();
    }
    diag.append(local);
    if (!mod || local.has_errors()) {
      if (!local.has_errors()) diag.error(ms.mark, where + ": could not be built");
      st.failed.insert(ms.name);
      continue;
    }
    // The instance served to learn the channels (and what it derived); the IoHost builds the
    // one that runs. Constructing a module opens no device.
    ModuleDecl decl;
    decl.name = ms.name;
    decl.type = ms.type;
    decl.type_info = mt;
    decl.mark = ms.mark;
    decl.params = ps;
    decl.context = ctx;
    decl.channels = mod->channels();
    decl.derived = mod->derived();
    decl.check_notes = mod->check_notes();
    decl.port_block = static_cast<int>(d->blocks_.size());
    mod.reset();
    CompiledBlock cb;
    cb.name = ms.name;
    cb.type = ms.type;
    cb.mark = ms.mark;
    cb.block = std::make_unique<IoPortBlock>(decl.channels);
    cb.params = std::move(ps);
    cb.file_order = order_in_file;
    cb.module = static_cast<int>(d->modules_.size());
    d->by_module_[ms.name] = static_cast<int>(d->modules_.size());
    d->modules_.push_back(std::move(decl));
    d->blocks_.push_back(std::move(cb));
    built_from.push_back(&ms);
    d->index_name(static_cast<int>(d->blocks_.size() - 1));
    add_signals(st);
    st.prewired.push_back(0);
  }

  return true;
}

// The signals (one per output port) of the block just appended, and its ports' place in ports_
// (its outputs' signals, then its inputs, undriven until wiring): made while the block, its
// spec and its Block object are at hand, not in a pass of their own over every block.
void CompilePhases::add_signals(CompileState& st) {
  Diagram* d = st.d.get();
  const std::size_t b = d->blocks_.size() - 1;
  auto& cb = d->blocks_[b];
  const auto& outs = cb.block->outputs();
  const std::size_t n_in = cb.block->inputs().size();
  const std::size_t first = d->ports_.size(), need = first + outs.size() + n_in;
  if (need > d->ports_.capacity()) {
    // Moving the array moves what the views of the blocks before this one show: rebuilt over the
    // new one (rarely: the array is reserved for a port in and a port out of every block).
    std::vector<int> bigger;
    bigger.reserve(std::max(need, 2 * d->ports_.capacity()));
    bigger.assign(d->ports_.begin(), d->ports_.end());
    for (std::size_t i = 0; i < b; ++i) {
      auto& x = d->blocks_[i];
      const auto f = static_cast<std::size_t>(st.port_first[i]);
      x.output_signal = {bigger.data() + f, x.output_signal.size()};
      x.input_signal = {bigger.data() + f + x.output_signal.size(), x.input_signal.size()};
    }
    d->ports_.swap(bigger);
  }
  st.port_first.push_back(static_cast<int>(first));
  for (std::size_t p = 0; p < outs.size(); ++p) {
    const auto& o = outs[p];
    d->ports_.push_back(static_cast<int>(d->signals_.size()));
    // A signal-agnostic block (signal.step, math.saturation) with one output takes the unit its
    // values were written in (`final: 300 mm` -> m), so plots and `inspect` can show it.
    std::string unit = o.unit;
    if (unit.empty() && outs.size() == 1 && cb.module < 0) {
      if (const BlockType* bt = cb.type_info)
        for (const auto& ps : bt->params)
          for (const auto& e : st.built_from[b]->params)
            if (ps.unit == kSignalUnit && e.key == ps.name) {
              if (unit.empty() && e.value.is_scalar()) unit = quantity_si_unit(e.value.text());
              for (const auto& it : e.value.items())
                if (unit.empty() && it.is_scalar()) unit = quantity_si_unit(it.text());
            }
    }
    d->signals_.push_back({cb.name + "." + o.name, static_cast<int>(b), static_cast<int>(p), 0, o.size, unit});
  }
  d->ports_.resize(need, -1);
  cb.output_signal = {d->ports_.data() + first, outs.size()};
  cb.input_signal = {d->ports_.data() + first + outs.size(), n_in};
}

// A block whose inputs name blocks built before it (a diagram written in the order its signals
// flow: most of them) is wired as soon as it is built, while its spec, its Block object and its
// sources are still in the caches; wiring, a pass over every block after all are built, read
// them back from memory once a diagram outgrew the caches. Only when every input resolves
// without a word to say (its port, by name or position, driven once; its source a block built
// already, through a plain output name or its only output, of the input's size and task) and
// every port is driven: anything else, wiring does as before, with its messages in their order.
bool CompilePhases::prewire(CompileState& st) {
  Diagram* d = st.d.get();
  const std::size_t b = d->blocks_.size() - 1;
  const auto& cb = d->blocks_[b];
  const BlockSpec& bs = *st.built_from[b];
  const auto& ins = cb.block->inputs();
  constexpr std::size_t kMaxPorts = 16;  // more: left to wiring
  if (bs.inputs.size() != ins.size() || ins.size() > kMaxPorts) return false;
  std::array<int, kMaxPorts> sig_of{};
  sig_of.fill(-1);
  for (const auto& is : bs.inputs) {
    int port = is.index;
    if (!is.port.empty()) port = cb.block->input_index(is.port);
    if (port < 0 || static_cast<std::size_t>(port) >= ins.size() || sig_of[static_cast<std::size_t>(port)] >= 0) return false;
    const int src = d->find_block(is.source.block);
    if (src < 0) return false;
    const auto& from = d->blocks_[static_cast<std::size_t>(src)];
    int from_port = -1;
    if (is.source.port.empty()) from_port = from.output_signal.size() == 1 ? 0 : -1;
    else if (is.source.port.find_first_of(".[") == std::string::npos) from_port = from.block->output_index(is.source.port);
    if (from_port < 0) return false;
    const int sig = from.output_signal[static_cast<std::size_t>(from_port)];
    if (d->signals_[static_cast<std::size_t>(sig)].size != ins[static_cast<std::size_t>(port)].size) return false;
    if (from.task != cb.task && !from.block->is_rate_transition() && !cb.block->is_rate_transition()) return false;
    sig_of[static_cast<std::size_t>(port)] = sig;
  }
  // As many inputs as ports and none twice: every port is driven.
  int* const in_signal = d->ports_.data() + st.port_first[b] + cb.output_signal.size();
  for (std::size_t p = 0; p < ins.size(); ++p) {
    in_signal[p] = sig_of[p];
    if (cb.block->any_feedthrough(static_cast<int>(p)))
      st.edges.emplace_back(d->signals_[static_cast<std::size_t>(sig_of[p])].block, static_cast<int>(b));
  }
  return true;
}

// Wiring: every input driven once, by a signal of its size and rate.
bool CompilePhases::wiring(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  std::vector<std::string> all_names;  // for "did you mean", filled on the first unknown source
  st.edges.reserve(d->ports_.size() - d->signals_.size());  // prewire's are in already
  std::vector<const InputSpec*> driver;  // per input port of the block at hand: its first driver
  // Wiring.
  for (std::size_t b = 0; b < d->blocks_.size(); ++b) {
    if (b < st.prewired.size() && st.prewired[b]) continue;
    auto& cb = d->blocks_[b];
    const BlockSpec& bs = *st.built_from[b];
    if (b + kLookAhead < d->blocks_.size() && !(b + kLookAhead < st.prewired.size() && st.prewired[b + kLookAhead]))
      for (const auto& is : st.built_from[b + kLookAhead]->inputs) prefetch_name(d->name_slots_, is.source.block);
    const auto& ins = cb.block->inputs();
    std::vector<std::string> in_names;  // for the messages, listed on the first wrong input
    auto input_names = [&] {
      if (in_names.empty())
        for (const auto& i : ins) in_names.push_back(i.name);
    };
    driver.assign(ins.size(), nullptr);
    int* const in_signal = d->ports_.data() + st.port_first[b] + cb.output_signal.size();
    for (const auto& is : bs.inputs) {
      int port = -1;
      if (!is.port.empty()) {
        port = cb.block->input_index(is.port);
        if (port < 0) {
          input_names();
          std::string sug = closest_match(is.port, in_names);
          diag.error(is.source.mark, "block " + describe(cb) + " has no input '" + is.port + "'" +
                                         (sug.empty() ? "" : "; did you mean '" + sug + "'?") + "; inputs: " +
                                         (in_names.empty() ? std::string("none") : quoted_list(in_names, " and ")));
          continue;
        }
      } else {
        if (is.index < 0 || static_cast<std::size_t>(is.index) >= ins.size()) {
          input_names();
          diag.error(is.source.mark, "block " + describe(cb) + " has " + std::to_string(ins.size()) + " input" +
                                         (ins.size() == 1 ? "" : "s") + " (" +
                                         (in_names.empty() ? std::string("none") : quoted_list(in_names, " and ")) +
                                         "); input #" + std::to_string(is.index + 1) + " is one too many");
          continue;
        }
        port = is.index;
      }
      if (driver[static_cast<std::size_t>(port)]) {
        diag.error(is.source.mark, "input '" + ins[static_cast<std::size_t>(port)].name + "' of block " + describe(cb) +
                                       " is driven twice: by '" + driver[static_cast<std::size_t>(port)]->source.str() +
                                       "' (at " + driver[static_cast<std::size_t>(port)]->source.mark.str() + ") and by '" +
                                       is.source.str() + "'");
        continue;
      }
      driver[static_cast<std::size_t>(port)] = &is;
      // Resolve the source.
      const int src_block = d->find_block(is.source.block);
      if (src_block < 0) {
        if (st.failed.count(is.source.block)) continue;  // the source block failed; already reported
        // The candidate names, built once per compile: rebuilt per unknown source, thousands of
        // typos in a large file made this loop quadratic.
        if (all_names.empty()) {
          all_names.reserve(spec.blocks.size() + spec.modules.size());
          for (const auto& x : spec.blocks) all_names.push_back(x.name);
          for (const auto& x : spec.modules) all_names.push_back(x.name);
        }
        std::string sug = closest_match(is.source.block, all_names);
        diag.error(is.source.mark, "input '" + ins[static_cast<std::size_t>(port)].name + "' of block '" + cb.name +
                                       "' refers to unknown block '" + is.source.block + "'" +
                                       (sug.empty() ? "" : "; did you mean '" + sug + "'?"));
        continue;
      }
      int sig = -1, elem = -1;
      // `block.port` with a plain port name (the common case) is resolved here: resolve_signal
      // would join the two, split them again and look the block up a second time. A block's name
      // holds no '.' nor '[', so what resolve_signal finds is the same.
      const auto& from = d->blocks_[static_cast<std::size_t>(src_block)];
      const int from_port = is.source.port.empty() || is.source.port.find_first_of(".[") != std::string::npos
                                ? -1
                                : from.block->output_index(is.source.port);
      if (from_port >= 0) {
        sig = from.output_signal[static_cast<std::size_t>(from_port)];
      } else {
        std::string err;
        if (!d->resolve_signal(is.source.str(), sig, elem, err)) {
          diag.error(is.source.mark, "input '" + ins[static_cast<std::size_t>(port)].name + "' of block '" + cb.name + "': " + err);
          continue;
        }
      }
      const auto& si = d->signals_[static_cast<std::size_t>(sig)];
      int want = ins[static_cast<std::size_t>(port)].size;
      if (elem >= 0) {
        // An input is bound to a whole output signal (one arena slice per port), so one element
        // cannot be wired directly: say so instead of reporting the vector's size.
        diag.error(is.source.mark, "input '" + ins[static_cast<std::size_t>(port)].name + "' of block " + describe(cb) +
                                       ": '" + is.source.str() + "' picks element " + std::to_string(elem) + " of the " +
                                       std::to_string(si.size) + "-element '" + si.name +
                                       "', but wiring takes whole signals; pick it with a signal.selector block {width: " +
                                       std::to_string(si.size) + ", indices: [" + std::to_string(elem) + "], in: " + si.name +
                                       "} and wire its output");
        continue;
      }
      if (si.size != want) {
        diag.error(is.source.mark, "size mismatch: '" + si.name + "' has " + std::to_string(si.size) + " element" +
                                       (si.size == 1 ? "" : "s") + " but input '" + ins[static_cast<std::size_t>(port)].name +
                                       "' of block " + describe(cb) + " takes " + std::to_string(want));
        continue;
      }
      const auto& src = d->blocks_[static_cast<std::size_t>(si.block)];
      if (src.task != cb.task && !src.block->is_rate_transition() && !cb.block->is_rate_transition()) {
        diag.error(is.source.mark, "rate crossing without a rate transition: '" + si.name + "' (task '" +
                                       d->tasks_[static_cast<std::size_t>(src.task)].name + "') drives block '" + cb.name +
                                       "' (task '" + d->tasks_[static_cast<std::size_t>(cb.task)].name +
                                       "'); put a rate.hold or rate.delay block between them");
        continue;
      }
      in_signal[port] = sig;
    }
    for (std::size_t p = 0; p < ins.size(); ++p) {
      if (!driver[p]) {
        diag.error(cb.mark, "input '" + ins[p].name + "' of block " + describe(cb) + " is not connected" +
                                " (size " + std::to_string(ins[p].size) + ")");
      } else if (cb.input_signal[p] >= 0 && cb.block->any_feedthrough(static_cast<int>(p))) {
        st.edges.emplace_back(d->signals_[static_cast<std::size_t>(cb.input_signal[p])].block, static_cast<int>(b));
      }
    }
  }
  return diag.error_count() == st.errors_before;
}

// Ground truth (true_* channels) never reaches an actuator, through any chain of blocks.
bool CompilePhases::ground_truth(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // Ground truth never reaches an actuator: walk upstream from every output channel of every
  // module, through all block inputs (feedthrough or not: a delayed copy is still a copy), and
  // stop at module port blocks, whose outputs are what the machine's sensors deliver. Reaching a
  // ground-truth channel (an emulator's true_*) is an error: the controller would use a signal
  // the real machine does not have, and its results would be worth nothing. Without a module
  // there is no actuator, and no pass over every block to find one.
  if (!d->modules_.empty()) {
    std::vector<int> seen(d->blocks_.size(), -1), via(d->blocks_.size(), -1);
    int root = 0;
    for (std::size_t m = 0; m < d->blocks_.size(); ++m) {
      const auto& mb = d->blocks_[m];
      if (mb.module < 0) continue;
      for (std::size_t p = 0; p < mb.input_signal.size(); ++p) {
        std::vector<int> stack;
        ++root;  // a fresh visit mark per (module, output channel)
        auto visit_signal = [&](int sig, int from_block) -> int {
          const auto& si = d->signals_[static_cast<std::size_t>(sig)];
          const auto& src = d->blocks_[static_cast<std::size_t>(si.block)];
          if (src.module >= 0) {
            int k = 0;
            for (const auto& ch : d->modules_[static_cast<std::size_t>(src.module)].channels) {
              if (ch.dir != Direction::Input) continue;
              if (k++ == si.port) return ch.ground_truth ? sig : -1;
            }
            return -1;
          }
          if (seen[static_cast<std::size_t>(si.block)] != root) {
            seen[static_cast<std::size_t>(si.block)] = root;
            via[static_cast<std::size_t>(si.block)] = from_block;
            stack.push_back(si.block);
          }
          return -1;
        };
        int hit = -1, hit_from = static_cast<int>(m);
        hit = visit_signal(mb.input_signal[p], static_cast<int>(m));
        while (hit < 0 && !stack.empty()) {
          const int b = stack.back();
          stack.pop_back();
          for (int sig : d->blocks_[static_cast<std::size_t>(b)].input_signal) {
            if ((hit = visit_signal(sig, b)) >= 0) {
              hit_from = b;
              break;
            }
          }
        }
        if (hit < 0) continue;
        std::string path;
        for (int b = hit_from; b >= 0 && b != static_cast<int>(m); b = via[static_cast<std::size_t>(b)])
          path += (path.empty() ? "" : " -> ") + d->blocks_[static_cast<std::size_t>(b)].name;
        diag.error(mb.mark, "output '" + mb.block->inputs()[p].name + "' of I/O module '" + mb.name +
                                "' depends on the ground-truth channel '" + d->signals_[static_cast<std::size_t>(hit)].name +
                                "'" + (path.empty() ? "" : " (through " + path + ")") +
                                "; true_* channels exist only in the emulator, for metrics and displays: feed the "
                                "controller from the measured channels");
      }
    }
  }
  return diag.error_count() == st.errors_before;
}

// Execution order (Kahn, ties by file order); a cycle of feedthrough blocks is printed whole.
bool CompilePhases::order(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // Execution order: Kahn's algorithm over direct-feedthrough edges, ties by file order.
  const std::size_t n = d->blocks_.size();
  // The successors of every block in one array (compressed rows: those of block b are
  // succ[first[b] .. first[b + 1]), in the order a vector per block would hold them): one
  // allocation, not one per block. The edges are wiring's (CompileState::edges).
  std::vector<int> indeg(n, 0);
  std::vector<std::size_t> first(n + 1, 0);
  for (const auto& [src, b] : st.edges) {
    ++first[static_cast<std::size_t>(src) + 1];
    ++indeg[static_cast<std::size_t>(b)];
  }
  for (std::size_t b = 0; b < n; ++b) first[b + 1] += first[b];
  std::vector<int> succ(first[n]);
  {
    std::vector<std::size_t> fill(first.begin(), first.end() - 1);
    for (const auto& [src, b] : st.edges) succ[fill[static_cast<std::size_t>(src)]++] = b;
  }
  // Blocks are stored in file order, so the index is the tie-breaker.
  std::priority_queue<int, std::vector<int>, std::greater<int>> ready;
  for (std::size_t b = 0; b < n; ++b) if (indeg[b] == 0) ready.push(static_cast<int>(b));
  d->order_.reserve(n);
  std::vector<int> indeg_left = indeg;
  while (!ready.empty()) {
    int b = ready.top();
    ready.pop();
    d->order_.push_back(b);
    for (std::size_t e = first[static_cast<std::size_t>(b)]; e < first[static_cast<std::size_t>(b) + 1]; ++e)
      if (--indeg_left[static_cast<std::size_t>(succ[e])] == 0) ready.push(succ[e]);
  }
  if (d->order_.size() != n) {
    // Every block left is on or behind a cycle. Report each cycle once: walk back from the first
    // remaining block along remaining predecessors until a block repeats.
    std::vector<char> done(n, 0), left(n, 0);
    for (std::size_t b = 0; b < n; ++b) left[b] = indeg_left[b] > 0;
    for (int b : d->order_) left[static_cast<std::size_t>(b)] = 0;
    // Predecessor on a cycle: any remaining feedthrough source.
    auto pred = [&](int b, int& via_port) -> int {
      const auto& cb = d->blocks_[static_cast<std::size_t>(b)];
      for (std::size_t p = 0; p < cb.input_signal.size(); ++p) {
        if (!cb.block->any_feedthrough(static_cast<int>(p))) continue;
        int src = d->signals_[static_cast<std::size_t>(cb.input_signal[p])].block;
        if (left[static_cast<std::size_t>(src)]) { via_port = static_cast<int>(p); return src; }
      }
      return -1;
    };
    int reported = 0;
    for (std::size_t start = 0; start < n && reported < 5; ++start) {
      if (!left[start] || done[start]) continue;
      std::vector<int> path;
      std::vector<int> ports;
      std::unordered_map<int, std::size_t> pos;
      int b = static_cast<int>(start);
      while (b >= 0 && !pos.count(b)) {
        pos[b] = path.size();
        path.push_back(b);
        int via = -1;
        int p = pred(b, via);
        ports.push_back(via);
        b = p;
      }
      for (int x : path) done[static_cast<std::size_t>(x)] = 1;
      if (b < 0) continue;
      // path[pos[b]..] is the cycle in reverse (each element's predecessor follows it).
      std::vector<int> cyc(path.begin() + static_cast<long>(pos[b]), path.end());
      std::vector<int> cports(ports.begin() + static_cast<long>(pos[b]), ports.end());
      std::reverse(cyc.begin(), cyc.end());
      std::reverse(cports.begin(), cports.end());
      // Now cyc[i] feeds cyc[i+1] (through input port cports[i+1] of cyc[i+1]); rotate so that
      // the first block in file order leads.
      std::size_t lead = static_cast<std::size_t>(std::min_element(cyc.begin(), cyc.end()) - cyc.begin());
      std::rotate(cyc.begin(), cyc.begin() + static_cast<long>(lead), cyc.end());
      std::rotate(cports.begin(), cports.begin() + static_cast<long>(lead), cports.end());
      std::string msg = "algebraic loop through " + std::to_string(cyc.size()) + " block" + (cyc.size() == 1 ? "" : "s") + ": ";
      for (std::size_t i = 0; i < cyc.size(); ++i) {
        const auto& cb = d->blocks_[static_cast<std::size_t>(cyc[i])];
        const auto& nx = d->blocks_[static_cast<std::size_t>(cyc[(i + 1) % cyc.size()])];
        int port = cports[(i + 1) % cyc.size()];
        int sig = nx.input_signal[static_cast<std::size_t>(port)];
        msg += describe(cb) + " --" + d->signals_[static_cast<std::size_t>(sig)].name + "--> " +
               nx.name + "." + nx.block->inputs()[static_cast<std::size_t>(port)].name;
        msg += (i + 1 < cyc.size()) ? ", " : "";
      }
      msg += "; every block on it feeds its input straight through: break the loop with a block that holds state "
             "(discrete.unit_delay, discrete.integrator, or a plant)";
      diag.error(d->blocks_[static_cast<std::size_t>(cyc[0])].mark, msg);
      ++reported;
    }
    return false;
  }
  return true;
}

// Arena layout in execution order; totals checked before they are narrowed.
bool CompilePhases::layout(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const DiagramSpec& spec = st.spec;
  (void)spec;
  // Arenas, laid out in execution order for locality.
  // 64-bit sums: sizes come from parameters, and their total is checked before it is narrowed.
  long long off = 0, xr = 0, xw = 0, wk = 0;
  for (int b : d->order_) {
    auto& cb = d->blocks_[static_cast<std::size_t>(b)];
    for (int s : cb.output_signal) {
      d->signals_[static_cast<std::size_t>(s)].offset = static_cast<int>(std::min<long long>(off, 1LL << 30));
      off += d->signals_[static_cast<std::size_t>(s)].size;
    }
    cb.state_real_offset = static_cast<int>(std::min<long long>(xr, 1LL << 30));
    cb.state_word_offset = static_cast<int>(std::min<long long>(xw, 1LL << 30));
    xr += cb.block->state_reals();
    xw += cb.block->state_words();
    wk = std::max<long long>(wk, cb.block->work_reals());  // scratch is shared: blocks run one at a time
    cb.work_offset = 0;  // the order holds every block
  }
  constexpr long long kMaxReals = 1LL << 27;  // 1 GiB of doubles: far beyond any real machine
  if (static_cast<long long>(off) + xr + wk > kMaxReals || xw > kMaxReals) {
    diag.error(spec.mark, "the diagram needs " + std::to_string(off) + " signal values and " + std::to_string(xr + xw) +
                              " state values; more than " + std::to_string(kMaxReals) + " are refused");
    return false;
  }
  d->arena_size_ = static_cast<int>(off);
  d->state_reals_ = static_cast<int>(xr);
  d->state_words_ = static_cast<int>(xw);
  d->work_reals_ = static_cast<int>(wk);
  return true;
}

// Retain: every `retain:` entry names blocks with state. A pattern is fnmatch(3) with
// FNM_PATHNAME over block paths; `all` is every block with state. A path written out (no
// wildcard) must exist and have state; a pattern must match at least one block with state
// (a pattern that matches nothing is a typo, never silently an empty retain set).
bool CompilePhases::retain(CompileState& st) {
  Diagram* d = st.d.get();
  Diagnostics& diag = st.diag;
  const std::size_t before = diag.error_count();
  if (st.spec.retain.empty()) return true;  // nothing retained; no pass over every block
  std::vector<unsigned char> keep(d->blocks_.size(), 0);
  auto has_state = [](const CompiledBlock& cb) { return cb.module < 0 && (cb.block->state_reals() + cb.block->state_words()) > 0; };
  std::vector<std::string> stateful;  // for the messages: at most a dozen names
  std::size_t n_stateful = 0;
  for (const auto& cb : d->blocks_)
    if (has_state(cb) && n_stateful++ < 12) stateful.push_back(cb.name);
  if (n_stateful > 12) stateful.push_back("... (" + std::to_string(n_stateful - 12) + " more)");
  for (const auto& r : st.spec.retain) {
    if (r.pattern == "all") {
      for (std::size_t b = 0; b < d->blocks_.size(); ++b) keep[b] = keep[b] || has_state(d->blocks_[b]);
      continue;
    }
    const bool wildcard = r.pattern.find_first_of("*?[") != std::string::npos;
    if (!wildcard) {
      const int b = d->find_block(r.pattern);
      if (b < 0) {
        const std::string sug = closest_match(r.pattern, stateful);
        diag.error(r.mark, "retain: no block '" + r.pattern + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?") +
                               (stateful.empty() ? " (no block of this diagram has state)" : ""));
      } else if (!has_state(d->blocks_[static_cast<std::size_t>(b)])) {
        const auto& cb = d->blocks_[static_cast<std::size_t>(b)];
        diag.error(r.mark, "retain: block '" + r.pattern + "' (" + cb.type + ") has no state to retain" +
                               (stateful.empty() ? "" : "; blocks with state: " + quoted_list(stateful, " and ")));
      } else {
        keep[static_cast<std::size_t>(b)] = 1;
      }
      continue;
    }
    int matched = 0;
    for (std::size_t b = 0; b < d->blocks_.size(); ++b) {
      if (!has_state(d->blocks_[b]) || fnmatch(r.pattern.c_str(), d->blocks_[b].name.c_str(), FNM_PATHNAME) != 0) continue;
      keep[b] = 1;
      ++matched;
    }
    if (matched == 0)
      diag.error(r.mark, "retain: pattern '" + r.pattern + "' matches no block with state" +
                             (stateful.empty() ? " (no block of this diagram has state)" : "; blocks with state: " + quoted_list(stateful, " and ")) +
                             " ('*' does not cross '/')");
  }
  for (std::size_t b = 0; b < keep.size(); ++b)
    if (keep[b]) d->retained_.push_back(static_cast<int>(b));
  return diag.error_count() == before;
}

}  // namespace plcrt
