#include "plcrt/runtime/diagnostics.hpp"

#include <algorithm>
#include <atomic>
#include <sstream>

namespace plcrt {

std::string SourceMark::str() const {
  if (!file) return "<unknown>";
  if (line <= 0) return *file;
  return *file + ":" + std::to_string(line) + ":" + std::to_string(col > 0 ? col : 1);
}

std::string Diagnostic::str() const {
  const char* sev = severity == Severity::Error ? "error" : severity == Severity::Warning ? "warning" : "note";
  // Without a file the message names what it is about itself; "<unknown>: " would add nothing.
  if (!mark.file) return std::string(sev) + ": " + message;
  return mark.str() + ": " + sev + ": " + message;
}

namespace {

// Shortens every quoted name ('...') longer than kMaxEchoedName in a message: a 1 MB block name
// is shown by its first bytes and its length, not echoed in full, whatever message carries it.
std::string clip_quoted(std::string msg) {
  if (msg.size() <= kMaxEchoedName) return msg;
  std::string out;
  std::size_t i = 0;
  while (i < msg.size()) {
    const std::size_t q = msg.find('\'', i);
    if (q == std::string::npos) { out.append(msg, i, std::string::npos); break; }
    const std::size_t e = msg.find('\'', q + 1);
    if (e == std::string::npos) { out.append(msg, i, std::string::npos); break; }
    out.append(msg, i, q + 1 - i);
    const std::string inner = msg.substr(q + 1, e - q - 1);
    out += inner.size() > kMaxEchoedName ? clip_text(inner, kMaxEchoedName) : inner;
    out += '\'';
    i = e + 1;
  }
  // A message that is long for another reason (a long unquoted echo) is cut as a whole.
  return out.size() > 4 * kMaxEchoedName ? clip_text(out, 4 * kMaxEchoedName) : out;
}

}  // namespace

void Diagnostics::add(Severity s, const SourceMark& m, std::string msg) {
  if (s == Severity::Error) ++errors_;
  if (items_.size() >= cap_) {
    ++dropped_;
    return;
  }
  items_.push_back({s, m, clip_quoted(std::move(msg))});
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

namespace {

// Edit distance of a and b when it is at most `limit`, else limit + 1: only the band of width
// 2 limit + 1 around the diagonal is computed (Ukkonen 1985), so one comparison costs
// O(limit * |a|), not O(|a| |b|).
std::size_t bounded_edit_distance(const std::string& a, const std::string& b, std::size_t limit) {
  const std::size_t n = a.size(), m = b.size();
  if ((n > m ? n - m : m - n) > limit) return limit + 1;
  const std::size_t big = limit + 1;
  std::vector<std::size_t> prev(m + 1, big), cur(m + 1, big);
  for (std::size_t j = 0; j <= std::min(m, limit); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    const std::size_t lo = i > limit ? i - limit : 1;
    const std::size_t hi = std::min(m, i + limit);
    std::fill(cur.begin(), cur.end(), big);
    cur[0] = i <= limit ? i : big;
    std::size_t row_min = cur[0];
    for (std::size_t j = lo; j <= hi; ++j) {
      std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub, big});
      row_min = std::min(row_min, cur[j]);
    }
    if (row_min > limit) return big;
    std::swap(prev, cur);
  }
  return std::min(prev[m], big);
}

// Work left for suggestions in this process, in character comparisons. A file with 30,000
// misspelt names among 30,000 blocks would otherwise cost 10^9 comparisons; the budget lets the
// first few thousand errors carry a suggestion and the rest go without (the error stays).
std::atomic<long long> g_suggestion_budget{200'000'000};

}  // namespace

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  // A name longer than any sensible identifier gets no suggestion (and costs nothing).
  if (word.empty() || word.size() > kMaxSuggestedName) return std::string();
  // Close enough: at most a third of the word's length (at least 1, at most 3) edits away.
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::string best;
  std::size_t best_d = limit + 1;
  for (const auto& c : candidates) {
    if (c.size() > kMaxSuggestedName) continue;
    const long long cost = static_cast<long long>((2 * limit + 1) * (word.size() + 1));
    if (g_suggestion_budget.fetch_sub(cost, std::memory_order_relaxed) < cost) return std::string();
    std::size_t d = bounded_edit_distance(word, c, std::min(limit, best_d));
    if (d < best_d) { best_d = d; best = c; }
    if (best_d == 0) break;
  }
  return best_d <= limit ? best : std::string();
}

std::string clip_text(const std::string& text, std::size_t max) {
  if (text.size() <= max) return text;
  std::size_t keep = max;
  // Do not cut a UTF-8 sequence in two.
  while (keep > 0 && (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) --keep;
  return text.substr(0, keep) + "... (" + std::to_string(text.size()) + " bytes)";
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
