#include "plcrt/runtime/remote.hpp"

#include <algorithm>
#include <cmath>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt {

namespace {

// "ax1/pid.kp" -> ("ax1/pid", "kp"): block names may hold '/' and '.'-free parameter names
// follow the last '.'.
bool split_param(const std::string& target, std::string& block, std::string& param) {
  const auto dot = target.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == target.size()) return false;
  block = target.substr(0, dot);
  param = target.substr(dot + 1);
  return true;
}

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

const char* remote_kind_name(RemoteKind k) {
  switch (k) {
    case RemoteKind::Set: return "set";
    case RemoteKind::Force: return "force";
    case RemoteKind::Unforce: return "unforce";
    case RemoteKind::Ack: return "ack";
    case RemoteKind::Reload: return "reload";
  }
  return "?";
}

std::vector<RemoteGate::PolicyError> RemoteGate::check(const RemotePolicy& p, const Diagram& d) {
  std::vector<PolicyError> out;
  for (std::size_t i = 0; i < p.writable.size(); ++i) {
    const std::string& w = p.writable[i];
    std::string block, param;
    if (!split_param(w, block, param)) {
      out.push_back({true, i, "'" + w + "' is not a parameter; expected block.param"});
      continue;
    }
    const int b = d.find_block(block);
    if (b < 0) {
      std::vector<std::string> names;
      for (const auto& cb : d.blocks()) names.push_back(cb.name);
      const std::string sug = closest_match(block, names);
      out.push_back({true, i, "no block '" + block + "' in the diagram" + (sug.empty() ? "" : "; did you mean '" + sug + "'?")});
      continue;
    }
    const auto& cb = d.blocks()[static_cast<std::size_t>(b)];
    const ParamSpec* spec = nullptr;
    std::vector<std::string> tunables;
    if (cb.type_info)
      for (const auto& ps : cb.type_info->params) {
        if (ps.name == param) spec = &ps;
        if (ps.tunable) tunables.push_back(ps.name);
      }
    if (!spec)
      out.push_back({true, i, "block '" + block + "' (" + cb.type + ") has no parameter '" + param + "'" +
                                  (tunables.empty() ? "" : "; its tunable ones: " + quoted_list(tunables, " and "))});
    else if (!spec->tunable)
      out.push_back({true, i, "'" + w + "' is structural, not tunable: it cannot change while the diagram runs" +
                                  (tunables.empty() ? std::string(" (block '" + block + "' has no tunable parameter)")
                                                    : "; tunable: " + quoted_list(tunables, " and "))});
  }
  for (std::size_t i = 0; i < p.forcible.size(); ++i) {
    int s = -1, e = -1;
    std::string err;
    if (!d.resolve_signal(p.forcible[i], s, e, err)) out.push_back({false, i, err});
  }
  return out;
}

bool RemoteGate::admit(const RemoteCommand& c, double now_s, RemoteOutcome& refused) {
  // A token bucket per client: `rate_limit` commands a second, a burst of as many.
  const double cap = std::max(1.0, p_.rate_limit);
  auto [it, fresh] = buckets_.try_emplace(c.client, Bucket{cap, now_s});
  Bucket& b = it->second;
  if (!fresh) b.tokens = std::min(cap, b.tokens + (now_s - b.last) * p_.rate_limit);
  b.last = now_s;
  if (b.tokens < 1.0) {
    refused = RemoteOutcome{};
    refused.reason = "rate limited: more than " + number_text(p_.rate_limit) + " commands a second from '" + c.client +
                     "'; retry later";
    return false;
  }
  b.tokens -= 1.0;
  return true;
}

