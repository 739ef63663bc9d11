#pragma once
// Diagram tests written as data (README "Diagram tests"): which diagram, parameter overrides,
// stimuli over time, a duration, and assertions over the run. `plcrt test` runs them.
#include <optional>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/io_module.hpp"
#include "plcrt/runtime/node.hpp"
#include "plcrt/runtime/registry.hpp"

namespace plcrt {

struct AssertionSpec {
  enum class Kind { At, Always, Eventually, Settles, MaxError, Metric };
  Kind kind = Kind::At;
  std::string signal;     // or the metric name for Metric
  std::string reference;  // MaxError: the reference signal
  double t = 0;           // At
  double value = 0, tol = 0;            // At
  std::optional<double> min, max;       // Always, Eventually, Metric
  double from = 0, to = 1e300;          // windows
  double by = 1e300;                    // Eventually, Settles: deadline
  double target = 0, band = 0;          // Settles
  double max_error = 0;                 // MaxError
  SourceMark mark;
  // Values written with a unit ("tol: 0.5 mm", "band: 2 %"), converted once the diagram is
  // compiled and the signal's unit is known: field name ("value", "tol", "min", "max",
  // "target", "band", "max_error") -> text and mark.
  struct Quantity {
    std::string field, text;
    SourceMark mark;
  };
  std::vector<Quantity> quantities;
  std::string describe() const;
};

struct StimulusSpec {
  std::string signal;
  bool linear = false;
  std::vector<std::pair<double, double>> points;
  SourceMark mark;
};

struct TestCaseSpec {
  std::string name;
  SourceMark mark;
  std::vector<std::pair<std::string, Node>> overrides;
  std::optional<double> duration;
  // `plcrt check`: everything is bound and the duration checked, then a single scan runs.
  bool dry_run = false;
  std::vector<StimulusSpec> stimuli;
  std::vector<AssertionSpec> asserts;
};

struct TestFileSpec {
  std::string path;
  std::string diagram;  // resolved path
  SourceMark diagram_mark;
  std::vector<TestCaseSpec> cases;
};

bool load_test_file(const std::string& path, TestFileSpec& out, Diagnostics& diag);

struct CaseResult {
  std::string name;
  bool passed = false;
  std::vector<std::string> failures;  // one line each
  double simulated = 0;               // [s]
  double wall = 0;                    // [s]
};

// Runs one case on a freshly loaded and compiled diagram. Bad input (an unknown signal, a
// diagram that does not compile) is reported in diag and returns false; a failed assertion is a
// result, not an error.
// `dry_run` (for `plcrt check`): compile, bind and convert everything, report what cannot hold
// within the case's duration, and simulate no scan.
bool run_test_case(const TestFileSpec& file, const TestCaseSpec& tc, const Registry& reg, const IoRegistry* io,
                   CaseResult& result, Diagnostics& diag, bool dry_run = false);

}  // namespace plcrt
