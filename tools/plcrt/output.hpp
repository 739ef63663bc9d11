#pragma once
// Output helpers shared by the commands that write numbers and files: the shortest text that
// reads back to the same double, trace column selection, and the atomic file write.
#include <string>
#include <utility>
#include <vector>

#include "env.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/runtime/diagram.hpp"

namespace plcrt::cli {

// Shortest text that reads back to the same double: traces are bit-exact across reruns.
std::string fmt_num(double v);
// The trace columns for a comma-separated signal list (empty = every signal): (header, arena
// offset). Prints the errors and returns false on a bad name.
bool trace_columns(Env& env, const Diagram& d, const DiagramDoc& doc, const std::string& list,
                   std::vector<std::pair<std::string, int>>& cols);
// The arena offset of each named column ("sig", "sig[i]") in `d`: -1 for a name `d` lacks or a
// signal of several elements named whole (after an online change, a column may be gone).
std::vector<int> column_offsets(const Diagram& d, const std::vector<std::string>& names);
// Creates the parent directory of an output file (out/run1/trace.csv) when it is missing.
void make_parent(const std::string& path);
// Writes `text` to `path` as OutputFile does (common.hpp): through a temporary and a rename for
// a regular file, in place for a device or FIFO. Prints the error, sets exit code 2.
bool write_file(Env& env, const std::string& path, const std::string& text);

}  // namespace plcrt::cli
