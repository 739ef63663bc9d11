// kin.delta_ik, kin.delta_fk, kin.delta_jacobian: block adapters over the linear delta robot
// kinematics of seed 000 §3 (plcrt/blocks/math/delta_kinematics.hpp).
#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/math/delta_kinematics.hpp"
#include "plcrt/blocks/standard.hpp"
#include "kin.hpp"

namespace plcrt::kin {
namespace {

using math::KinResult;
using math::Vec3;

// Geometry and frames shared by the three blocks. frame_offset: the Cartesian signals are in a
// work frame whose origin is at frame_offset in the robot frame {O} (p_O = p + frame_offset).
// q_zero: the joint signals are measured from a reference mark at q_zero on each rail (q_O =
// q + q_zero), as an incremental encoder zeroed at a home position reports them.
struct Frames {
  math::DeltaGeometry g;
  Vec3 p_off{}, q_off{};

  bool read(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    g.r = p.real("r");
    g.l = p.real("l");
    g.q_min = p.real("q_min");
    g.q_max = p.real("q_max");
    bool ok = true;
    if (!(g.q_min < g.q_max)) {
      d.error(p.mark("q_max"), blk::where(c) + ": q_max = " + p.get("q_max").str() + " is not above q_min = " +
                                   p.get("q_min").str() + "; expected q_min < q_max");
      ok = false;
    }
    for (const char* k : {"frame_offset", "q_zero"}) {
      if (p.vec(k).size() != 3) {
        d.error(p.mark(k), blk::where(c) + ": '" + k + "' has " + std::to_string(p.vec(k).size()) +
                               " elements; expected 3");
        ok = false;
      }
    }
    if (!ok) return false;
    for (std::size_t i = 0; i < 3; ++i) {
      p_off[i] = p.vec("frame_offset")[i];
      q_off[i] = p.vec("q_zero")[i];
    }
    return true;
  }
};

std::vector<ParamSpec> geometry_params() {
  return {real_param("r", "m", "platform joint radius |PB_i| (seed 000 Table 1)").def("60 mm").above(0),
          real_param("l", "m", "arm length (seed 000 Table 1)").def("670 mm").above(0),
          real_param("q_min", "m", "smallest slider position (seed 000 §3.3: 65 mm)").def("65 mm").at_least(0),
          real_param("q_max", "m", "largest slider position, the stroke end (seed 000 Table 1)").def("500 mm").above(0),
          vector_param("frame_offset", "m", "origin of the work frame of p in the robot frame {O}").def("[0, 0, 0]"),
          vector_param("q_zero", "m", "slider position at which the joint signal q reads 0").def("[0, 0, 0]")};
}

class DeltaIk final : public Block {
 public:
  DeltaIk(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    f_.read(p, c, d);
    add_input("p", 3, "m", "platform position [x, y, z] in the work frame");
    add_output("q", 3, "m", "slider positions from q_zero");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    auto& out = y[0];
    if (!all_finite(u)) {
      for (std::size_t i = 0; i < 3; ++i) out[i] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const Vec3 p{u[0][0] + f_.p_off[0], u[0][1] + f_.p_off[1], u[0][2] + f_.p_off[2]};
    Vec3 q;
    KinResult r = math::delta_ik(f_.g, p, q);
    // Out of reach or stroke: q stays finite (radicand clamped, then clamped into the stroke);
    // the DomainError latches the fault so the executor drives the outputs safe.
    for (std::size_t i = 0; i < 3; ++i) {
      const double qi = q[i] < f_.g.q_min ? f_.g.q_min : q[i] > f_.g.q_max ? f_.g.q_max : q[i];
      out[i] = qi - f_.q_off[i];
    }
    return r == KinResult::Ok ? BlockStatus::Ok : BlockStatus::DomainError;
  }

 private:
  Frames f_;
};

class DeltaFk final : public Block {
 public:
  DeltaFk(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    f_.read(p, c, d);
    add_input("q", 3, "m", "slider positions from q_zero");
    add_output("p", 3, "m", "platform position [x, y, z] in the work frame");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    auto& out = y[0];
    if (!all_finite(u)) {
      for (std::size_t i = 0; i < 3; ++i) out[i] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const Vec3 q{u[0][0] + f_.q_off[0], u[0][1] + f_.q_off[1], u[0][2] + f_.q_off[2]};
    Vec3 p;
    const KinResult r = math::delta_fk(f_.g, q, p);
    for (std::size_t i = 0; i < 3; ++i) out[i] = p[i] - f_.p_off[i];
    return r == KinResult::Ok ? BlockStatus::Ok : BlockStatus::DomainError;
  }

 private:
  Frames f_;
};

class DeltaJacobian final : public Block {
 public:
  DeltaJacobian(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    f_.read(p, c, d);
    min_margin_ = p.real("min_margin");
    add_input("p", 3, "m", "platform position [x, y, z] in the work frame");
    add_output("j", 9, "1", "J = dq/dp, row-major (row i: slider i)");
    add_output("margin", 2, "1", "[ik, fk] distances from the singularities (0 = singular)");
  }
  BlockStatus output(const ScanInfo&, In u, ConstState, Out y, std::span<double>) const override {
    if (!all_finite(u)) {
      for (auto& v : y[0]) v = 0.0;
      y[1][0] = y[1][1] = 0.0;
      return BlockStatus::NonFiniteInput;
    }
    const Vec3 p{u[0][0] + f_.p_off[0], u[0][1] + f_.p_off[1], u[0][2] + f_.p_off[2]};
    Vec3 q;
    KinResult r = math::delta_ik(f_.g, p, q);
    math::Mat3 J;
    const KinResult rj = math::delta_jacobian(f_.g, p, q, J);
    const math::DeltaMargins m = math::delta_margins(f_.g, p, q);
    for (std::size_t i = 0; i < 9; ++i) y[0][i] = J[i];
    y[1][0] = m.ik;
    y[1][1] = m.fk;
    if (r == KinResult::Ok) r = rj;
    if (r == KinResult::Ok && (m.ik < min_margin_ || m.fk < min_margin_)) r = KinResult::Singular;
    return r == KinResult::Ok ? BlockStatus::Ok : BlockStatus::DomainError;
  }

