// plcrt lqr: solves the LQR problem of matrices given as CSV files (seed 002 §2.2), with
// plcrt/blocks/math/riccati.hpp (SLICOT SB02OD) — the same code the lqr.gain block runs.
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/blocks/math/riccati.hpp"

namespace plcrt::cli {
namespace {


// One matrix row per line, values separated by commas, through the one CSV reader
// (plcrt/diagrams/yaml_reader.hpp): blank and '#' lines skipped, finite numbers only, a directory
// or binary file refused, every error at file:line:col. A matrix has no header line.
bool read_csv_matrix(const std::string& path, Eigen::MatrixXd& out, std::string& err) {
  Diagnostics diag;
  CsvTable t;
  auto file = std::make_shared<const std::string>(path);
  if (read_csv_table(path, t, diag)) {
    if (!t.header.empty())
      diag.error(SourceMark{file, t.header_line, 1}, "expected a matrix row of finite numbers, found '" + t.header.front() + "'");
    for (std::size_t r = 1; r < t.rows.size() && !diag.has_errors(); ++r)
      if (t.rows[r].size() != t.rows[0].size())
        diag.error(SourceMark{file, t.lines[r], 1}, fmt::format("row has {} values; expected {} like the first row (line {})",
                                                               t.rows[r].size(), t.rows[0].size(), t.lines[0]));
  }
  if (diag.has_errors()) {
    err = diag.str();
    if (!err.empty() && err.back() == '\n') err.pop_back();
    return false;
  }
  out.resize(static_cast<Eigen::Index>(t.rows.size()), static_cast<Eigen::Index>(t.rows[0].size()));
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    for (std::size_t c = 0; c < t.rows[r].size(); ++c)
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = t.rows[r][c];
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
  bool dt_given = false;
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
  if (args.dt_given && !(args.dt > 0 && std::isfinite(args.dt))) {
    env.err << fmt::format("error: --dt {} is not a sample time; expected a positive number of seconds (omit --dt "
                           "for the continuous problem)\n", args.dt);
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
  if (shape.empty() && args.dt_given) {
    dom = math::RiccatiDomain::Discrete;
    // exp(A dt) keeps a mode with eigenvalue l only while |Re l| dt stays inside the range of
    // doubles (e^-745 underflows, e^709 overflows). A sample time past that for every mode (a
    // stable A with --dt 1e300) leaves A_d = 0 and the DARE "solves" it with K = 0; a fast mode
    // that decays within one sample is legitimate, so only the slowest mode is judged.
    const Eigen::VectorXcd ev = math::eigenvalues(Ac);
    double slowest = std::numeric_limits<double>::infinity(), fastest_growth = 0;
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      const double re = ev(i).real();
      slowest = std::min(slowest, std::abs(re));
      fastest_growth = std::max(fastest_growth, re);
    }
    math::discretize_zoh(Ac, Bc, args.dt, p.A, p.B);
    if (!(slowest * args.dt <= 700) || !(fastest_growth * args.dt <= 700) || !p.A.allFinite() || !p.B.allFinite()) {
      env.err << fmt::format("{}: error: --dt {} s: exp(A dt) leaves the range of doubles (the slowest mode of A has "
                             "|Re l| = {:.3g} 1/s, the fastest growth {:.3g} 1/s; |Re l| dt must stay below 700), so "
                             "the sampled model has lost the dynamics; expected a sample time below {:.3g} s\n",
                             args.a, args.dt, slowest, fastest_growth,
                             700 / std::max(slowest, fastest_growth));
      env.exit_code = 2;
      return;
    }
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
    j["dt"] = args.dt_given ? nlohmann::json(args.dt) : nlohmann::json(nullptr);
    j["K"] = rows_json(sol.K);
    j["P"] = rows_json(sol.P);
    nlohmann::json ev = nlohmann::json::array();
    for (Eigen::Index i = 0; i < sol.closed_loop.size(); ++i)
      ev.push_back(nlohmann::json::array({sol.closed_loop(i).real(), sol.closed_loop(i).imag()}));
    j["eigenvalues"] = ev;
    j["residual"] = sol.residual;
    if (args.dt_given) {
      j["A_d"] = rows_json(p.A);
      j["B_d"] = rows_json(p.B);
    }
    env.out << j.dump(2) << "\n";
    return;
  }
  if (args.dt_given) {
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
  c->add_option("--dt", args->dt, "sample time [s]: discretise A, B by zero-order hold and solve the DARE")
      ->each([args](const std::string&) { args->dt_given = true; });
  c->add_flag("--json", args->json, "print JSON");
  c->callback([args, &env] { run_lqr(*args, env); });
}

}  // namespace plcrt::cli
