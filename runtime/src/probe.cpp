#include "plcrt/runtime/probe.hpp"

#include <cmath>

namespace plcrt {

namespace {
struct KindName {
  MetricKind k;
  const char* n;
};
constexpr KindName kKinds[] = {
    {MetricKind::Max, "max"},         {MetricKind::Min, "min"},   {MetricKind::MaxAbs, "max_abs"},
    {MetricKind::Mean, "mean"},       {MetricKind::MeanAbs, "mean_abs"}, {MetricKind::Rms, "rms"},
    {MetricKind::Final, "final"},     {MetricKind::SettlingTime, "settling_time"},
    {MetricKind::ValueAt, "value_at"},
};
}  // namespace

const char* metric_kind_name(MetricKind k) {
  for (const auto& x : kKinds) if (x.k == k) return x.n;
  return "?";
}
std::optional<MetricKind> metric_kind_from(const std::string& s) {
  for (const auto& x : kKinds) if (s == x.n) return x.k;
  return std::nullopt;
}
std::vector<std::string> metric_kind_names() {
  std::vector<std::string> v;
  for (const auto& x : kKinds) v.emplace_back(x.n);
  return v;
}

bool resolve_scalar(const Diagram& d, const std::string& ref, const SourceMark& m, int& offset, Diagnostics& diag) {
  int sig = -1, elem = -1;
  std::string err;
  if (!d.resolve_signal(ref, sig, elem, err)) {
    diag.error(m, err);
    return false;
  }
  const auto& si = d.signals()[static_cast<std::size_t>(sig)];
  if (elem < 0) {
    if (si.size != 1) {
      diag.error(m, "'" + ref + "' has " + std::to_string(si.size) + " elements; name one, like '" + ref + "[0]'");
      return false;
    }
    elem = 0;
  }
  offset = si.offset + elem;
  return true;
}

bool MetricProbe::bind(const Diagram& d, const MetricSpec& s, Diagnostics& diag) {
  spec_ = s;
  bool ok = resolve_scalar(d, s.signal, s.mark, a_, diag);
  if (!s.minus.empty()) ok = resolve_scalar(d, s.minus, s.mark, b_, diag) && ok;
  return ok;
}

void MetricProbe::sample(double t, std::span<const double> arena) {
  if (a_ < 0) return;  // never bound (or its signal did not resolve): nothing to read
  const double eps = 1e-12;
  if (spec_.kind == MetricKind::ValueAt) {
    // The first sample at or after `at`.
    if (std::isnan(at_value_) && t + eps >= spec_.at) {
      at_value_ = arena[static_cast<std::size_t>(a_)] - (b_ >= 0 ? arena[static_cast<std::size_t>(b_)] : 0.0);
      ++n_;
    }
    return;
  }
  if (t + eps < spec_.from || t > spec_.to + eps) return;
  const double x = arena[static_cast<std::size_t>(a_)] - (b_ >= 0 ? arena[static_cast<std::size_t>(b_)] : 0.0);
  switch (spec_.kind) {
    case MetricKind::Max: acc_ = n_ ? std::max(acc_, x) : x; break;
    case MetricKind::Min: acc_ = n_ ? std::min(acc_, x) : x; break;
    case MetricKind::MaxAbs: acc_ = std::max(acc_, std::abs(x)); break;
    case MetricKind::Mean: acc_ += x; break;
    case MetricKind::MeanAbs: acc_ += std::abs(x); break;
    case MetricKind::Rms: acc2_ += x * x; break;
    case MetricKind::Final: break;
    case MetricKind::SettlingTime: {
      // Track the start of the current in-band run; the settling time is where the final run
      // began (exact on the scan grid).
      const bool inside = std::abs(x - spec_.target) <= spec_.band;
      if (!inside) any_out_ = true;
      if (inside && (n_ == 0 || last_out_ < 0)) last_out_ = t;  // run starts here
      if (!inside) last_out_ = -1;
      break;
    }
    case MetricKind::ValueAt: break;
  }
  last_ = x;
  last_t_ = t;
  ++n_;
}

double MetricProbe::value() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (spec_.kind == MetricKind::ValueAt) return at_value_;
  if (n_ == 0) return nan;
  switch (spec_.kind) {
    case MetricKind::Max:
    case MetricKind::Min:
    case MetricKind::MaxAbs: return acc_;
    case MetricKind::Mean:
    case MetricKind::MeanAbs: return acc_ / static_cast<double>(n_);
    case MetricKind::Rms: return std::sqrt(acc2_ / static_cast<double>(n_));
    case MetricKind::Final: return last_;
    case MetricKind::SettlingTime:
      if (last_out_ < 0) return std::numeric_limits<double>::infinity();  // outside at the end
      if (!any_out_) return 0.0;
      if (last_t_ - last_out_ + 1e-12 < spec_.hold) return std::numeric_limits<double>::infinity();  // not held
      return last_out_ - spec_.from;
    case MetricKind::ValueAt: return at_value_;
  }
  return nan;
}

}  // namespace plcrt
