#include "plcrt/runtime/tuning.hpp"

#include <memory>

#include "plcrt/runtime/registry.hpp"

namespace plcrt {

namespace {
std::string first_error(const Diagnostics& d, const char* fallback) {
  for (const auto& i : d.items())
    if (i.severity == Severity::Error) return i.message;
  return fallback;
}
}  // namespace

ParamStager::ParamStager(Executor& ex) : ex_(ex) {
  for (const auto& cb : ex.diagram().blocks()) current_.push_back(cb.params);
}

TuneResult ParamStager::set(const std::string& block, const std::string& param, const std::string& value_text) {
  TuneResult r;
  r.block = block;
  r.param = param;
  const int b = ex_.diagram().find_block(block);
  if (b < 0) {
    std::vector<std::string> names;
    for (const auto& cb : ex_.diagram().blocks()) names.push_back(cb.name);
    const std::string sug = closest_match(block, names);
    r.reason = "no block '" + block + "'" + (sug.empty() ? "" : "; did you mean '" + sug + "'?");
    return r;
  }
  auto file = std::make_shared<const std::string>("<set " + block + "." + param + ">");
  SourceMark m{file, 1, 1};
  Node value;
  if (!parse_flow(value_text, m, value)) {
    r.reason = "'" + value_text + "' is not a value (a number with an optional unit, or a [list])";
    return r;
  }
  return set(b, param, value);
}

std::unique_ptr<Block> rebuild_block(const BlockType& type, const ParamSet& current, const BlockContext& ctx,
                                     const Block& old, const std::string& param, const Node& value, ParamSet& next,
                                     std::string& reason) {
  const ParamSpec* spec = nullptr;
  std::vector<std::string> tunables, all;
  for (const auto& ps : type.params) {
    if (ps.name == param) spec = &ps;
    if (ps.tunable) tunables.push_back(ps.name);
    all.push_back(ps.name);
  }
  if (!spec) {
    const std::string sug = closest_match(param, all);
    reason = "block '" + ctx.instance + "' (" + type.name + ") has no parameter '" + param + "'" +
             (sug.empty() ? "" : "; did you mean '" + sug + "'?");
    return nullptr;
  }
  if (!spec->tunable) {
    reason = "parameter '" + param + "' of " + type.name + " is structural (it changes ports or memory): change it in the "
             "diagram and reload it; tunable parameters of " + type.name + ": " +
             (tunables.empty() ? std::string("none") : quoted_list(tunables, " and "));
    return nullptr;
  }
  Diagnostics diag;
  ParamValue v;
  if (!convert_param(*spec, value, v, diag)) {
    reason = first_error(diag, "the value was refused");
    return nullptr;
  }
  next = current;
  next.put(param, v);
  std::unique_ptr<Block> blk;
  try {
    blk = type.factory(next, ctx, diag);
  } catch (const std::exception& e) {
    reason = std::string("the block could not be built with it: ") + e.what();
    return nullptr;
  }
  if (!blk || diag.has_errors()) {
    reason = first_error(diag, "the block could not be built with it");
    return nullptr;
  }
  // Same layout, or the swap would corrupt the arenas: a parameter that changes it is
  // structural whatever its declaration says (the contract test holds every type to this).
  bool same = blk->state_reals() == old.state_reals() && blk->state_words() == old.state_words() &&
              blk->work_reals() <= old.work_reals() && blk->inputs().size() == old.inputs().size() &&
              blk->outputs().size() == old.outputs().size();
  for (std::size_t i = 0; same && i < old.inputs().size(); ++i) same = blk->inputs()[i].size == old.inputs()[i].size;
  for (std::size_t i = 0; same && i < old.outputs().size(); ++i) same = blk->outputs()[i].size == old.outputs()[i].size;
  if (!same) {
    reason = "with this value '" + param + "' changes the block's ports or memory; change it in the diagram and reload it";
    return nullptr;
  }
  return blk;
}

TuneResult ParamStager::set(int b, const std::string& param, const Node& value) {
  TuneResult r;
  const auto& cb = ex_.diagram().blocks()[static_cast<std::size_t>(b)];
  r.block = cb.name;
  r.param = param;
  if (!cb.type_info) {
    r.reason = "'" + cb.name + "' is an I/O module; its parameters are the device's, set in the diagram or station file";
    return r;
  }
  ParamSet& cur = current_[static_cast<std::size_t>(b)];
  if (cur.has(param)) r.old_value = cur.get(param).str();
  const auto& task = ex_.diagram().tasks()[static_cast<std::size_t>(cb.task)];
  BlockContext ctx{cb.name, cb.mark, ex_.diagram().base_period(), task.period};
  ParamSet next;
  auto blk = rebuild_block(*cb.type_info, cur, ctx, *cb.block, param, value, next, r.reason);
  if (!blk) return r;
  auto tb = std::make_unique<TunedBlock>();
  tb->block = b;
  tb->instance = std::move(blk);
  tb->params = next;
  if (!ex_.post(tb)) {
    r.reason = "too many changes waiting for the next scan; try again";
    return r;
  }
  ++posted_;
  cur = std::move(next);
  r.new_value = cur.get(param).str();
  r.accepted = true;
  return r;
}

std::size_t ParamStager::collect() {
  std::size_t n = 0;
  while (auto p = ex_.take_retired()) ++n;
  return n;
}

}  // namespace plcrt
