#pragma once
// The diagram file format (README "Diagram format"): YAML text -> DiagramSpec, with sub-diagrams
// flattened, `$param` substitution, includes resolved and every mark kept. Strict: unknown keys,
// wrong kinds and bad references are errors, all of a file reported in one run.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"
#include "plcrt/runtime/node.hpp"
#include "plcrt/runtime/probe.hpp"
#include "plcrt/runtime/registry.hpp"
#include "plcrt/runtime/spec.hpp"

namespace plcrt {

// One panel of the `plots:` section: signals drawn on one axis (a reference over its
// measurement), optionally in a display unit ("mm" for positions held in m).
struct PlotSpec {
  std::string name;
  SourceMark mark;
  std::vector<std::pair<std::string, SourceMark>> signals;  // as written (aliases resolved)
  std::string unit;                                        // display unit; empty = the signals' SI unit
  SourceMark unit_mark;
};

// A panel bound to a compiled diagram: trace column names, the SI unit of the panel and the
// factor from SI to the display unit.
struct BoundPlot {
  std::string name;
  std::vector<std::string> columns;  // "block.port" or "block.port[i]", as the trace names them
  std::string unit;                  // display unit ("" when none is known)
  double scale = 1.0;                // display value = scale * SI value
};

struct DiagramDoc {
  std::string path;
  std::string doc;                 // the diagram's `doc` text
  DiagramSpec spec;
  std::optional<double> duration;  // default simulation duration [s]
  std::vector<MetricSpec> metrics;
  // Subsystem outputs: "instance.output" (and "instance" for a single output) -> inner signal.
  std::map<std::string, std::string> aliases;
  std::vector<PlotSpec> plots;     // the `plots:` section, in file order
  // A signal reference as written by a user ("x.pos", "x.pos[1]") in terms of the flattened
  // diagram ("x/plant.y", "x/plant.y[1]").
  std::string resolve(const std::string& ref) const;
};

// Top-level keys of a diagram file, for the schema and messages.
const std::vector<std::string>& diagram_top_keys();
// Keys a block entry may hold besides its parameters.
const std::vector<std::string>& block_reserved_keys();

bool load_diagram(const std::string& path, const Registry& reg, DiagramDoc& out, Diagnostics& diag);
bool load_diagram_node(const Node& root, const std::string& path, const Registry& reg, DiagramDoc& out,
                       Diagnostics& diag);

// Applies `block.param=value` overrides (value in flow syntax, e.g. "2.5", "[1, 2]", "10 ms").
// `origin` names where they came from ("--set", a test case) for messages.
bool apply_overrides(DiagramSpec& spec, const std::vector<std::pair<std::string, Node>>& sets, Diagnostics& diag);
bool parse_override(const std::string& text, const SourceMark& m, std::pair<std::string, Node>& out,
                    Diagnostics& diag);

// Load + compile in one call: the diagram, or nullptr with every problem in diag.
std::unique_ptr<Diagram> build_diagram(const DiagramDoc& doc, const Registry& reg, const IoRegistry* io,
                                       Diagnostics& diag);

// Reports every key of `map` that is not in `allowed`, with a suggestion and the choices.
void check_keys(const Node& map, const std::vector<std::string>& allowed, const std::string& where, Diagnostics& diag);

// Reports a time window of `map` ('from', 'to') that starts before t = 0 or ends before it starts.
void check_window(const Node& map, double from, double to, const std::string& what, Diagnostics& diag);

// Resolves the `plots:` panels against a compiled diagram: every signal exists, the signals of
// one panel share one dimension (their ports' units), a display unit fits it. Reports at the
// panel's marks; returns false on error.
bool bind_plots(const DiagramDoc& doc, const Diagram& d, std::vector<BoundPlot>& out, Diagnostics& diag);

// Warns about metric windows that end exactly where a signal.step block steps (or at one of
// `extra_steps`, e.g. test stimuli): the end of a window is included, so the window then holds
// the first scan after the step. `step_blocks` false: only against `extra_steps`.
void lint_windows(const std::vector<MetricSpec>& metrics, const Diagram& d, const std::vector<double>& extra_steps,
                  Diagnostics& diag, bool step_blocks = true);

// A file that defines one subsystem (top level `blocks` with `inputs` and/or `outputs`, as
// included by `subsystems: {axis: {include: axis.yaml}}`) rather than a diagram.
bool is_subsystem_file(const Node& root);

struct SubsystemCheck {
  std::string name;                             // the file's stem
  std::size_t blocks = 0;                       // inner blocks
  std::vector<std::string> unchecked_params;    // parameters without a default
};

// Checks a subsystem file as a subsystem: its keys, its parameters and references, and its
// blocks compiled in one instance with the parameter defaults and every input driven by a
// scalar stub. What an instance decides is left to the instance: the width of an input (a size
// mismatch against a stub is not reported) and parameters without a default (blocks that use
// them are checked where the subsystem is instantiated; they are listed in `out`).
bool check_subsystem_file(const Node& root, const std::string& path, const Registry& reg, const IoRegistry* io,
                          SubsystemCheck& out, Diagnostics& diag);

// Reads a duration or other quantity node against an SI unit; reports into diag.
bool read_quantity(const Node& n, const std::string& unit, double& out, Diagnostics& diag, const std::string& what);

}  // namespace plcrt
