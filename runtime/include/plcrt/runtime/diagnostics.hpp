#pragma once
// Diagnostics collected at load and compile time. Everything that reads text or builds a diagram
// reports into a Diagnostics list and keeps going, so a user sees every problem of a file in one
// run; the CLI fails once at the end (exit code 2).
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace plcrt {

// Where a thing came from. `file` is shared so that thousands of marks of one file cost one string.
struct SourceMark {
  std::shared_ptr<const std::string> file;
  int line = 0;  // 1-based; 0 = unknown
  int col = 0;   // 1-based; 0 = unknown

  bool known() const { return file && line > 0; }
  std::string str() const;  // "file:line:col" (or "file" or "<unknown>")
};

enum class Severity { Error, Warning, Note };

struct Diagnostic {
  Severity severity = Severity::Error;
  SourceMark mark;
  std::string message;
  std::string str() const;  // "file:line:col: error: message"
};

class Diagnostics {
 public:
  explicit Diagnostics(std::size_t cap = 50) : cap_(cap) {}

  void error(const SourceMark& m, std::string msg) { add(Severity::Error, m, std::move(msg)); }
  void warning(const SourceMark& m, std::string msg) { add(Severity::Warning, m, std::move(msg)); }
  void note(const SourceMark& m, std::string msg) { add(Severity::Note, m, std::move(msg)); }
  void add(Severity s, const SourceMark& m, std::string msg);
  void append(const Diagnostics& other);

  bool has_errors() const { return errors_ > 0; }
  std::size_t error_count() const { return errors_; }
  // Kept diagnostics (at most `cap`); the rest are only counted.
  const std::vector<Diagnostic>& items() const { return items_; }
  std::size_t dropped() const { return dropped_; }
  // All kept diagnostics, one per line, then "... and N more errors" when the cap was hit.
  std::string str() const;

 private:
  std::size_t cap_;
  std::vector<Diagnostic> items_;
  std::size_t errors_ = 0;
  std::size_t dropped_ = 0;
};

// Names longer than this get no "did you mean" suggestion; quoted names longer than
// kMaxEchoedName are shortened in every diagnostic ("abc... (1048576 bytes)").
inline constexpr std::size_t kMaxSuggestedName = 256;
inline constexpr std::size_t kMaxEchoedName = 200;

// Closest candidate by edit distance, for "did you mean" suggestions; empty when nothing is close.
// Bounded work: a banded distance (at most 3 edits), no suggestion for names longer than
// kMaxSuggestedName, and a process-wide budget of comparisons after which suggestions stop.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);
// `text` cut to about `max` bytes (on a UTF-8 boundary) with its length appended when longer.
std::string clip_text(const std::string& text, std::size_t max);
// "'a', 'b' or 'c'"
std::string quoted_list(const std::vector<std::string>& items, const char* last_sep = " or ");

}  // namespace plcrt
