#include "plcrt/diagrams/testcase.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"
#include "plcrt/runtime/probe.hpp"
#include "plcrt/runtime/sim.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt {
namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

bool number(const Node* n, double& out, Diagnostics& diag, const std::string& what) {
  if (!n) return false;
  if (!n->as_double(out)) {
    // Allow quantities ("5 mm") for values in SI: try every common unit family by parsing
    // as a plain number first; otherwise ask for SI.
    diag.error(n->mark(), what + ": expected a number (SI units), found '" + (n->is_scalar() ? n->text() : n->kind_name()) + "'");
    return false;
  }
  return true;
}

// A value in the signal's unit: a plain number (SI) now, or a quantity ("0.5 mm") kept for
// conversion once the signal's unit is known. False when absent or malformed.
bool signal_value(const Node* n, double& out, AssertionSpec& as, const char* field, Diagnostics& diag, const std::string& what) {
  if (!n) return false;
  if (n->as_double(out)) return true;
  if (n->is_scalar()) {
    // Validate the unit now (so a typo is reported by position even if the case is never run).
    double si = 0;
    std::string err;
    if (parse_quantity(n->text(), kSignalUnit, si, err)) {
      as.quantities.push_back({field, n->text(), n->mark()});
      out = si;
      return true;
    }
    diag.error(n->mark(), what + ": " + err);
    return false;
  }
  diag.error(n->mark(), what + ": expected a number or a quantity like '0.5 mm', found a " + n->kind_name());
  return false;
}

// A time in a test file: a run starts at t = 0, so a negative time cannot be meant.
bool time_of(const Node* n, double& out, Diagnostics& diag, const std::string& what) {
  if (!n) return false;
  if (!read_quantity(*n, "s", out, diag, what)) return false;
  if (out < 0) {
    diag.error(n->mark(), what + ": " + n->text() + " is negative; a run starts at t = 0");
    return false;
  }
  return true;
}

// A tolerance, band or error bound: a non-negative number.
// A value already read (a number, or a quantity in the signal's unit) must not be negative.
bool not_negative(const Node* n, double v, Diagnostics& diag, const std::string& what) {
  if (v < 0) {
    diag.error(n->mark(), what + " is negative (" + n->text() + "); expected a value >= 0");
    return false;
  }
  return true;
}


// min <= max of a band assertion.
void check_band(const Node& a, const AssertionSpec& as, Diagnostics& diag, const std::string& what) {
  if (as.min && as.max && !(*as.min <= *as.max))
    diag.error(a.find("max")->mark(), what + ": 'min' " + num(*as.min) + " is above 'max' " + num(*as.max) +
                                          "; no value can pass (expected min <= max)");
}

}  // namespace

std::string AssertionSpec::describe() const {
  switch (kind) {
    case Kind::At: return signal + " at t=" + num(t) + " s == " + num(value) + " +/- " + num(tol);
    case Kind::Always:
      return signal + " always in [" + (min ? num(*min) : "-inf") + ", " + (max ? num(*max) : "inf") + "]";
    case Kind::Eventually:
      return signal + " reaches [" + (min ? num(*min) : "-inf") + ", " + (max ? num(*max) : "inf") + "] by t=" + num(by) + " s";
    case Kind::Settles: return signal + " settles within " + num(target) + " +/- " + num(band) + " by t=" + num(by) + " s";
    case Kind::MaxError: return "|" + signal + " - " + reference + "| <= " + num(max_error) + " from t=" + num(from) + " s";
    case Kind::Metric:
      return "metric " + signal + " in [" + (min ? num(*min) : "-inf") + ", " + (max ? num(*max) : "inf") + "]";
  }
  return "";
}

