#include "plcrt/runtime/diagnostics.hpp"

#include <algorithm>
#include <sstream>

namespace plcrt {

std::string SourceMark::str() const {
  if (!file) return "<unknown>";
  if (line <= 0) return *file;
  return *file + ":" + std::to_string(line) + ":" + std::to_string(col > 0 ? col : 1);
}

std::string Diagnostic::str() const {
  const char* sev = severity == Severity::Error ? "error" : severity == Severity::Warning ? "warning" : "note";
  return mark.str() + ": " + sev + ": " + message;
}

void Diagnostics::add(Severity s, const SourceMark& m, std::string msg) {
  if (s == Severity::Error) ++errors_;
  if (items_.size() >= cap_) {
    ++dropped_;
    return;
  }
  items_.push_back({s, m, std::move(msg)});
}

void Diagnostics::append(const Diagnostics& other) {
  for (const auto& d : other.items_) add(d.severity, d.mark, d.message);
  // Errors the other list only counted still count here.
  std::size_t other_dropped_errors = other.errors_;
  for (const auto& d : other.items_) if (d.severity == Severity::Error) --other_dropped_errors;
  errors_ += other_dropped_errors;
  dropped_ += other.dropped_;
}

std::string Diagnostics::str() const {
  std::ostringstream os;
  for (const auto& d : items_) os << d.str() << "\n";
  if (dropped_ > 0) os << "... and " << dropped_ << " more diagnostics (showing the first " << cap_ << ")\n";
  return os.str();
}

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(word, c);
    if (d < best_d) { best_d = d; best = c; }
  }
  // Close enough: at most a third of the word's length (at least 1, at most 3) edits away.
  std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  return best_d <= limit ? best : std::string();
}

std::string quoted_list(const std::vector<std::string>& items, const char* last_sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? last_sep : ", ";
    out += "'" + items[i] + "'";
  }
  return out.empty() ? "(none)" : out;
}

}  // namespace plcrt
