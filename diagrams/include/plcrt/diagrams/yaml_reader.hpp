#pragma once
// YAML text -> plcrt::Node, strictly: duplicate keys are errors (yaml-cpp accepts them), every
// node keeps file:line:col, `{include: path}` splices another file (YAML, or CSV as a list of
// rows) relative to the including file, and hostile input (binary, huge, deeply nested, alias
// bombs, include cycles, directories, missing paths) is an error, never a crash or a hang.
#include <cstddef>
#include <string>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt {

struct ReadLimits {
  std::size_t max_file_bytes = 16u << 20;  // 16 MiB per file
  int max_depth = 256;                     // nesting of lists and mappings
  std::size_t max_nodes = 2'000'000;       // after alias expansion, per document
  int max_include_depth = 16;
};

bool read_yaml_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim = {});
bool read_yaml_text(const std::string& text, const std::string& name, Node& out, Diagnostics& diag,
                    const ReadLimits& lim = {});
// A CSV file of numbers as a list of rows (a header line of non-numbers is skipped).
bool read_csv_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim = {});

// Reads a whole file with the size, directory and binary checks; false with a diagnostic.
bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, const ReadLimits& lim = {},
                    const SourceMark& from = {});

}  // namespace plcrt
