// plcrt fuzzy eval | bench | surface: a thin layer over plcrt::fuzzy (blocks/fuzzy).
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include <cstdio>
#include "cli.hpp"
#include "common.hpp"
#include "output.hpp"
#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/blocks/fuzzy/pid_gains.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt::cli {
namespace fs = std::filesystem;

namespace {

constexpr const char* kPidGains = "fuzzy.pid_gains";

// .fis / .fll (by extension), a YAML file holding the tree schema of fis_io.hpp, or the name
// 'fuzzy.pid_gains': the rule tables built into that block (seed 000 Tables 2-4).
bool load(Env& env, const std::string& path, fuzzy::FisSpec& spec) {
  Diagnostics d;
  bool ok = false;
  const std::string ext = fs::path(path).extension().string();
  if (path == kPidGains) {
    spec = fuzzy::pid_gain_fis();
    return true;
  }
  if (ext == ".yaml" || ext == ".yml") {
    Node n;
    ok = read_yaml_file(path, n, d) && fuzzy::read_fis_tree(n, spec, d);
  } else if (ext == ".fis" || ext == ".fll") {
    ok = fuzzy::read_rule_base_file(path, spec, d);
  } else {
    d.error(SourceMark{std::make_shared<const std::string>(path), 0, 0},
            "unknown rule-base extension '" + ext + "'; expected .fis, .fll, .yaml or .yml (or the name '" +
                std::string(kPidGains) + "' for that block's rule tables)");
  }
  if (!ok) {
    env.err << d.str();
    env.exit_code = 2;
  }
  return ok;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> v;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    v.push_back(b == std::string::npos ? std::string{} : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') v.emplace_back();
  return v;
}

bool to_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

// --defuzz-mode / --resolution -> the engine. auto: MATLAB's sampled answer for a .fis file (a
// file from MATLAB must give evalfis' numbers), the exact integrals for plcrt's own rule bases.
struct EngineChoice {
  std::string mode = "auto";
  int resolution = 0;
};
void add_engine_options(CLI::App* c, const std::shared_ptr<EngineChoice>& ch) {
  c->add_option("--defuzz-mode", ch->mode,
                "matlab (evalfis: the output range sampled), exact (continuous integrals), auto (matlab for a "
                ".fis file, exact otherwise)")
      ->check(CLI::IsMember({"auto", "matlab", "exact"}));
  c->add_option("--resolution", ch->resolution, "samples of the output range (default 101 in matlab mode = evalfis, "
                                                "1001 where exact mode samples)")
      ->check(CLI::Range(3, 10000000));
}
fuzzy::Engine make_engine(const fuzzy::FisSpec& spec, const std::string& file, const EngineChoice& ch) {
  const bool matlab = ch.mode == "matlab" || (ch.mode == "auto" && fs::path(file).extension() == ".fis");
  const int res = ch.resolution != 0 ? ch.resolution : matlab ? fuzzy::Engine::kMatlabSamples : 1001;
  return fuzzy::Engine(spec, res, matlab ? fuzzy::Engine::Mode::Matlab : fuzzy::Engine::Mode::Exact);
}

}  // namespace

void add_fuzzy_commands(CLI::App& app, Env& env) {
  auto* fz = app.add_subcommand("fuzzy", "Fuzzy rule bases (.fis, .fll, .yaml): evaluate, time, plot the surface");
  fz->require_subcommand(1);

  // eval
  {
    auto* c = fz->add_subcommand("eval", "Evaluate a rule base on CSV rows; prints CSV outputs (MATLAB evalfis "
                                         "semantics; no rule fired = mid-range)");
    auto file = std::make_shared<std::string>();
    auto input = std::make_shared<std::string>();
    auto ch = std::make_shared<EngineChoice>();
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml, or fuzzy.pid_gains)")->required();
    c->add_option("--input,-i", *input,
                  "CSV, one evaluation per row; a header row names the inputs (columns matched by name, extra "
                  "columns ignored), without one the columns are the inputs in file order")
        ->required();
    add_engine_options(c, ch);
    c->callback([&env, file, input, ch] {
      fuzzy::FisSpec spec;
      if (!load(env, *file, spec)) return;
      std::error_code ec;
      if (fs::is_directory(*input, ec)) {
        env.err << "error: input '" << *input << "' is a directory; expected a CSV file\n";
        env.exit_code = 2;
        return;
      }
      std::ifstream in(*input);
      if (!in) {
        env.err << "error: cannot open input '" << *input << "'\n";
        env.exit_code = 2;
        return;
      }
      const fuzzy::Engine engine = make_engine(spec, *file, *ch);
      const std::size_t n = spec.inputs.size();
      std::vector<double> x(n), y(spec.outputs.size()), work(engine.work_size());
      std::vector<std::size_t> col(n);  // CSV column of each input
      for (std::size_t k = 0; k < n; ++k) col[k] = k;
      std::size_t ncols = n;
      std::string line, out;
      int ln = 0, rows = 0, bad = 0;
      bool first = true;
      // evalfis warns once per input that leaves its range (and evaluates anyway): so do we, with
      // the first row and the count.
      std::vector<int> outside(n, 0), first_outside(n, 0);
      auto header_out = [&] {
        for (std::size_t o = 0; o < spec.outputs.size(); ++o) out += (o ? "," : "") + spec.outputs[o].name;
        out += "\n";
      };
      while (std::getline(in, line)) {
        ++ln;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const auto cells = split_csv(line);
        if (first) {
          first = false;
          // A header: any cell that is not a number (a value like 'nan' in the first row is a
          // number, refused below, not a name).
          bool names = false;
          for (const auto& cell : cells) {
            double v = 0;
            names = names || !to_number(cell, v);
          }
          if (names) {
            ncols = cells.size();
            bool ok = true;
            for (std::size_t k = 0; k < n; ++k) {
              const auto it = std::find(cells.begin(), cells.end(), spec.inputs[k].name);
              if (it == cells.end()) {
                env.err << *input << ":" << ln << ": error: header has no column '" << spec.inputs[k].name
                        << "'; expected the input names of '" << *file << "': ";
                for (std::size_t j = 0; j < n; ++j) env.err << (j ? ", " : "") << "'" << spec.inputs[j].name << "'";
                env.err << " (found: " << line << ")\n";
                ok = false;
                continue;
              }
              if (std::find(it + 1, cells.end(), spec.inputs[k].name) != cells.end()) {
                env.err << *input << ":" << ln << ": error: header names column '" << spec.inputs[k].name
                        << "' twice\n";
                ok = false;
              }
              col[k] = static_cast<std::size_t>(it - cells.begin());
            }
            if (!ok) {
              env.exit_code = 2;
              return;
            }
            header_out();
            continue;
          }
        }
        bool numeric = cells.size() == ncols;
        for (std::size_t k = 0; k < n && numeric; ++k) numeric = to_number(cells[col[k]], x[k]) && std::isfinite(x[k]);
        if (!numeric) {
          env.err << *input << ":" << ln << ": error: found '" << line << "'; expected " << ncols
                  << " finite numbers (inputs: ";
          for (std::size_t k = 0; k < n; ++k) env.err << (k ? ", " : "") << spec.inputs[k].name;
          env.err << ")\n";
          ++bad;
          continue;
        }
        ++rows;
        for (std::size_t k = 0; k < n; ++k)
          if (x[k] < spec.inputs[k].lo || x[k] > spec.inputs[k].hi)
            if (outside[k]++ == 0) first_outside[k] = ln;
        engine.evaluate(x.data(), y.data(), work);
        for (std::size_t o = 0; o < y.size(); ++o) out += (o ? "," : "") + fmt_num(y[o]);
        out += "\n";
      }
      if (bad) {
        env.exit_code = 2;
        return;
      }
      for (std::size_t k = 0; k < n; ++k)
        if (outside[k])
          env.err << *input << ":" << first_outside[k] << ": warning: input '" << spec.inputs[k].name
                  << "' outside its range [" << fmt_num(spec.inputs[k].lo) << ", " << fmt_num(spec.inputs[k].hi) << "] in "
                  << outside[k] << " row(s); evaluated as given (not clamped), as evalfis does\n";
      env.out << out;
      env.exit_code = 0;
    });
  }

