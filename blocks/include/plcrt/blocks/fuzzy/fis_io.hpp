#pragma once
// Reading and writing rule bases: MATLAB .fis (read and write), fuzzylite .fll (read), and the
// plcrt data-tree schema used inline in diagrams (read). Every reader reports every problem with
// file:line:col, what was found and what was expected, and returns false when the result is not
// usable; a successful read has passed validate().
//
// The tree schema (YAML in a diagram; see diagrams/examples/fuzzy/*.yaml):
//   name: pos                     # optional
//   type: mamdani                 # mamdani | sugeno
//   and: min                      # min | prod           (default min)
//   or: max                       # max | probor         (default max)
//   implication: min              # min | prod           (default min)
//   aggregation: max              # max | sum | probor   (default max)
//   defuzz: centroid              # centroid | bisector | mom | som | lom | wtaver | wtsum
//                                 #   (default centroid for mamdani, wtaver for sugeno)
//   inputs:                       # in order; each: range and terms (name: [mf, params...])
//     e:  {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
//   outputs:
//     u:  {range: [-1, 1], terms: {...}}
//   rules:                        # readable rules (fuzzylite syntax without hedges but 'not')
//     - if e is N and de is N then u is P with 0.5
//   table:                        # and/or a compact 2-D table (one or a list of tables)
//     rows: e                     # input whose terms label the rows (in term order)
//     cols: de                    # input whose terms label the columns
//     output: u
//     cells: [[P, P, Z], [P, Z, N], [Z, N, N]]   # '-' or '' = no rule for that cell
#include <string>

#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt::fuzzy {

bool read_fis_text(const std::string& text, const std::string& file_name, FisSpec& out, Diagnostics& d);
bool read_fll_text(const std::string& text, const std::string& file_name, FisSpec& out, Diagnostics& d);
bool read_fis_tree(const Node& tree, FisSpec& out, Diagnostics& d);
// Reads a .fis or .fll file (by extension). `from` is where the file was named (for messages).
bool read_rule_base_file(const std::string& path, FisSpec& out, Diagnostics& d, const SourceMark& from = {});

// MATLAB .fis text (Version 2.0 syntax). Numbers are written in their shortest exact form, so
// read_fis_text(write_fis(f)) == f.
std::string write_fis(const FisSpec& fis);

// Parses one readable rule ("if e is NB and de is not PS then u is PB with 0.5") against the
// variables of `fis` into MATLAB's numeric form. Reports at `mark`.
bool parse_rule_text(const std::string& text, const FisSpec& fis, const SourceMark& mark, Rule& out, Diagnostics& d);
// The readable form of a rule (inverse of parse_rule_text).
std::string rule_text(const Rule& r, const FisSpec& fis);

}  // namespace plcrt::fuzzy
