// plcrt fuzzy eval | bench | surface: a thin layer over plcrt::fuzzy (blocks/fuzzy).
#include <unistd.h>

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
#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt::cli {
namespace fs = std::filesystem;

namespace {

std::string fmt(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// .fis / .fll (by extension) or a YAML file holding the tree schema of fis_io.hpp.
bool load(Env& env, const std::string& path, fuzzy::FisSpec& spec) {
  Diagnostics d;
  bool ok = false;
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    Node n;
    ok = read_yaml_file(path, n, d) && fuzzy::read_fis_tree(n, spec, d);
  } else if (ext == ".fis" || ext == ".fll") {
    ok = fuzzy::read_rule_base_file(path, spec, d);
  } else {
    d.error(SourceMark{std::make_shared<const std::string>(path), 0, 0},
            "unknown rule-base extension '" + ext + "'; expected .fis, .fll, .yaml or .yml");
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

fs::path tools_dir() {
  if (const char* e = std::getenv("PLCRT_TOOLS_DIR")) return e;
  return fs::path(__FILE__).parent_path().parent_path();  // tools/plcrt/cmd_fuzzy.cpp -> tools/
}

}  // namespace

void add_fuzzy_commands(CLI::App& app, Env& env) {
  auto* fz = app.add_subcommand("fuzzy", "Fuzzy rule bases (.fis, .fll, .yaml): evaluate, time, plot the surface");
  fz->require_subcommand(1);

  // eval
  {
    auto* c = fz->add_subcommand("eval", "Evaluate a rule base on CSV rows (inputs in file order); prints CSV outputs "
                                         "(MATLAB evalfis semantics; no rule fired = mid-range)");
    auto file = std::make_shared<std::string>();
    auto input = std::make_shared<std::string>();
    auto res = std::make_shared<int>(1001);
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml)")->required();
    c->add_option("--input,-i", *input, "CSV, one evaluation per row, optional header")->required();
    c->add_option("--resolution", *res, "samples for non-piecewise-linear outputs (101 = MATLAB)")->check(CLI::Range(3, 10000000));
    c->callback([&env, file, input, res] {
      fuzzy::FisSpec spec;
      if (!load(env, *file, spec)) return;
      std::ifstream in(*input);
      if (!in) {
        env.err << "error: cannot open input '" << *input << "'\n";
        env.exit_code = 2;
        return;
      }
      const fuzzy::Engine engine(spec, *res);
      const std::size_t n = spec.inputs.size();
      std::vector<double> x(n), y(spec.outputs.size()), work(engine.work_size());
      std::string line, out;
      int ln = 0, rows = 0, bad = 0;
      bool header = false;
      while (std::getline(in, line)) {
        ++ln;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const auto cells = split_csv(line);
        bool numeric = true;
        for (std::size_t k = 0; k < cells.size() && k < n; ++k) numeric = numeric && to_number(cells[k], x[k]);
        if (!numeric && rows == 0 && !header) {  // header: names (not checked against the file)
          header = true;
          for (std::size_t o = 0; o < spec.outputs.size(); ++o) out += (o ? "," : "") + spec.outputs[o].name;
          out += "\n";
          continue;
        }
        if (cells.size() != n || !numeric) {
          env.err << *input << ":" << ln << ": error: found '" << line << "'; expected " << n
                  << " numbers (inputs in file order: ";
          for (std::size_t k = 0; k < n; ++k) env.err << (k ? ", " : "") << spec.inputs[k].name;
          env.err << ")\n";
          ++bad;
          continue;
        }
        ++rows;
        engine.evaluate(x.data(), y.data(), work);
        for (std::size_t o = 0; o < y.size(); ++o) out += (o ? "," : "") + fmt(y[o]);
        out += "\n";
      }
      if (bad) {
        env.exit_code = 2;
        return;
      }
      env.out << out;
      env.exit_code = 0;
    });
  }

  // bench
  {
    auto* c = fz->add_subcommand("bench", "Time one evaluation of a rule base: prints 'N ns/eval'");
    auto file = std::make_shared<std::string>();
    auto seconds = std::make_shared<double>(0.3);
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml)")->required();
    c->add_option("--seconds", *seconds, "measuring time")->check(CLI::Range(0.001, 60.0));
    c->callback([&env, file, seconds] {
      fuzzy::FisSpec spec;
      if (!load(env, *file, spec)) return;
      const fuzzy::Engine engine(spec);
      const std::size_t n = spec.inputs.size();
      // 1024 random input vectors over the input ranges (seeded), cycled.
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
      std::snprintf(buf, sizeof buf, "%.1f ns/eval", ns);
      env.out << buf << (std::isfinite(sink) ? "" : " ") << "\n";
      env.exit_code = 0;
    });
  }

  // export
  {
    auto* c = fz->add_subcommand("export", "Write a rule base (.fis, .fll, .yaml) as a MATLAB .fis file");
    auto file = std::make_shared<std::string>();
    auto outp = std::make_shared<std::string>();
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml)")->required();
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
    c->add_option("file", *file, "rule base (.fis, .fll, .yaml) with two inputs")->required();
    c->add_option("-o,--output-file", *outp, "out.csv or out.png (PNG via python3 + matplotlib)")->required();
    c->add_option("--points", *points, "grid points per axis")->check(CLI::Range(2, 2001));
    c->add_option("--output", *output, "which output (1-based)")->check(CLI::Range(1, 32));
    c->callback([&env, file, outp, points, output] {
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
      const fuzzy::Engine engine(spec);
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
          csv << fmt(x[0]) << "," << fmt(x[1]) << "," << fmt(y[static_cast<std::size_t>(*output - 1)]) << "\n";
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
      const fs::path script = tools_dir() / "plot_surface.py";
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