RemoteOutcome RemoteGate::handle(const RemoteCommand& c, Executor& ex, ParamStager& stager, double now_s) {
  RemoteOutcome o;
  if (!admit(c, now_s, o)) return o;
  const Diagram& d = ex.diagram();
  switch (c.kind) {
    case RemoteKind::Set: {
      std::string block, param;
      if (!split_param(c.target, block, param)) {
        o.reason = "'" + c.target + "' is not a parameter; expected block.param";
        return o;
      }
      if (std::find(p_.writable.begin(), p_.writable.end(), c.target) == p_.writable.end()) {
        o.reason = "'" + c.target + "' is read-only remotely: the station's dds.writable does not list it" +
                   (p_.writable.empty() ? std::string(" (it lists none)") : " (it lists " + quoted_list(p_.writable, " and ") + ")");
        return o;
      }
      const TuneResult r = stager.set(block, param, c.value);
      o.accepted = r.accepted;
      o.old_value = r.old_value;
      o.new_value = r.new_value;
      o.reason = r.accepted ? "applied at the next scan" : r.reason;
      return o;
    }
    case RemoteKind::Force:
    case RemoteKind::Unforce: {
      int s = -1, e = -1;
      std::string err;
      if (!d.resolve_signal(c.target, s, e, err)) {
        o.reason = err;
        return o;
      }
      bool listed = false;
      for (const auto& f : p_.forcible) {
        int fs = -1, fe = -1;
        std::string ferr;
        if (d.resolve_signal(f, fs, fe, ferr) && fs == s && (fe < 0 || fe == e)) listed = true;
      }
      if (!listed) {
        o.reason = "'" + c.target + "' may not be forced remotely: the station's dds.forcible does not list it" +
                   (p_.forcible.empty() ? std::string(" (it lists none)") : " (it lists " + quoted_list(p_.forcible, " and ") + ")");
        return o;
      }
      const auto key = std::make_pair(s, e);
      const auto was = forced_.find(key);
      o.old_value = was == forced_.end() ? "not forced" : number_text(was->second);
      Executor::Request rq;
      rq.signal = s;
      rq.element = e;
      if (c.kind == RemoteKind::Force) {
        double v = 0;
        const std::string& unit = d.signals()[static_cast<std::size_t>(s)].unit;
        if (!parse_quantity(c.value, unit, v, err)) {
          o.reason = "'" + c.value + "': " + err;
          return o;
        }
        if (!std::isfinite(v)) {
          o.reason = "'" + c.value + "' is not finite; expected a finite value to force";
          return o;
        }
        rq.kind = Executor::Request::Kind::Force;
        rq.value = v;
        o.new_value = number_text(v);
      } else {
        rq.kind = Executor::Request::Kind::Unforce;
        o.new_value = "not forced";
      }
      if (!ex.post(rq)) {
        o.reason = "the executor's command queue is full; retry after a scan";
        return o;
      }
      if (c.kind == RemoteKind::Force) forced_[key] = rq.value;
      else forced_.erase(key);
      o.accepted = true;
      o.reason = "applied at the next scan";
      return o;
    }
    case RemoteKind::Ack: {
      Executor::Request rq;
      rq.kind = Executor::Request::Kind::ClearFault;
      if (!ex.post(rq)) {
        o.reason = "the executor's command queue is full; retry after a scan";
        return o;
      }
      o.accepted = true;
      o.reason = "fault acknowledged: cleared at the next scan (a cause still present faults again)";
      return o;
    }
    case RemoteKind::Reload:
      o.reason = "a reload is run by the service, not by the gate";
      return o;
  }
  return o;
}

std::string RemoteGate::audit_line(const RemoteCommand& c, const RemoteOutcome& o) {
  std::string s = "audit: " + c.client + " " + remote_kind_name(c.kind);
  if (!c.target.empty()) s += " " + c.target;
  if (c.kind == RemoteKind::Set || c.kind == RemoteKind::Force || c.kind == RemoteKind::Unforce) {
    if (o.accepted) s += " " + o.old_value + " -> " + o.new_value;
    else if (!c.value.empty()) s += " = " + c.value;
  }
  s += o.accepted ? ": accepted" : ": refused: " + o.reason;
  return s;
}

}  // namespace plcrt