bool load_test_file(const std::string& path, TestFileSpec& out, Diagnostics& diag) {
  const std::size_t before = diag.error_count();
  Node root;
  if (!read_yaml_file(path, root, diag)) return false;
  out.path = path;
  auto file = std::make_shared<const std::string>(path);
  if (!root.is_map()) {
    diag.error(root.mark().known() ? root.mark() : SourceMark{file, 1, 1},
               "a test file is a mapping with 'diagram' and 'cases' keys");
    return false;
  }
  check_keys(root, {"diagram", "cases", "doc"}, "the test file", diag);
  const Node* d = root.find("diagram");
  if (!d || !d->is_scalar()) {
    diag.error(d ? d->mark() : root.mark(), "missing 'diagram': the path of the diagram under test, relative to this file");
  } else {
    fs::path p(d->text());
    if (p.is_relative()) p = fs::path(path).parent_path() / p;
    out.diagram = p.lexically_normal().string();
    out.diagram_mark = d->mark();
    std::error_code ec;
    const auto st = fs::status(out.diagram, ec);
    if (ec || !fs::exists(st)) diag.error(d->mark(), "the diagram '" + out.diagram + "' does not exist (the path is relative to this file)");
    else if (!fs::is_regular_file(st)) diag.error(d->mark(), "the diagram '" + out.diagram + "' is not a file");
  }
  const Node* cases = root.find("cases");
  if (!cases || !cases->is_list() || cases->items().empty()) {
    diag.error(cases ? cases->mark() : root.mark(), "missing 'cases': a non-empty list of test cases");
    return false;
  }
  for (const auto& c : cases->items()) {
    if (!c.is_map()) {
      diag.error(c.mark(), "a test case is a mapping with 'name' and 'expect'");
      continue;
    }
    check_keys(c, {"name", "set", "duration", "stimuli", "expect", "doc"}, "a test case", diag);
    TestCaseSpec tc;
    tc.mark = c.mark();
    if (const Node* n = c.find("name"); n && n->is_scalar()) tc.name = n->text();
    else diag.error(c.mark(), "a test case needs a 'name'");
    if (const Node* s = c.find("set")) {
      if (!s->is_map()) diag.error(s->mark(), "'set' must be a mapping block.param -> value");
      else for (const auto& e : s->entries()) {
        if (e.key.find('.') == std::string::npos) diag.error(e.key_mark, "'set' key '" + e.key + "' must be block.param");
        else tc.overrides.emplace_back(e.key, e.value);
      }
    }
    if (const Node* n = c.find("duration")) {
      double v;
      if (time_of(n, v, diag, "'duration'")) {
        if (!(v > 0)) diag.error(n->mark(), "'duration' must be positive, found " + n->text());
        else tc.duration = v;
      }
    }
    if (const Node* st = c.find("stimuli")) {
      if (!st->is_map()) diag.error(st->mark(), "'stimuli' must be a mapping signal -> {steps: [[t, v], ...]} or {linear: ...} or a number");
      else for (const auto& e : st->entries()) {
        StimulusSpec s;
        s.signal = e.key;
        s.mark = e.key_mark;
        const Node* pts = nullptr;
        if (e.value.is_scalar()) {
          double v;
          if (number(&e.value, v, diag, "stimulus '" + e.key + "'")) s.points.emplace_back(0.0, v);
        } else if (e.value.is_map()) {
          check_keys(e.value, {"steps", "linear"}, "stimulus '" + e.key + "'", diag);
          pts = e.value.find("steps");
          if (!pts) { pts = e.value.find("linear"); s.linear = pts != nullptr; }
          if (!pts) diag.error(e.value.mark(), "stimulus '" + e.key + "' needs 'steps' or 'linear': a list of [time, value]");
        } else {
          diag.error(e.value.mark(), "stimulus '" + e.key + "' must be a number or {steps|linear: [[t, v], ...]}");
        }
        if (pts) {
          if (!pts->is_list()) diag.error(pts->mark(), "expected a list of [time, value] pairs");
          else for (const auto& p : pts->items()) {
            double t, v;
            if (!p.is_list() || p.items().size() != 2) {
              diag.error(p.mark(), "expected a [time, value] pair");
              continue;
            }
            if (time_of(&p.items()[0], t, diag, "stimulus time") && number(&p.items()[1], v, diag, "stimulus value")) {
              if (!s.points.empty() && t <= s.points.back().first)
                diag.error(p.mark(), "stimulus times must increase; " + num(t) + " s follows " + num(s.points.back().first) + " s");
              s.points.emplace_back(t, v);
            }
          }
        }
        tc.stimuli.push_back(std::move(s));
      }
    }
    const Node* ex = c.find("expect");
    if (!ex || !ex->is_list() || ex->items().empty()) {
      diag.error(ex ? ex->mark() : c.mark(), "test case '" + tc.name + "' needs 'expect': a non-empty list of assertions");
    } else {
      for (const auto& a : ex->items()) {
        AssertionSpec as;
        as.mark = a.mark();
        if (!a.is_map()) {
          diag.error(a.mark(), "an assertion is a mapping like {at: 2 s, signal: plant.y, value: 1, tol: 0.01}");
          continue;
        }
        auto sig = [&](const char* key) -> bool {
          const Node* n = a.find(key);
          if (!n || !n->is_scalar()) return false;
          as.signal = n->text();
          return true;
        };
        auto opt = [&](const char* key, std::optional<double>& v) {
          double x;
          if (const Node* n = a.find(key); n && signal_value(n, x, as, key, diag, std::string("'") + key + "'")) v = x;
        };
        if (a.find("at")) {
          as.kind = AssertionSpec::Kind::At;
          check_keys(a, {"at", "signal", "value", "tol"}, "an 'at' assertion", diag);
          time_of(a.find("at"), as.t, diag, "'at'");
          if (!sig("signal")) diag.error(a.mark(), "an 'at' assertion needs 'signal'");
          if (!signal_value(a.find("value"), as.value, as, "value", diag, "'value'") && !a.find("value"))
            diag.error(a.mark(), "an 'at' assertion needs 'value'");
          if (a.find("tol") && signal_value(a.find("tol"), as.tol, as, "tol", diag, "'tol'")) not_negative(a.find("tol"), as.tol, diag, "'tol'");
        } else if (a.find("always")) {
          as.kind = AssertionSpec::Kind::Always;
          check_keys(a, {"always", "min", "max", "from", "to"}, "an 'always' assertion", diag);
          sig("always");
          opt("min", as.min);
          opt("max", as.max);
          if (!as.min && !as.max) diag.error(a.mark(), "an 'always' assertion needs 'min' and/or 'max'");
          if (a.find("from")) time_of(a.find("from"), as.from, diag, "'from'");
          if (a.find("to")) time_of(a.find("to"), as.to, diag, "'to'");
          check_band(a, as, diag, "an 'always' assertion");
          check_window(a, as.from, as.to, "an 'always' assertion", diag);
        } else if (a.find("eventually")) {
          as.kind = AssertionSpec::Kind::Eventually;
          check_keys(a, {"eventually", "min", "max", "by"}, "an 'eventually' assertion", diag);
          sig("eventually");
          opt("min", as.min);
          opt("max", as.max);
          if (!as.min && !as.max) diag.error(a.mark(), "an 'eventually' assertion needs 'min' and/or 'max'");
          check_band(a, as, diag, "an 'eventually' assertion");
          if (a.find("by")) time_of(a.find("by"), as.by, diag, "'by'");
        } else if (a.find("settles")) {
          as.kind = AssertionSpec::Kind::Settles;
          check_keys(a, {"settles", "target", "band", "by"}, "a 'settles' assertion", diag);
          sig("settles");
          if (a.find("target")) signal_value(a.find("target"), as.target, as, "target", diag, "'target'");
          if (signal_value(a.find("band"), as.band, as, "band", diag, "'band'")) not_negative(a.find("band"), as.band, diag, "'band'");
          else if (!a.find("band")) diag.error(a.mark(), "a 'settles' assertion needs 'band'");
          if (!time_of(a.find("by"), as.by, diag, "'by'") && !a.find("by")) diag.error(a.mark(), "a 'settles' assertion needs 'by'");
        } else if (a.find("max_error")) {
          as.kind = AssertionSpec::Kind::MaxError;
          check_keys(a, {"max_error", "reference", "max", "from"}, "a 'max_error' assertion", diag);
          sig("max_error");
          if (const Node* r = a.find("reference"); r && r->is_scalar()) as.reference = r->text();
          else diag.error(a.mark(), "a 'max_error' assertion needs 'reference' (a signal)");
          if (signal_value(a.find("max"), as.max_error, as, "max_error", diag, "'max'")) not_negative(a.find("max"), as.max_error, diag, "'max'");
          else if (!a.find("max")) diag.error(a.mark(), "a 'max_error' assertion needs 'max'");
          if (a.find("from")) time_of(a.find("from"), as.from, diag, "'from'");
        } else if (a.find("metric")) {
          as.kind = AssertionSpec::Kind::Metric;
          check_keys(a, {"metric", "min", "max"}, "a 'metric' assertion", diag);
          sig("metric");
          opt("min", as.min);
          opt("max", as.max);
          if (!as.min && !as.max) diag.error(a.mark(), "a 'metric' assertion needs 'min' and/or 'max'");
          check_band(a, as, diag, "a 'metric' assertion");
        } else {
          diag.error(a.mark(), "unknown assertion; expected one of 'at', 'always', 'eventually', 'settles', 'max_error', 'metric'");
          continue;
        }
        tc.asserts.push_back(std::move(as));
      }
    }
    out.cases.push_back(std::move(tc));
  }
  return diag.error_count() == before;
}

