#pragma once
// Block parameters: each block type declares its parameters once (name, kind, SI unit, default,
// documentation, structural or tunable, bounds); the diagram's values are converted against that
// declaration into a ParamSet, reporting every problem, before the block's factory sees them.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/node.hpp"

namespace plcrt {

enum class ParamKind {
  Real,     // a number, with unit
  Int,      // an integer
  Bool,     // true / false
  String,   // free text (a file name, a label)
  Enum,     // one of `choices`
  Vector,   // list of numbers (each with unit), or a single number = vector of one
  Matrix,   // list of rows (lists of numbers); a vector is taken as one row; a number as 1x1
  Tree,     // structured data the block reads itself (a rule base, a network)
};
const char* param_kind_name(ParamKind k);

struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;  // row-major
  double operator()(int r, int c) const { return data[static_cast<std::size_t>(r * cols + c)]; }
};

// One converted value. The text, vector, matrix and tree of the kinds that have one share one
// slot (`payload`), because a diagram of 100,000 blocks holds several values a block: with a
// member for each, a value took 160 bytes, most of them empty containers.
struct ParamValue {
  ParamKind kind = ParamKind::Real;
  bool boolean = false;  // beside the kind: one word for both
  // Real and Int: one word for either (a value is of one kind; the other reads as unset).
  union {
    double real = 0.0;
    long long integer;
  };
  // String and Enum: the text; Vector: the numbers; Matrix; Tree (the source of every value, for marks).
  std::variant<std::monostate, std::string, std::vector<double>, Matrix, std::shared_ptr<const Node>> payload;
  SourceMark mark;
  std::string str() const;       // diagram syntax, SI units

  // Empty (a static empty value) when the value holds another kind.
  const std::string& text() const { return get_or_empty<std::string>(); }
  const std::vector<double>& vec() const { return get_or_empty<std::vector<double>>(); }
  const Matrix& mat() const { return get_or_empty<Matrix>(); }
  const std::shared_ptr<const Node>& tree() const { return get_or_empty<std::shared_ptr<const Node>>(); }
  // The slot as that kind (emplaced empty when it held another).
  std::vector<double>& vec_mut() { return slot<std::vector<double>>(); }
  Matrix& mat_mut() { return slot<Matrix>(); }

 private:
  template <class T>
  const T& get_or_empty() const {
    static const T empty{};
    const T* p = std::get_if<T>(&payload);
    return p ? *p : empty;
  }
  template <class T>
  T& slot() {
    if (T* p = std::get_if<T>(&payload)) return *p;
    return payload.emplace<T>();
  }
};

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Real;
  std::string unit = "1";       // SI unit of Real/Vector/Matrix values
  std::string doc;
  std::optional<std::string> default_text;  // in diagram syntax; absent = required
  bool tunable = false;         // may change while running (else structural)
  std::optional<double> min, max;           // inclusive bounds on Real/Int/each element
  bool min_exclusive = false;
  std::vector<std::string> choices;         // Enum

  // Builder-style setters keep block registration readable.
  ParamSpec& def(std::string t) { default_text = std::move(t); return *this; }
  ParamSpec& tune() { tunable = true; return *this; }
  ParamSpec& range(double lo, double hi) { min = lo; max = hi; return *this; }
  ParamSpec& at_least(double lo) { min = lo; return *this; }
  ParamSpec& above(double lo) { min = lo; min_exclusive = true; return *this; }
  ParamSpec& at_most(double hi) { max = hi; return *this; }
};

ParamSpec real_param(std::string name, std::string unit, std::string doc);
ParamSpec int_param(std::string name, std::string doc);
ParamSpec bool_param(std::string name, std::string doc);
ParamSpec string_param(std::string name, std::string doc);
ParamSpec enum_param(std::string name, std::vector<std::string> choices, std::string doc);
ParamSpec vector_param(std::string name, std::string unit, std::string doc);
ParamSpec matrix_param(std::string name, std::string unit, std::string doc);
ParamSpec tree_param(std::string name, std::string doc);

// A parameter's name, interned: every block of a type has the same few names, and a diagram may
// have 100,000 blocks, so each value refers to one shared copy (8 bytes) instead of holding its
// own std::string (32). Interned strings live as long as the process; interning takes a lock
// and may allocate, which only compiling does (never a scan).
class ParamName {
 public:
  explicit ParamName(const std::string& s);
  const std::string& str() const { return *p_; }
  operator const std::string&() const { return *p_; }  // NOLINT: reads as the name it is
  friend bool operator==(ParamName a, ParamName b) { return a.p_ == b.p_; }
  friend bool operator==(ParamName a, const std::string& b) { return *a.p_ == b; }

 private:
  const std::string* p_;
};

// The converted parameters of one block instance. Accessors assume the value exists with the
// declared kind (conversion guaranteed it); they never throw in a scan (they are not called there).
class ParamSet {
 public:
  using Values = std::vector<std::pair<ParamName, ParamValue>>;
  void put(const std::string& name, ParamValue v);
  bool has(const std::string& name) const { return find(name) != nullptr; }
  const ParamValue& get(const std::string& name) const;
  double real(const std::string& name) const { return get(name).real; }
  long long integer(const std::string& name) const { return get(name).integer; }
  bool boolean(const std::string& name) const { return get(name).boolean; }
  const std::string& text(const std::string& name) const { return get(name).text(); }
  const std::vector<double>& vec(const std::string& name) const { return get(name).vec(); }
  const Matrix& mat(const std::string& name) const { return get(name).mat(); }
  const Node& tree(const std::string& name) const { return *get(name).tree(); }
  const SourceMark& mark(const std::string& name) const { return get(name).mark; }
  // The directory of the diagram file, for blocks that load tables by relative path.
  std::string base_dir;
  // Sorted by name. A vector, not a std::map: a block has a handful of parameters and a
  // diagram may have 100,000 blocks, whose parameters are a quarter of its compiled memory; a
  // map added a separately allocated tree node (links, colour, allocator header) to each.
  const Values& values() const { return values_; }
  void reserve(std::size_t n) { values_.reserve(n); }

 private:
  const ParamValue* find(const std::string& name) const;
  Values values_;
};

// The defaults of parameter specs, converted once for all the blocks of one compile rather than
// parsed and converted again for each block that leaves them out (math.gain's `width` and
// `mode` in every gain of a chain). Only values that do not keep source marks are kept: a
// structured default (ParamKind::Tree) holds the block's mark in every node and is converted
// per block, and a default that fails to convert is reported per block as before.
class ParamDefaults {
 public:
  // The converted default of `spec` (its mark unset), or null when it is converted per block.
  const ParamValue* get(const ParamSpec& spec);

 private:
  std::unordered_map<const ParamSpec*, std::optional<ParamValue>> cache_;
};

// Converts one value node against its spec. Reports into `diag`; returns false on error.
bool convert_param(const ParamSpec& spec, const Node& value, ParamValue& out, Diagnostics& diag);

// Converts the given name -> node map against the specs: unknown names (with suggestion),
// missing required ones, kind and unit and bound errors, all reported. Defaults fill the rest.
// `where` names the block for messages ("block 'pid' (control.pid)").
// `defaults`: shared by the blocks of one compile (null: each default converted here).
bool build_params(const std::vector<ParamSpec>& specs, const std::vector<Node::Entry>& given,
                  const SourceMark& block_mark, const std::string& where, ParamSet& out,
                  Diagnostics& diag, ParamDefaults* defaults = nullptr);

}  // namespace plcrt
