#pragma once
// Shared pieces of the core commands: loading a diagram with overrides, reporting diagnostics,
// and the generators (block reference, JSON Schema, Graphviz) that tests call directly.
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/runtime/diagram.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt::cli {

const IoRegistry& standard_io();

// Loads and compiles; prints diagnostics to env.err; nullptr on error (exit code 2 set).
std::unique_ptr<Diagram> load_and_compile(Env& env, const std::string& path, const std::vector<std::string>& sets,
                                          DiagramDoc& doc);
void print_diagnostics(Env& env, const Diagnostics& diag);

// Block reference from the registry: one type, or all; Markdown or plain text.
std::string block_reference(const Registry& reg, const std::string& type, bool markdown);
std::string module_reference(const IoRegistry& reg, const std::string& type, bool markdown);
// JSON Schema (draft 2020-12) of the diagram format.
std::string diagram_schema(const Registry& reg, const IoRegistry& io);
// Graphviz DOT of a compiled diagram. `show_params` names parameters whose values are drawn in
// the blocks: "kp" (every block that has one) or "ax1/pid.kp" (one block).
std::string diagram_dot(const Diagram& d, const std::vector<std::string>& show_params = {});
// True when `show` selects parameter `param` of block `block` (as diagram_dot reads it).
bool shows_param(const std::vector<std::string>& show, const std::string& block, const std::string& param);

}  // namespace plcrt::cli