namespace {

// Converts the quantities of an assertion against the unit of the signal it reads.
void convert_quantities(AssertionSpec& a, const std::string& unit, const std::string& signal, Diagnostics& diag) {
  for (const auto& q : a.quantities) {
    double v = 0;
    std::string err;
    if (unit.empty() || unit == "1") {
      diag.error(q.mark, "'" + q.field + "': '" + q.text + "' has a unit, but '" + signal +
                             "' declares none; write the value as a plain number in the signal's own units");
      continue;
    }
    if (!parse_quantity(q.text, unit, v, err)) {
      diag.error(q.mark, "'" + q.field + "' of '" + signal + "' (in " + unit + "): " + err);
      continue;
    }
    if (q.field == "value") a.value = v;
    else if (q.field == "tol") a.tol = v;
    else if (q.field == "min") a.min = v;
    else if (q.field == "max") a.max = v;
    else if (q.field == "target") a.target = v;
    else if (q.field == "band") a.band = v;
    else if (q.field == "max_error") a.max_error = v;
  }
}

std::string signal_unit(const Diagram& d, const std::string& ref) {
  int sig = -1, elem = -1;
  std::string err;
  if (!d.resolve_signal(ref, sig, elem, err)) return {};
  return d.signals()[static_cast<std::size_t>(sig)].unit;
}

}  // namespace

