// plcrt kin ik|fk|jacobian|workspace: the linear delta robot kinematics of seed 000 §3 on the
// command line (plcrt/blocks/math/delta_kinematics.hpp, the code the kin.* blocks run).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "cli.hpp"
#include "common.hpp"
#include "plcrt/blocks/math/delta_kinematics.hpp"
#include "plcrt/blocks/math/trajectory.hpp"  // splitmix64
#include "plcrt/diagrams/yaml_reader.hpp"

namespace plcrt::cli {
namespace {

using math::Vec3;

struct KinArgs {
  double r = 0.060, l = 0.670, qmin = 0.065, qmax = 0.500;
  std::string input, output;
  std::vector<double> values;
  long long samples = 100000;
  unsigned long long seed = 1;
};

// Points as CSV, three numbers per row, through the one CSV reader (plcrt/diagrams/yaml_reader.hpp):
// a directory, a binary file, a non-finite cell and an empty file are errors with file:line:col.
bool read_points(const std::string& path, std::vector<Vec3>& pts, std::vector<int>& lines, std::string& err) {
  Diagnostics diag;
  CsvTable t;
  if (read_csv_table(path, t, diag)) {
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      if (t.rows[i].size() != 3) {
        diag.error(SourceMark{std::make_shared<const std::string>(path), t.lines[i], 1},
                   "row has " + std::to_string(t.rows[i].size()) + " values; expected 3");
        break;
      }
      pts.push_back({t.rows[i][0], t.rows[i][1], t.rows[i][2]});
      lines.push_back(t.lines[i]);
    }
  }
  if (!diag.has_errors()) return true;
  err = diag.str();
  if (!err.empty() && err.back() == '\n') err.pop_back();
  return false;
}

bool geometry(const KinArgs& a, math::DeltaGeometry& g, Env& env) {
  g = {a.r, a.l, a.qmin, a.qmax};
  bool ok = true;
  auto bad = [&](const std::string& m) {
    env.err << "error: " << m << "\n";
    ok = false;
  };
  if (!(g.r > 0) || !std::isfinite(g.r)) bad(fmt::format("--r {} is not a length; expected a positive number of metres", g.r));
  if (!(g.l > 0) || !std::isfinite(g.l)) bad(fmt::format("--l {} is not a length; expected a positive number of metres", g.l));
  if (!(g.q_min >= 0) || !std::isfinite(g.q_min)) bad(fmt::format("--qmin {}; expected a finite number of metres >= 0", g.q_min));
  if (!std::isfinite(g.q_max)) bad(fmt::format("--qmax {}; expected a finite number of metres", g.q_max));
  else if (!(g.q_max > g.q_min)) bad(fmt::format("--qmax {} is not above --qmin {}; expected qmin < qmax", g.q_max, g.q_min));
  return ok;
}

enum class Op { Ik, Fk, Jacobian };

void run_op(Op op, const KinArgs& a, Env& env) {
  math::DeltaGeometry g;
  if (!geometry(a, g, env)) {
    env.exit_code = 2;
    return;
  }
  std::vector<Vec3> pts;
  std::vector<int> lines;
  std::string err;
  if (!a.input.empty()) {
    if (!a.values.empty()) {
      env.err << "error: give either --input FILE.csv or three numbers, not both\n";
      env.exit_code = 2;
      return;
    }
    if (!read_points(a.input, pts, lines, err)) {
      env.err << err << "\n";
      env.exit_code = 2;
      return;
    }
  } else {
    if (a.values.size() != 3) {
      env.err << fmt::format("error: found {} coordinates; expected three numbers ({}) or --input FILE.csv\n",
                             a.values.size(), op == Op::Fk ? "Q1 Q2 Q3" : "X Y Z");
      env.exit_code = 2;
      return;
    }
    for (double v : a.values) {
      if (!std::isfinite(v)) {
        env.err << fmt::format("error: coordinate {} is not a finite number; expected three finite numbers ({})\n", v,
                               op == Op::Fk ? "Q1 Q2 Q3 in metres" : "X Y Z in metres");
        env.exit_code = 2;
        return;
      }
    }
    pts.push_back({a.values[0], a.values[1], a.values[2]});
  }
  std::vector<std::string> rows;
  bool ok = true;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3& in = pts[i];
    const std::string where =
        a.input.empty() ? std::string("point") : fmt::format("{}:{}: point {}", a.input, lines[i], i + 1);
    const std::string coords = fmt::format("({:.9g}, {:.9g}, {:.9g})", in[0], in[1], in[2]);
    Vec3 out;
    math::KinResult res;
    if (op == Op::Fk) {
      res = math::delta_fk(g, in, out);
      if (res != math::KinResult::Ok) {
        env.err << fmt::format("{}: error: {} q = {} m: {}; expected {} <= q_i <= {} m and a pose below the base\n",
                               where.empty() ? "point" : where, "joint position", coords, math::kin_result_text(res),
                               g.q_min, g.q_max);
        ok = false;
        continue;
      }
      rows.push_back(fmt::format("{:.17g},{:.17g},{:.17g}", out[0], out[1], out[2]));
      continue;
    }
    res = math::delta_ik(g, in, out);
    if (res != math::KinResult::Ok) {
      env.err << fmt::format("{}: error: point p = {} m: {}; expected a point the arms (l = {} m) reach with {} <= "
                             "q_i <= {} m\n",
                             where, coords, math::kin_result_text(res), g.l, g.q_min, g.q_max);
      ok = false;
      continue;
    }
    if (op == Op::Ik) {
      rows.push_back(fmt::format("{:.17g},{:.17g},{:.17g}", out[0], out[1], out[2]));
      continue;
    }
    math::Mat3 J;
    res = math::delta_jacobian(g, in, out, J);
    if (res != math::KinResult::Ok) {
      env.err << fmt::format("{}: error: point p = {} m: {}; the Jacobian is unbounded there\n", where, coords,
                             math::kin_result_text(res));
      ok = false;
      continue;
    }
    std::string row;
    for (std::size_t k = 0; k < 9; ++k) row += fmt::format("{}{:.17g}", k ? "," : "", J[k] + 0.0);  // + 0.0: print -0 as 0
    rows.push_back(row);
  }
  if (!ok) {
    env.exit_code = 2;
    return;
  }
  env.out << (op == Op::Ik ? "q1,q2,q3" : op == Op::Fk ? "x,y,z" : "j11,j12,j13,j21,j22,j23,j31,j32,j33") << "\n";
  for (const auto& r : rows) env.out << r << "\n";
}