  // bench
  {
    auto* c = fz->add_subcommand("bench", "Time one evaluation of a rule base: prints 'N ns/eval'; without a file, "
                                          "the two reference bases (seed 000 dKp, seed 002 position controller)");
    auto file = std::make_shared<std::string>();
    auto seconds = std::make_shared<double>(0.3);
    auto ch = std::make_shared<EngineChoice>();
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml, or fuzzy.pid_gains)");
    c->add_option("--seconds", *seconds, "measuring time")->check(CLI::Range(0.001, 60.0));
    add_engine_options(c, ch);
    c->callback([&env, file, seconds, ch] {
      // 1024 random input vectors over the input ranges (seeded), cycled.
      auto time_one = [&](const fuzzy::FisSpec& spec, const fuzzy::Engine& engine) {
        const std::size_t n = spec.inputs.size();
        std::mt19937 rng(1);
        std::vector<double> xs(1024 * n), y(spec.outputs.size()), work(engine.work_size());
        for (std::size_t k = 0; k < 1024; ++k)
          for (std::size_t i = 0; i < n; ++i)
            xs[k * n + i] = std::uniform_real_distribution<double>(spec.inputs[i].lo, spec.inputs[i].hi)(rng);
        using clk = std::chrono::steady_clock;
        double sink = 0.0;
        long long evals = 0;
        const auto t0 = clk::now();
        auto t1 = t0;
        do {
          for (std::size_t k = 0; k < 1024; ++k) {
            engine.evaluate(&xs[k * n], y.data(), work);
            sink += y[0];
          }
          evals += 1024;
          t1 = clk::now();
        } while (std::chrono::duration<double>(t1 - t0).count() < *seconds);
        const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(evals);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.1f ns/eval", std::isfinite(sink) ? ns : ns);
        return std::string(buf);
      };
      if (!file->empty()) {
        fuzzy::FisSpec spec;
        if (!load(env, *file, spec)) return;
        env.out << time_one(spec, make_engine(spec, *file, *ch)) << "\n";
        env.exit_code = 0;
        return;
      }
      // The reference bases of the Performance section: seed 000's dKp table alone (one output)
      // and seed 002's position controller, in the mode the diagrams use (exact: the rod-less
      // stage diagram asks for it) and, unless a mode was chosen, also as a .fis file is
      // evaluated by default (matlab, evalfis' 101 samples).
      fuzzy::FisSpec dkp = fuzzy::pid_gain_fis();
      dkp.outputs.resize(1);
      for (auto& r : dkp.rules) r.cons.resize(1);
      std::string seed002 = (fs::path(tools_dir()).parent_path() / "diagrams/examples/fuzzy/seed002_position.fis").string();
      std::error_code ec;
      if (!fs::exists(seed002, ec)) seed002 = "diagrams/examples/fuzzy/seed002_position.fis";  // from the source tree
      fuzzy::FisSpec pos;
      if (!load(env, seed002, pos)) return;
      const auto e1 = make_engine(dkp, "", *ch);
      const auto e2 = make_engine(pos, ch->mode == "auto" ? "" : seed002, *ch);
      auto mode = [](const fuzzy::Engine& e) {
        return e.mode() == fuzzy::Engine::Mode::Matlab ? "matlab, " + std::to_string(e.resolution()) + " samples"
                                                       : std::string(e.exact(0) ? "exact" : "exact mode, sampled at " +
                                                                                                 std::to_string(e.resolution()));
      };
      env.out << "seed 000 dKp (49 rules, trimf; " << mode(e1) << "): " << time_one(dkp, e1) << "\n";
      env.out << "seed 002 position (49 rules, zmf/pimf/smf; " << mode(e2) << "): " << time_one(pos, e2) << "\n";
      if (ch->mode == "auto") {
        const auto e3 = make_engine(pos, seed002, *ch);
        env.out << "seed 002 position (49 rules, zmf/pimf/smf; " << mode(e3) << "): " << time_one(pos, e3) << "\n";
      }
      env.exit_code = 0;
    });
  }

  // export
  {
    auto* c = fz->add_subcommand("export", "Write a rule base (.fis, .fll, .yaml) as a MATLAB .fis file");
    auto file = std::make_shared<std::string>();
    auto outp = std::make_shared<std::string>();
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml, or fuzzy.pid_gains for that block's tables)")->required();
    c->add_option("-o,--output-file", *outp, "out.fis (default: stdout)");
    c->callback([&env, file, outp] {
      fuzzy::FisSpec spec;
      if (!load(env, *file, spec)) return;
      const std::string text = fuzzy::write_fis(spec);
      if (outp->empty()) {
        env.out << text;
        return;
      }
      // Write beside the target, then rename: an interrupted export never leaves half a file.
      const std::string tmp = *outp + ".tmp";
      {
        std::ofstream o(tmp, std::ios::binary);
        o << text;
        if (!o.flush()) {
          env.err << "error: cannot write '" << *outp << "'\n";
          env.exit_code = 2;
          return;
        }
      }
      if (std::rename(tmp.c_str(), outp->c_str()) != 0) {
        env.err << "error: cannot write '" << *outp << "'\n";
        std::remove(tmp.c_str());
        env.exit_code = 2;
      }
    });
  }

  // surface
  {
    auto* c = fz->add_subcommand("surface", "Control surface of a two-input system (seed 002 Fig. 14) as CSV or PNG");
    auto file = std::make_shared<std::string>();
    auto outp = std::make_shared<std::string>();
    auto points = std::make_shared<int>(41);
    auto output = std::make_shared<int>(1);
    auto ch = std::make_shared<EngineChoice>();
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml, or fuzzy.pid_gains) with two inputs")->required();
    add_engine_options(c, ch);
    c->add_option("-o,--output-file", *outp, "out.csv or out.png (PNG via python3 + matplotlib)")->required();
    c->add_option("--points", *points, "grid points per axis")->check(CLI::Range(2, 2001));
    c->add_option("--output", *output, "which output (1-based)")->check(CLI::Range(1, 32));
    c->callback([&env, file, outp, points, output, ch] {
      fuzzy::FisSpec spec;
      if (!load(env, *file, spec)) return;
      if (spec.inputs.size() != 2) {
        env.err << "error: '" << *file << "' has " << spec.inputs.size()
                << " inputs; a surface needs a system with exactly two\n";
        env.exit_code = 2;
        return;
      }
      if (*output > static_cast<int>(spec.outputs.size())) {
        env.err << "error: --output " << *output << "; the system has " << spec.outputs.size() << " outputs\n";
        env.exit_code = 2;
        return;
      }
      const std::string ext = fs::path(*outp).extension().string();
      if (ext != ".csv" && ext != ".png") {
        env.err << "error: output '" << *outp << "'; expected a .csv or .png file name\n";
        env.exit_code = 2;
        return;
      }
      const fuzzy::Engine engine = make_engine(spec, *file, *ch);
      const auto& a = spec.inputs[0];
      const auto& b = spec.inputs[1];
      const auto& o = spec.outputs[static_cast<std::size_t>(*output - 1)];
      std::ostringstream csv;
      csv << a.name << "," << b.name << "," << o.name << "\n";
      std::vector<double> x(2), y(spec.outputs.size()), work(engine.work_size());
      const int n = *points;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          x[0] = a.lo + (a.hi - a.lo) * i / (n - 1);
          x[1] = b.lo + (b.hi - b.lo) * j / (n - 1);
          engine.evaluate(x.data(), y.data(), work);
          csv << fmt_num(x[0]) << "," << fmt_num(x[1]) << "," << fmt_num(y[static_cast<std::size_t>(*output - 1)]) << "\n";
        }
      auto write = [&](const fs::path& p) {
        std::ofstream f(p, std::ios::binary);
        f << csv.str();
        return static_cast<bool>(f.flush());
      };
      if (ext == ".csv") {
        if (!write(*outp)) {
          env.err << "error: cannot write '" << *outp << "'\n";
          env.exit_code = 2;
          return;
        }
        env.exit_code = 0;
        return;
      }
      const char* py_env = std::getenv("PLCRT_PYTHON");
      const std::string py = py_env ? py_env : "/usr/bin/python3";
      const fs::path script = fs::path(tools_dir()) / "plot_surface.py";
      if (std::system(("'" + py + "' -c 'import matplotlib' >/dev/null 2>&1").c_str()) != 0) {
        env.err << "error: PNG output needs " << py << " with matplotlib (Debian: python3-matplotlib), "
                   "which was not found; write a .csv instead\n";
        env.exit_code = 2;
        return;
      }
      if (!fs::exists(script)) {
        env.err << "error: plotting script '" << script.string() << "' not found (set PLCRT_TOOLS_DIR)\n";
        env.exit_code = 2;
        return;
      }
      const fs::path tmp = fs::temp_directory_path() / ("plcrt_surface_" + std::to_string(getpid()) + ".csv");
      if (!write(tmp)) {
        env.err << "error: cannot write '" << tmp.string() << "'\n";
        env.exit_code = 2;
        return;
      }
      const std::string cmd = "'" + py + "' '" + script.string() + "' '" + tmp.string() + "' '" + *outp + "' '" +
                              spec.name + "' 2>&1";
      const int rc = std::system(cmd.c_str());
      std::error_code ec;
      fs::remove(tmp, ec);
      if (rc != 0) {
        env.err << "error: plotting failed (" << script.string() << " exit status " << rc << ")\n";
        env.exit_code = 2;
        return;
      }
      env.exit_code = 0;
    });
  }
}

}  // namespace plcrt::cli