bool run_test_case(const TestFileSpec& file, const TestCaseSpec& tc_in, const Registry& reg, const IoRegistry* io,
                   CaseResult& result, Diagnostics& diag, bool dry_run) {
  TestCaseSpec tc = tc_in;  // quantities are converted in place below
  const std::size_t before = diag.error_count();
  result = CaseResult();
  result.name = tc.name;
  DiagramDoc doc;
  if (!load_diagram(file.diagram, reg, doc, diag)) return false;
  if (!apply_overrides(doc.spec, tc.overrides, diag)) return false;
  auto d = build_diagram(doc, reg, io, diag);
  if (!d) return false;
  IoHost host;
  if (!host.bring_up(*d, diag)) return false;
  Executor ex(*d, host);

  std::vector<Stimulus> stim;
  for (const auto& s : tc.stimuli) {
    Stimulus st;
    std::string err;
    if (!d->resolve_signal(doc.resolve(s.signal), st.signal, st.element, err)) {
      diag.error(s.mark, "stimulus: " + err);
      continue;
    }
    st.linear = s.linear;
    st.points = s.points;
    stim.push_back(std::move(st));
  }
  // Every assertion is evaluated by one or two metric probes.
  struct Check {
    const AssertionSpec* a;
    MetricProbe p1, p2;
    bool eventually_hit = false;
    double eventually_t = 0;
    int eventually_off = -1;
  };
  std::vector<Check> checks;
  std::vector<MetricProbe> metric_probes;
  for (const auto& m : doc.metrics) {
    metric_probes.emplace_back();
    metric_probes.back().bind(*d, m, diag);
  }
  // Values written with units take the unit of the signal they compare with.
  for (auto& a : tc.asserts) {
    if (a.quantities.empty()) continue;
    std::string unit;
    if (a.kind == AssertionSpec::Kind::Metric) {
      for (const auto& mm : doc.metrics)
        if (mm.name == a.signal) unit = mm.kind == MetricKind::SettlingTime ? "s" : signal_unit(*d, mm.signal);
    } else {
      unit = signal_unit(*d, doc.resolve(a.signal));
    }
    convert_quantities(a, unit, a.signal, diag);
  }
  // What can never hold within the run: an `at` or a window that starts after the end.
  const double duration = tc.duration ? *tc.duration : doc.duration.value_or(1.0);
  for (const auto& a : tc.asserts) {
    auto beyond = [&](double t, const char* key) {
      diag.error(a.mark, "'" + std::string(key) + "' at t=" + num(t) + " s lies beyond the end of the run (" + num(duration) +
                             " s); the assertion could never pass: lengthen 'duration' or move it");
    };
    if (a.kind == AssertionSpec::Kind::At && a.t > duration + 1e-12) beyond(a.t, "at");
    if ((a.kind == AssertionSpec::Kind::Always || a.kind == AssertionSpec::Kind::MaxError) && a.from > duration + 1e-12)
      beyond(a.from, "from");
    if ((a.kind == AssertionSpec::Kind::Eventually || a.kind == AssertionSpec::Kind::Settles) && a.by < 1e299 && a.by > duration + 1e-12)
      diag.warning(a.mark, "'by' at t=" + num(a.by) + " s lies beyond the end of the run (" + num(duration) +
                               " s); the run is judged at its end, " + num(duration) + " s");
  }
  if (dry_run) {
    std::vector<double> steps;
    for (const auto& s : tc.stimuli)
      if (!s.linear)
        for (const auto& p : s.points) steps.push_back(p.first);
    // The diagram's own metrics against its step blocks are `check`'s of the diagram; here
    // only against this case's stimuli, and the case's windows against both.
    lint_windows(doc.metrics, *d, steps, diag, /*step_blocks=*/false);
    std::vector<MetricSpec> windows;
    for (const auto& a : tc.asserts) {
      if (a.kind != AssertionSpec::Kind::Always || !(a.to < 1e299)) continue;
      MetricSpec m;
      m.name = "always " + a.signal;
      m.signal = a.signal;
      m.to = a.to;
      m.mark = a.mark;
      windows.push_back(m);
    }
    lint_windows(windows, *d, steps, diag);
  }
  for (const auto& a : tc.asserts) {
    Check c{&a, {}, {}};
    MetricSpec m;
    m.signal = a.kind == AssertionSpec::Kind::Metric ? a.signal : doc.resolve(a.signal);
    m.mark = a.mark;
    switch (a.kind) {
      case AssertionSpec::Kind::At:
        m.kind = MetricKind::ValueAt;
        m.at = a.t;
        c.p1.bind(*d, m, diag);
        break;
      case AssertionSpec::Kind::Always: {
        m.from = a.from;
        m.to = a.to;
        m.kind = MetricKind::Max;
        if (c.p1.bind(*d, m, diag)) {  // the same signal: one error is enough
          m.kind = MetricKind::Min;
          c.p2.bind(*d, m, diag);
        }
        break;
      }
      case AssertionSpec::Kind::Eventually:
        resolve_scalar(*d, doc.resolve(a.signal), a.mark, c.eventually_off, diag);
        break;
      case AssertionSpec::Kind::Settles:
        m.kind = MetricKind::SettlingTime;
        m.target = a.target;
        m.band = a.band;
        c.p1.bind(*d, m, diag);
        break;
      case AssertionSpec::Kind::MaxError:
        m.kind = MetricKind::MaxAbs;
        m.minus = doc.resolve(a.reference);
        m.from = a.from;
        c.p1.bind(*d, m, diag);
        break;
      case AssertionSpec::Kind::Metric: {
        bool found = false;
        for (const auto& mm : doc.metrics) found = found || mm.name == a.signal;
        if (!found) {
          std::vector<std::string> names;
          for (const auto& mm : doc.metrics) names.push_back(mm.name);
          diag.error(a.mark, "unknown metric '" + a.signal + "'; the diagram defines " + quoted_list(names, " and "));
        }
        break;
      }
    }
    checks.push_back(std::move(c));
  }
  if (diag.error_count() != before) return false;

  std::int64_t n = 1;
  std::string err;
  if (!whole_scans(duration, d->base_period(), kMaxRunScans, n, err)) {
    diag.error(tc.mark, "test case '" + tc.name + "': the duration " + err);
    return false;
  }
  if (n < 1 || tc.dry_run || dry_run) n = 1;
  auto t0 = std::chrono::steady_clock::now();
  auto arena = ex.arena();
  SimResult sr = run_virtual(ex, n, stim, [&](double t) {
    for (auto& p : metric_probes) p.sample(t, arena);
    for (auto& c : checks) {
      if (c.a->kind == AssertionSpec::Kind::Eventually) {
        if (!c.eventually_hit && t <= c.a->by + 1e-12) {
          double x = arena[static_cast<std::size_t>(c.eventually_off)];
          if ((!c.a->min || x >= *c.a->min) && (!c.a->max || x <= *c.a->max)) {
            c.eventually_hit = true;
            c.eventually_t = t;
          }
        }
        continue;
      }
      if (c.a->kind == AssertionSpec::Kind::Metric) continue;  // read from metric_probes at the end
      c.p1.sample(t, arena);
      if (c.a->kind == AssertionSpec::Kind::Always) c.p2.sample(t, arena);
    }
  });
  result.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.simulated = static_cast<double>(sr.scans) * d->base_period();
  if (sr.faulted) result.failures.push_back("fault: " + sr.fault);
  for (auto& c : checks) {
    const auto& a = *c.a;
    std::string fail;
    switch (a.kind) {
      case AssertionSpec::Kind::At: {
        double v = c.p1.value();
        if (std::isnan(v)) fail = "the run ended before t=" + num(a.t) + " s";
        else if (!(std::abs(v - a.value) <= a.tol)) fail = "found " + num(v);
        break;
      }
      case AssertionSpec::Kind::Always: {
        double hi = c.p1.value(), lo = c.p2.value();
        if (!c.p1.sampled()) fail = "no sample in the window";
        else if (a.max && !(hi <= *a.max)) fail = "maximum " + num(hi) + " > " + num(*a.max);
        else if (a.min && !(lo >= *a.min)) fail = "minimum " + num(lo) + " < " + num(*a.min);
        break;
      }
      case AssertionSpec::Kind::Eventually:
        if (!c.eventually_hit) fail = "never reached the band by t=" + num(a.by) + " s";
        break;
      case AssertionSpec::Kind::Settles: {
        double ts = c.p1.value();
        if (!(ts <= a.by)) fail = std::isinf(ts) ? "did not settle (outside the band at the end)" : "settled at t=" + num(ts) + " s";
        break;
      }
      case AssertionSpec::Kind::MaxError: {
        double e = c.p1.value();
        if (!(e <= a.max_error)) fail = "max error " + num(e);
        break;
      }
      case AssertionSpec::Kind::Metric: {
        double v = std::numeric_limits<double>::quiet_NaN();
        for (auto& p : metric_probes) if (p.spec().name == a.signal) v = p.value();
        // A metric without a value is null, as in `plcrt sim --metrics-json`.
        if ((a.min && !(v >= *a.min)) || (a.max && !(v <= *a.max)))
          fail = "metric " + a.signal + " = " + (std::isfinite(v) ? num(v) : std::string("null"));
        break;
      }
    }
    if (!fail.empty()) result.failures.push_back(a.mark.str() + ": expected " + a.describe() + "; " + fail);
  }
  result.passed = result.failures.empty();
  return true;
}

}  // namespace plcrt
