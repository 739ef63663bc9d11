// plcrt lqr: solves the LQR problem of matrices given as CSV files (seed 002 §2.2), with
// plcrt/blocks/math/riccati.hpp (SLICOT SB02OD) — the same code the lqr.gain block runs.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "plcrt/blocks/math/riccati.hpp"

namespace plcrt::cli {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// One matrix row per line, values separated by commas; blank lines and lines starting with '#'
// are skipped. Every error names file:line:col, what was found and what was expected.
bool read_csv_matrix(const std::string& path, Eigen::MatrixXd& out, std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = path + ": error: cannot read the file (" + std::string(std::strerror(errno)) + "); expected a CSV matrix";
    return false;
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0, first_line = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<double> row;
    std::size_t pos = 0;
    while (true) {
      const std::size_t comma = line.find(',', pos);
      const std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      const std::string v = trim(cell);
      const std::size_t col = pos + (cell.find_first_not_of(" \t") == std::string::npos ? 0 : cell.find_first_not_of(" \t")) + 1;
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d)) {
        err = fmt::format("{}:{}:{}: error: expected a finite number, found '{}'", path, lineno, col, v);
        return false;
      }
      row.push_back(d);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (!rows.empty() && row.size() != rows[0].size()) {
      err = fmt::format("{}:{}:1: error: row has {} values; expected {} like the first row (line {})", path, lineno,
                        row.size(), rows[0].size(), first_line);
      return false;
    }
    if (rows.empty()) first_line = lineno;
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    err = path + ":1:1: error: no matrix rows found; expected one matrix row per line, values separated by commas";
    return false;
  }
  out.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return true;
}

nlohmann::json rows_json(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    a.push_back(row);
  }
  return a;
}

void print_matrix(std::ostream& o, const std::string& name, const Eigen::MatrixXd& m) {
  o << name << " (" << m.rows() << "x" << m.cols() << ") =\n";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    o << " ";
    for (Eigen::Index c = 0; c < m.cols(); ++c) o << fmt::format(" {:>24.17g}", m(r, c));
    o << "\n";
  }
}

struct LqrArgs {
  std::string a, b, q, r, n;
  double dt = 0;
  bool json = false;
};

void run_lqr(const LqrArgs& args, Env& env) {
  math::LqrProblem p;
  std::string err;
  const std::pair<const std::string*, Eigen::MatrixXd*> files[] = {{&args.a, &p.A}, {&args.b, &p.B}, {&args.q, &p.Q}, {&args.r, &p.R}};
  bool ok = true;
  for (const auto& [path, m] : files) {
    if (!read_csv_matrix(*path, *m, err)) {
      env.err << err << "\n";
      ok = false;
    }
  }
  if (!args.n.empty() && !read_csv_matrix(args.n, p.N, err)) {
    env.err << err << "\n";
    ok = false;
  }
  if (args.dt < 0 || !std::isfinite(args.dt)) {
    env.err << fmt::format("error: --dt {} is not a sample time; expected a positive number of seconds\n", args.dt);
    ok = false;
  }
  if (!ok) {
    env.exit_code = 2;
    return;
  }
  const auto path_of = [&](const std::string& which) -> std::string {
    if (which == "A") return args.a;
    if (which == "B") return args.b;
    if (which == "Q") return args.q;
    if (which == "R") return args.r;
    if (which == "N") return args.n;
    return {};
  };
  // Shape errors first (ZOH needs A square and B with as many rows).
  auto shape = math::check_lqr_shape(p);
  math::RiccatiDomain dom = math::RiccatiDomain::Continuous;
  Eigen::MatrixXd Ac = p.A, Bc = p.B;
  if (shape.empty() && args.dt > 0) {
    dom = math::RiccatiDomain::Discrete;
    math::discretize_zoh(Ac, Bc, args.dt, p.A, p.B);
  }
  math::RiccatiSolution sol;
  std::vector<math::RiccatiIssue> issues = shape;
  if (issues.empty()) math::solve_lqr(p, dom, sol, issues);
  if (!issues.empty()) {
    for (const auto& is : issues) {
      const std::string f = path_of(is.matrix);
      env.err << (f.empty() ? std::string() : f + ": ") << "error: " << is.message << "\n";
    }
    env.exit_code = 2;
    return;
  }
  if (args.json) {
    nlohmann::json j;
    j["domain"] = dom == math::RiccatiDomain::Continuous ? "continuous" : "discrete";
    j["dt"] = args.dt > 0 ? nlohmann::json(args.dt) : nlohmann::json(nullptr);
    j["K"] = rows_json(sol.K);
    j["P"] = rows_json(sol.P);
    nlohmann::json ev = nlohmann::json::array();
    for (Eigen::Index i = 0; i < sol.closed_loop.size(); ++i)
      ev.push_back(nlohmann::json::array({sol.closed_loop(i).real(), sol.closed_loop(i).imag()}));
    j["eigenvalues"] = ev;
    j["residual"] = sol.residual;
    if (args.dt > 0) {
      j["A_d"] = rows_json(p.A);
      j["B_d"] = rows_json(p.B);
    }
    env.out << j.dump(2) << "\n";
    return;
  }
  if (args.dt > 0) {
    env.out << fmt::format("discrete: A, B discretised by zero-order hold over dt = {:.17g} s; DARE\n", args.dt);
    print_matrix(env.out, "A_d", p.A);
    print_matrix(env.out, "B_d", p.B);
  } else {
    env.out << "continuous: CARE\n";
  }
  print_matrix(env.out, "K", sol.K);
  print_matrix(env.out, "P", sol.P);
  env.out << "closed-loop eigenvalues of A - BK:\n";
  for (Eigen::Index i = 0; i < sol.closed_loop.size(); ++i) {
    const auto z = sol.closed_loop(i);
    env.out << fmt::format("  {:.17g} {} {:.17g}i", z.real(), z.imag() < 0 ? '-' : '+', std::abs(z.imag()));
    if (dom == math::RiccatiDomain::Discrete) env.out << fmt::format("  (|z| = {:.17g})", std::abs(z));
    env.out << "\n";
  }
  env.out << fmt::format("relative Riccati residual: {:.3g}\n", sol.residual);
}

}  // namespace

void add_lqr_commands(CLI::App& app, Env& env) {
  auto args = std::make_shared<LqrArgs>();
  CLI::App* c = app.add_subcommand(
      "lqr",
      "Solve the LQR problem (continuous CARE, or DARE after ZOH discretisation with --dt) for matrices in CSV files "
      "(one matrix row per line) and print K (u = -Kx), P and the closed-loop eigenvalues. With --json: an object "
      "{domain, dt, K, P, eigenvalues, residual[, A_d, B_d]}; K and P as arrays of rows, eigenvalues as [re, im] "
      "pairs. Exit 2 on bad input or a problem with no stabilizing solution (the cause is printed).");
  c->add_option("--A", args->a, "system matrix A (n x n), CSV")->required();
  c->add_option("--B", args->b, "input matrix B (n x m), CSV")->required();
  c->add_option("--Q", args->q, "state weight Q (n x n, symmetric PSD), CSV")->required();
  c->add_option("--R", args->r, "input weight R (m x m, symmetric PD), CSV")->required();
  c->add_option("--N", args->n, "cross weight N (n x m), CSV");
  c->add_option("--dt", args->dt, "sample time [s]: discretise A, B by zero-order hold and solve the DARE");
  c->add_flag("--json", args->json, "print JSON");
  c->callback([args, &env] { run_lqr(*args, env); });
}

}  // namespace plcrt::cli
