#include "output.hpp"

#include "common.hpp"

#include <algorithm>
#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace plcrt::cli {
namespace fs = std::filesystem;

std::string fmt_num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<int> column_offsets(const Diagram& d, const std::vector<std::string>& names) {
  std::vector<int> offs;
  for (const auto& n : names) {
    int s = -1, e = -1;
    std::string why;
    int off = -1;
    if (d.resolve_signal(n, s, e, why)) {
      const auto& si = d.signals()[static_cast<std::size_t>(s)];
      if (e >= 0 || si.size == 1) off = si.offset + std::max(e, 0);
    }
    offs.push_back(off);
  }
  return offs;
}

void make_parent(const std::string& path) {
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
}

bool write_file(Env& env, const std::string& path, const std::string& text) { return write_output(env, path, text); }

// Selected trace columns: (header, arena offset).
bool trace_columns(Env& env, const Diagram& d, const DiagramDoc& doc, const std::string& list, std::vector<std::pair<std::string, int>>& cols) {
  cols.clear();
  if (list.empty()) {
    for (const auto& s : d.signals()) {
      if (s.size == 1) cols.emplace_back(s.name, s.offset);
      else for (int i = 0; i < s.size; ++i) cols.emplace_back(s.name + "[" + std::to_string(i) + "]", s.offset + i);
    }
    return true;
  }
  std::stringstream ss(list);
  std::string item;
  bool ok = true;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    int sig, elem;
    std::string err;
    if (!d.resolve_signal(doc.resolve(item), sig, elem, err)) {
      env.err << "--signals: " << err << "\n";
      ok = false;
      continue;
    }
    const auto& s = d.signals()[static_cast<std::size_t>(sig)];
    if (elem >= 0) cols.emplace_back(s.name + "[" + std::to_string(elem) + "]", s.offset + elem);
    else if (s.size == 1) cols.emplace_back(s.name, s.offset);
    else for (int i = 0; i < s.size; ++i) cols.emplace_back(s.name + "[" + std::to_string(i) + "]", s.offset + i);
  }
  return ok;
}


}  // namespace plcrt::cli
