// JSON Schema (draft 2020-12) of the diagram format, generated from the registries so that an
// editor with a YAML language server validates and completes diagrams.
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "plcrt/runtime/probe.hpp"

namespace plcrt::cli {
namespace {

using json = nlohmann::ordered_json;

// A number, or a quantity string "<number> <unit>".
json quantity(const std::string& unit, const std::string& doc) {
  json q = {{"anyOf", json::array({{{"type", "number"}},
                                   {{"type", "string"}, {"pattern", "^\\s*[-+]?[0-9.]+([eE][-+]?[0-9]+)?\\s*\\S*.*$"}}})}};
  q["description"] = doc + (unit == "1" ? "" : " [" + unit + "]");
  return q;
}

json param_schema(const ParamSpec& p) {
  json s;
  switch (p.kind) {
    case ParamKind::Real: s = quantity(p.unit, p.doc); break;
    case ParamKind::Int: s = {{"type", "integer"}, {"description", p.doc}}; break;
    case ParamKind::Bool: s = {{"type", "boolean"}, {"description", p.doc}}; break;
    case ParamKind::String: s = {{"type", "string"}, {"description", p.doc}}; break;
    case ParamKind::Enum: s = {{"enum", p.choices}, {"description", p.doc}}; break;
    case ParamKind::Vector:
      s = {{"anyOf", json::array({quantity(p.unit, p.doc), {{"type", "array"}, {"items", quantity(p.unit, p.doc)}}})},
           {"description", p.doc}};
      break;
    case ParamKind::Matrix:
      s = {{"anyOf", json::array({quantity(p.unit, p.doc),
                                  {{"type", "array"}, {"items", {{"anyOf", json::array({quantity(p.unit, p.doc),
                                                                                      {{"type", "array"}, {"items", quantity(p.unit, p.doc)}}})}}}}})},
           {"description", p.doc}};
      break;
    case ParamKind::Tree: s = {{"description", p.doc}}; break;
  }
  if (p.default_text) s["default"] = *p.default_text;
  return s;
}

json signal_ref() { return {{"type", "string"}, {"pattern", "^[$A-Za-z_][A-Za-z0-9_/\\-]*(\\.[A-Za-z_][A-Za-z0-9_]*)?$"}}; }

json inputs_schema() {
  return {{"description", "inputs: a signal 'block.port', a list (positional), or a mapping port -> signal"},
          {"anyOf", json::array({signal_ref(), {{"type", "array"}, {"items", signal_ref()}},
                                 {{"type", "object"}, {"additionalProperties", signal_ref()}}})}};
}

json typed_entry(const std::string& type, const std::string& summary, const std::vector<ParamSpec>& params) {
  json props = {{"type", {{"const", type}, {"description", summary}}},
                {"in", inputs_schema()},
                {"task", {{"type", "string"}}},
                {"doc", {{"type", "string"}}}};
  json required = json::array({"type"});
  for (const auto& p : params) {
    props[p.name] = param_schema(p);
    if (!p.default_text) required.push_back(p.name);
  }
  return {{"if", {{"properties", {{"type", {{"const", type}}}}}, {"required", json::array({"type"})}}},
          {"then", {{"properties", props}, {"required", required}, {"additionalProperties", false}}}};
}

}  // namespace

std::string diagram_schema(const Registry& reg, const IoRegistry& io) {
  json block_rules = json::array();
  std::vector<std::string> types;
  for (const auto& n : reg.names()) {
    const auto& t = *reg.find(n);
    block_rules.push_back(typed_entry(t.name, t.summary, t.params));
    types.push_back(t.name);
  }
  json module_rules = json::array();
  std::vector<std::string> mtypes;
  for (const auto& n : io.names()) {
    const auto& t = *io.find(n);
    module_rules.push_back(typed_entry(t.name, t.summary, t.params));
    mtypes.push_back(t.name);
  }
  json block = {{"type", "object"},
                {"required", json::array({"type"})},
                {"properties", {{"type", {{"description", "a block type (`plcrt blocks`) or a subsystem defined in this file"},
                                          {"anyOf", json::array({{{"enum", types}}, {{"type", "string"}}})}}}}},
                {"allOf", block_rules}};
  json module = {{"type", "object"},
                 {"required", json::array({"type"})},
                 {"properties", {{"type", {{"enum", mtypes}}}}},
                 {"allOf", module_rules}};
  json metric_props = json::object();
  for (const auto& k : metric_kind_names()) metric_props[k] = signal_ref();
  metric_props["minus"] = signal_ref();
  for (const char* k : {"from", "to", "at"}) metric_props[k] = quantity("s", k);
  metric_props["target"] = {{"type", "number"}};
  metric_props["band"] = {{"type", "number"}, {"minimum", 0}};
  metric_props["doc"] = {{"type", "string"}};
  // A traced signal, with an optional element index (plots name elements, wiring does not).
  const json trace_ref = {{"type", "string"}, {"pattern", "^[A-Za-z_][A-Za-z0-9_/\\-]*(\\.[A-Za-z_][A-Za-z0-9_]*)?(\\[[0-9]+\\])?$"}};
  json schema = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "https://plcrt.invalid/schema/diagram.json"},
      {"title", "plcrt diagram"},
      {"description", "A plcrt block diagram (README: Diagram format). Generated by `plcrt schema` from the block registry."},
      {"type", "object"},
      {"required", json::array({"blocks"})},
      {"additionalProperties", false},
      {"$defs", {{"block", block}, {"module", module}}},
      {"properties",
       {{"plcrt", {{"const", 1}, {"description", "format version"}}},
        {"name", {{"type", "string"}}},
        {"doc", {{"type", "string"}}},
        {"period", quantity("s", "base scan period")},
        {"duration", quantity("s", "default simulation duration")},
        {"tasks",
         {{"type", "object"},
          {"additionalProperties",
           {{"oneOf",
             json::array({quantity("s", "task period, a multiple of the base period"),
                          {{"type", "object"},
                           {"additionalProperties", false},
                           {"required", json::array({"period"})},
                           {"properties",
                            {{"period", quantity("s", "task period, a multiple of the base period")},
                             {"thread", {{"type", "boolean"}, {"description", "run as a job on its own thread (deterministic transfer)"}}},
                             {"priority", {{"type", "integer"}, {"minimum", 1}, {"maximum", 99}, {"description", "its thread's SCHED_FIFO priority"}}},
                             {"cpu", {{"type", "integer"}, {"minimum", 0}, {"maximum", 4095}, {"description", "its thread's CPU"}}}}}}})}}}}},
        {"subsystems",
         {{"type", "object"},
          {"additionalProperties",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", json::array({"blocks"})},
            {"properties",
             {{"doc", {{"type", "string"}}},
              {"inputs", {{"type", "array"}, {"items", {{"type", "string"}}}}},
              {"outputs", {{"type", "object"}, {"additionalProperties", signal_ref()}}},
              {"params", {{"type", "object"}}},
              {"blocks", {{"type", "object"}, {"additionalProperties", {{"type", "object"}, {"required", json::array({"type"})}}}}}}}}}}},
        {"blocks", {{"type", "object"}, {"additionalProperties", {{"$ref", "#/$defs/block"}}}}},
        {"io", {{"type", "object"}, {"additionalProperties", {{"$ref", "#/$defs/module"}}}}},
        {"metrics", {{"type", "object"}, {"additionalProperties", {{"type", "object"}, {"properties", metric_props}, {"additionalProperties", false}}}}},
        // plots: panel -> [signals] or {signals, unit, doc} (README: Diagram format).
        {"plots",
         {{"type", "object"},
          {"additionalProperties",
           {{"anyOf", json::array({{{"type", "array"}, {"minItems", 1}, {"items", trace_ref}},
                                   {{"type", "object"},
                                    {"required", json::array({"signals"})},
                                    {"additionalProperties", false},
                                    {"properties",
                                     {{"signals", {{"type", "array"}, {"minItems", 1}, {"items", trace_ref}}},
                                      {"unit", {{"type", "string"}, {"description", "display unit, e.g. mm or bar"}}},
                                      {"doc", {{"type", "string"}}}}}}})}}}},
        // retain: block paths or fnmatch patterns (FNM_PATHNAME), or "all" (README: Retained state).
        {"retain",
         {{"anyOf", json::array({{{"type", "string"}, {"minLength", 1}},
                                 {{"type", "array"}, {"items", {{"type", "string"}, {"minLength", 1}}}}})}}}}}}};
  return schema.dump(2) + "\n";
}

}  // namespace plcrt::cli