// Monte Carlo workspace (seed 000 §5, Fig. 8): uniform random points in a box that contains every
// reachable point; a point belongs to the workspace when eq (9) has a real solution inside the
// stroke. The box: from eq (9), s_i = u_i'p lies in [q_min - r - l, q_max - r] for every rail,
// so |x|, |y| <= max(q_max - r, l + r - q_min) holds; z in [-l, 0].
void run_workspace(const KinArgs& a, Env& env) {
  math::DeltaGeometry g;
  if (!geometry(a, g, env)) {
    env.exit_code = 2;
    return;
  }
  constexpr long long kMaxSamples = 100'000'000;  // about a minute of CPU and 7 GB of CSV
  if (a.samples < 1 || a.samples > kMaxSamples) {
    env.err << fmt::format("error: --samples {}; expected 1 to {}\n", a.samples, kMaxSamples);
    env.exit_code = 2;
    return;
  }
  OutputFile file;
  std::string ferr;
  if (!file.open(a.output, ferr)) {
    env.err << "error: " << ferr << "\n";
    env.exit_code = 2;
    return;
  }
  std::ostream& o = file.stream();
  const double w = std::max(g.q_max - g.r, g.l + g.r - g.q_min);
  std::uint64_t st = a.seed;
  auto uni = [&] { return static_cast<double>(math::splitmix64(st) >> 11) * 0x1.0p-53; };
  o << "x,y,z,q1,q2,q3\n";
  long long accepted = 0;
  double zmin = 0, zmax = -g.l, min_ik = 1, min_fk = 1;
  for (long long i = 0; i < a.samples; ++i) {
    const Vec3 p{(2 * uni() - 1) * w, (2 * uni() - 1) * w, -g.l * uni()};
    Vec3 q;
    if (math::delta_ik(g, p, q) != math::KinResult::Ok) continue;
    ++accepted;
    zmin = std::min(zmin, p[2]);
    zmax = std::max(zmax, p[2]);
    const auto m = math::delta_margins(g, p, q);
    min_ik = std::min(min_ik, m.ik);
    min_fk = std::min(min_fk, m.fk);
    o << fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", p[0], p[1], p[2], q[0], q[1], q[2]);
  }
  if (!file.commit(ferr)) {
    env.err << "error: " << ferr << "\n";
    env.exit_code = 2;
    return;
  }
  const double box = 4 * w * w * g.l;
  const double frac = static_cast<double>(accepted) / static_cast<double>(a.samples);
  env.out << fmt::format("{} of {} samples in the workspace ({:.4g} %); volume ~ {:.4g} m^3 (box {:.4g} m^3)\n",
                         accepted, a.samples, 100 * frac, frac * box, box);
  if (accepted > 0)
    env.out << fmt::format("z from {:.4g} to {:.4g} m; smallest singularity margins: ik {:.3g}, fk {:.3g}\n", zmin,
                           zmax, min_ik, min_fk);
  env.out << "points written to " << a.output << "\n";
}

