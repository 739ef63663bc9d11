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

struct DiagramDoc {
  std::string path;
  std::string doc;                 // the diagram's `doc` text
  DiagramSpec spec;
  std::optional<double> duration;  // default simulation duration [s]
  std::vector<MetricSpec> metrics;
  // Subsystem outputs: "instance.output" (and "instance" for a single output) -> inner signal.
  std::map<std::string, std::string> aliases;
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

// Reads a duration or other quantity node against an SI unit; reports into diag.
bool read_quantity(const Node& n, const std::string& unit, double& out, Diagnostics& diag, const std::string& what);

}  // namespace plcrt
