#pragma once
// YAML text -> plcrt::Node, strictly: duplicate keys are errors (yaml-cpp accepts them), every
// node keeps file:line:col, `{include: path}` splices another file (YAML, or CSV as a list of
// rows) relative to the including file, and hostile input (binary, huge, deeply nested, alias
// bombs, include cycles, directories, missing paths) is an error, never a crash or a hang.
#include <cstddef>
#include <string>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt {

struct ReadLimits {
  std::size_t max_file_bytes = 16u << 20;  // 16 MiB per file
  int max_depth = 256;                     // nesting of lists and mappings
  // Budgets of one whole read: the top file and everything it includes, after alias expansion.
  // An include "diamond" (each file including the next several times) or an alias bomb of long
  // strings grows exponentially per level; a budget per document cannot stop it, one for the
  // whole expansion does.
  std::size_t max_nodes = 2'000'000;       // nodes (lists, mappings, scalars)
  std::size_t max_bytes = 64u << 20;       // text of every scalar and key, plus every file read
  int max_include_depth = 16;
  std::size_t max_includes = 1000;         // files read by includes in one read (each time counts)
  // Where an include may point. Empty: below the directory of the file the read starts from,
  // or below a directory of PLCRT_INCLUDE_PATH (':'-separated); a path that leaves them
  // (`../../etc/passwd`, a symbolic link out of the tree) is refused. README "Includes".
  std::vector<std::string> include_roots;
  // Read text in the plain subset of YAML (block mappings, one-line values) without yaml-cpp's
  // scanner, to the same tree (yaml_reader.cpp, PlainReader); false: yaml-cpp reads every text,
  // as tests do to compare the two.
  bool plain_subset = true;
};

// The include roots of a read that starts at `path`: its directory and PLCRT_INCLUDE_PATH.
std::vector<std::string> default_include_roots(const std::string& path);

bool read_yaml_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim = {});
// Whether `text` is in the plain subset that is read without yaml-cpp's scanner (ReadLimits::
// plain_subset): for the tests that compare both readers, and to know what a measurement measured.
bool in_plain_subset(const std::string& text);
bool read_yaml_text(const std::string& text, const std::string& name, Node& out, Diagnostics& diag,
                    const ReadLimits& lim = {});
// A CSV file of numbers as a list of rows (a header line of non-numbers is skipped).
bool read_csv_file(const std::string& path, Node& out, Diagnostics& diag, const ReadLimits& lim = {},
                   const SourceMark& from = {});

// A CSV table of finite numbers, the one reader of every numeric CSV input (includes, `kin`,
// `nn train`). Blank lines and '#' lines are skipped. The first line is a header when none of its
// cells reads as a number ("x,y,z"); a cell that reads as a number but is not finite ("nan",
// "inf") makes the line data, and data must be finite, so a lone "nan,1,2" row is an error, not
// a header. Every bad cell is reported with file:line:col; an empty table is an error.
struct CsvTable {
  std::vector<std::string> header;      // empty when there is none
  int header_line = 0;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;               // the line of each row
  std::vector<std::vector<int>> cols;   // the column of each cell
};
bool read_csv_table(const std::string& path, CsvTable& out, Diagnostics& diag, const ReadLimits& lim = {},
                    const SourceMark& from = {});
bool parse_csv_table(const std::string& text, const std::string& name, CsvTable& out, Diagnostics& diag);

// Reads a whole file with the size, directory and binary checks; false with a diagnostic.
bool read_text_file(const std::string& path, std::string& out, Diagnostics& diag, const ReadLimits& lim = {},
                    const SourceMark& from = {});

}  // namespace plcrt