void geometry_options(CLI::App* c, KinArgs& a) {
  c->add_option("--r", a.r, "platform joint radius [m] (seed 000 Table 1: 0.06)");
  c->add_option("--l", a.l, "arm length [m] (Table 1: 0.67)");
  c->add_option("--qmin", a.qmin, "smallest slider position [m] (§3.3: 0.065)");
  c->add_option("--qmax", a.qmax, "largest slider position, the stroke end [m] (Table 1: 0.5)");
}

}  // namespace

void add_kin_commands(CLI::App& app, Env& env) {
  CLI::App* kin = app.add_subcommand("kin", "Linear delta robot kinematics (seed 000 §3), SI units (metres).");
  kin->require_subcommand(1);
  struct Spec {
    const char* name;
    Op op;
    const char* help;
    const char* pos;
  };
  for (const Spec& s : {Spec{"ik", Op::Ik, "inverse kinematics p -> q (eq (9)); CSV q1,q2,q3 per point", "X Y Z"},
                        Spec{"fk", Op::Fk, "forward kinematics q -> p (eqs (12), (13), (15)); CSV x,y,z per point", "Q1 Q2 Q3"},
                        Spec{"jacobian", Op::Jacobian,
                             "Jacobian dq/dp at p (eqs (16)-(22), h32 corrected); nine numbers per row, row-major",
                             "X Y Z"}}) {
    auto a = std::make_shared<KinArgs>();
    CLI::App* c = kin->add_subcommand(s.name, s.help);
    geometry_options(c, *a);
    c->add_option("--input", a->input, "CSV file, three numbers per row (a header row is skipped)");
    c->add_option("coords", a->values, std::string("one point: ") + s.pos)->expected(3);
    const Op op = s.op;
    c->callback([a, op, &env] { run_op(op, *a, env); });
  }
  auto a = std::make_shared<KinArgs>();
  CLI::App* w = kin->add_subcommand("workspace", "Monte Carlo workspace (seed 000 Fig. 8): CSV x,y,z,q1,q2,q3 of the reachable samples");
  geometry_options(w, *a);
  w->add_option("--samples", a->samples, "number of random points (default 100000)");
  w->add_option("--seed", a->seed, "seed of the generator (SplitMix64; default 1)");
  w->add_option("-o,--output", a->output, "output CSV file")->required();
  w->callback([a, &env] { run_workspace(*a, env); });
}

}  // namespace plcrt::cli