 private:
  Frames f_;
  double min_margin_ = 0;
};

const char* kGeomDoc =
    " Geometry: rails at 0, 120, 240 degrees in the base plane, slider i at q_i u_i, platform joint i at "
    "p + r u_i, arms of length l (seed 000 eqs (1)-(3)); defaults are seed 000 Table 1 (r = 60 mm, l = 670 mm, "
    "q_max = 500 mm) and q_min = 65 mm (§3.3). p is in a work frame at frame_offset in {O}; q is measured from "
    "q_zero on each rail.";

}  // namespace

void register_delta_blocks(Registry& r) {
  auto ik_params = geometry_params();
  r.add({.name = "kin.delta_ik",
         .summary = "Linear delta robot inverse kinematics p -> q (seed 000 eq (9)).",
         .doc = std::string("q_i = r + s_i + sqrt(l^2 - |p|^2 + s_i^2), s_i = u_i'p: seed 000 eq (9), the positive root "
                            "(the text's 'negative square root' contradicts eqs (7), (9) and the assembly, in which the "
                            "arms lean inward from the sliders down to the platform). A point out of reach of the arms "
                            "or with a q_i outside [q_min, q_max] gives the DomainError fault; q is then the finite "
                            "value clamped into the stroke.") +
                kGeomDoc,
         .reference = "seed 000 §3.1, eqs (1)-(9)",
         .params = ik_params,
         .example = {{"frame_offset", "[0, 0, -0.6]"}},
         .factory = blk::factory<DeltaIk>()});
  r.add({.name = "kin.delta_fk",
         .summary = "Linear delta robot forward kinematics q -> p (seed 000 eqs (12), (13), (15)).",
         .doc = std::string("x from eq (12), y from eq (13), z = -sqrt(l^2 - y^2 - (q1 - r - x)^2) (eq (15), the "
                            "platform below the base). DomainError when a q_i is outside [q_min, q_max], when the "
                            "common denominator of (12)-(13) vanishes (q1 = q2 = q3 = r, eq (25)), when no real z "
                            "exists or when the solution is not in the assembly (an arm leaning outward).") +
                kGeomDoc,
         .reference = "seed 000 §3.2, eqs (10)-(15)",
         .params = geometry_params(),
         .example = {{"q_zero", "[0.35, 0.35, 0.35]"}},
         .factory = blk::factory<DeltaFk>()});
  auto jp = geometry_params();
  jp.push_back(real_param("min_margin", "1", "fault when a singularity margin falls below this").def("1e-6").at_least(0));
  r.add({.name = "kin.delta_jacobian",
         .summary = "Linear delta robot Jacobian J = dq/dp at p, with singularity margins (seed 000 eqs (16)-(23)).",
         .doc = std::string("J = D^-1 H (eq (21)) with D and H of eqs (19), (20); h32 = sqrt(3) q3 - sqrt(3) r + 2y "
                            "(eq (17); the extracted eq (20) reads q2). Output j is J row-major, so dq = J dp; margin "
                            "is [min_i |d_ii| / 2l, |det H| / 8 l^3]: the first is 0 when an arm is perpendicular to "
                            "its rail (J unbounded), the second on the singularities of eqs (24)-(25). DomainError "
                            "when p is out of reach or stroke, or a margin is below min_margin.") +
                kGeomDoc,
         .reference = "seed 000 §3.3, eqs (16)-(25), h32 corrected",
         .params = jp,
         .example = {{"frame_offset", "[0, 0, -0.6]"}},
         .factory = blk::factory<DeltaJacobian>()});
}

}  // namespace plcrt::kin
