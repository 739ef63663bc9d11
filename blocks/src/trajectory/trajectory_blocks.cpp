// traj.quintic, traj.star, traj.helix, traj.sine, traj.multisine: time-driven references with
// position, velocity and acceleration outputs (plcrt/blocks/math/trajectory.hpp). No inputs:
// time comes from the executor (ScanInfo::t), never from a clock.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plcrt/blocks/block_util.hpp"
#include "plcrt/blocks/math/trajectory.hpp"
#include "plcrt/blocks/standard.hpp"
#include "traj.hpp"

namespace plcrt::traj {
namespace {

// Adds the three outputs every trajectory block has.
class TrajBlock : public Block {
 protected:
  void add_pva(int width, const std::string& unit) {
    add_output("p", width, unit, "position");
    add_output("v", width, unit + "/s", "velocity");
    add_output("a", width, unit + "/s^2", "acceleration");
  }
  static void put(Out y, const math::Pva3& s) {
    for (std::size_t i = 0; i < 3; ++i) {
      y[0][i] = s.p[i];
      y[1][i] = s.v[i];
      y[2][i] = s.a[i];
    }
  }
};

bool read3(const ParamSet& p, const std::string& k, const BlockContext& c, Diagnostics& d, std::array<double, 3>& out) {
  if (p.vec(k).size() != 3) {
    d.error(p.mark(k), blk::where(c) + ": '" + k + "' has " + std::to_string(p.vec(k).size()) +
                           " elements; expected 3 ([x, y, z])");
    return false;
  }
  for (std::size_t i = 0; i < 3; ++i) out[i] = p.vec(k)[i];
  return true;
}

// The optional approach: a fifth-order move from `home` (empty = none) in approach_time.
void read_approach(const ParamSet& p, const BlockContext& c, Diagnostics& d, bool& on, std::array<double, 3>& home,
                   double& time) {
  on = !p.vec("home").empty();
  time = p.real("approach_time");
  if (on) read3(p, "home", c, d, home);
  if (on && !(time > 0))
    d.error(p.mark("approach_time"), blk::where(c) + ": approach_time must be above 0 s when 'home' is given; found " +
                                         p.get("approach_time").str());
}

class Quintic final : public TrajBlock {
 public:
  Quintic(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : from_(p.vec("start")), to_(p.vec("end")), t0_(p.real("start_time")), T_(p.real("duration")) {
    const std::size_t w = std::max(from_.size(), to_.size());
    if (from_.size() != w && from_.size() != 1)
      d.error(p.mark("start"), blk::where(c) + ": 'start' has " + std::to_string(from_.size()) + " elements; expected " +
                                   std::to_string(w) + " like 'end' (or 1)");
    if (to_.size() != w && to_.size() != 1)
      d.error(p.mark("end"), blk::where(c) + ": 'end' has " + std::to_string(to_.size()) + " elements; expected " +
                                 std::to_string(w) + " like 'start' (or 1)");
    width_ = static_cast<int>(w);
    add_pva(width_, "m");
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    double s, ds, dds;
    math::quintic_profile(si.t - t0_, T_, s, ds, dds);
    for (std::size_t i = 0; i < static_cast<std::size_t>(width_); ++i) {
      const double a = blk::elem(from_, i), b = blk::elem(to_, i), dl = b - a;
      y[0][i] = s >= 1.0 ? b : a + dl * s;  // exact end value, not a + (b - a) rounded
      y[1][i] = dl * ds;
      y[2][i] = dl * dds;
    }
    return BlockStatus::Ok;
  }

 private:
  std::vector<double> from_, to_;
  double t0_, T_;
  int width_ = 1;
};

class Star final : public TrajBlock {
 public:
  Star(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    read3(p, "first_vertex", c, d, star_.first_vertex);
    star_.edge = p.real("edge");
    star_.edge_time = p.real("edge_time");
    star_.start_time = p.real("start_time");
    star_.loops = static_cast<int>(p.integer("loops"));
    star_.profile = p.text("profile") == "linear" ? math::EdgeProfile::Linear : math::EdgeProfile::Quintic;
    read_approach(p, c, d, star_.approach, star_.home, star_.approach_time);
    add_pva(3, "m");
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    math::Pva3 s;
    star_.eval(si.t, s);
    put(y, s);
    return BlockStatus::Ok;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    std::string v = "[";
    char buf[96];
    const auto vs = star_.vertices();
    for (std::size_t i = 0; i < 5; ++i) {
      std::snprintf(buf, sizeof buf, "%s[%.6g, %.6g, %.6g]", i ? ", " : "", vs[i][0], vs[i][1], vs[i][2]);
      v += buf;
    }
    std::snprintf(buf, sizeof buf, "%.6g", star_.duration());
    return {{"vertices", v + "]"}, {"duration", std::string(buf) + " s"}};
  }

 private:
  math::StarLoop star_;
};

class HelixBlock final : public TrajBlock {
 public:
  HelixBlock(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    if (p.vec("center").size() != 2) {
      d.error(p.mark("center"), blk::where(c) + ": 'center' has " + std::to_string(p.vec("center").size()) +
                                    " elements; expected 2 ([x, y])");
    } else {
      h_.cx = p.vec("center")[0];
      h_.cy = p.vec("center")[1];
    }
    h_.radius = p.real("radius");
    h_.theta_end = p.real("theta_end");
    h_.dtheta = p.real("dtheta");
    h_.step_time = p.real("step_time");
    h_.z_start = p.real("z_start");
    h_.z_end = p.real("z_end");
    h_.start_time = p.real("start_time");
    h_.ramp_time = p.real("ramp_time");
    if (h_.ramp_time > 0 && h_.ramp_time > h_.theta_end / h_.omega())
      d.error(p.mark("ramp_time"), blk::where(c) + ": 'ramp_time' (" + std::to_string(h_.ramp_time) +
                                       " s) is longer than the helix itself (" +
                                       std::to_string(h_.theta_end / h_.omega()) + " s)");
    read_approach(p, c, d, h_.approach, h_.home, h_.approach_time);
    add_pva(3, "m");
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    math::Pva3 s;
    h_.eval(si.t, s);
    put(y, s);
    return BlockStatus::Ok;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g s", h_.duration());
    std::string dur = buf;
    std::snprintf(buf, sizeof buf, "%.6g m", (h_.z_end - h_.z_start) / (h_.theta_end / (2 * 3.14159265358979323846)));
    return {{"duration", dur}, {"pitch_per_turn", buf}};
  }

 private:
  math::Helix h_;
};

class Sine final : public TrajBlock {
 public:
  Sine(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : amp_(p.vec("amplitude")), f_(p.vec("frequency")), ph_(p.vec("phase")), off_(p.vec("offset")) {
    std::size_t w = 1;
    for (const auto* v : {&amp_, &f_, &ph_, &off_}) w = std::max(w, v->size());
    for (const char* k : {"amplitude", "frequency", "phase", "offset"}) {
      const std::size_t n = p.vec(k).size();
      if (n != 1 && n != w)
        d.error(p.mark(k), blk::where(c) + ": '" + k + "' has " + std::to_string(n) + " elements; expected 1 or " +
                               std::to_string(w) + " (the longest of amplitude, frequency, phase, offset)");
    }
    width_ = static_cast<int>(w);
    add_pva(width_, "1");
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    for (std::size_t i = 0; i < static_cast<std::size_t>(width_); ++i)
      math::sine_eval(blk::elem(amp_, i), blk::elem(f_, i), blk::elem(ph_, i), blk::elem(off_, i), si.t, y[0][i],
                      y[1][i], y[2][i]);
    return BlockStatus::Ok;
  }

 private:
  std::vector<double> amp_, f_, ph_, off_;
  int width_ = 1;
};

class MultiSineBlock final : public TrajBlock {
 public:
  MultiSineBlock(const ParamSet& p, const BlockContext& c, Diagnostics& d) {
    const auto& a = p.vec("amplitudes");
    const auto& f = p.vec("frequencies");
    const int w = static_cast<int>(p.integer("width"));
    bool ok = true;
    if (a.size() != f.size() || a.empty()) {
      d.error(p.mark("amplitudes"), blk::where(c) + ": 'amplitudes' has " + std::to_string(a.size()) +
                                        " elements and 'frequencies' " + std::to_string(f.size()) +
                                        "; expected one amplitude per frequency (at least one)");
      ok = false;
    }
    const auto& off = p.vec("offset");
    if (off.size() != 1 && static_cast<int>(off.size()) != w) {
      d.error(p.mark("offset"), blk::where(c) + ": 'offset' has " + std::to_string(off.size()) +
                                    " elements; expected 1 or width = " + std::to_string(w));
      ok = false;
    }
    if (ok) ms_ = math::MultiSine(a, f, off, w, static_cast<std::uint64_t>(p.integer("seed")));
    add_pva(w, "1");
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    for (int j = 0; j < ms_.width(); ++j) {
      const auto jj = static_cast<std::size_t>(j);
      ms_.eval(j, si.t, y[0][jj], y[1][jj], y[2][jj]);
    }
    return BlockStatus::Ok;
  }

 private:
  math::MultiSine ms_;
};

ParamSpec home_param() {
  return vector_param("home", "m", "start of the fifth-order approach to the first point ([x, y, z]); [] for none")
      .def("[]");
}
ParamSpec approach_time_param() {
  return real_param("approach_time", "s", "duration of the approach (seed 000 §5.1: 3 s)").def("3 s").at_least(0);
}

}  // namespace

void register_trajectory_family(Registry& r) {
  r.add({.name = "traj.quintic",
         .summary = "Fifth-order point-to-point move, zero velocity and acceleration at both ends.",
         .doc = "p = start + (end - start) s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - start_time) / duration; "
                "p = start before start_time and end after; v and a are the exact time derivatives (continuous, "
                "zero at both ends). Any width; start or end may be a single value (broadcast).",
         .reference = "seed 000 §5 (fifth-order path); Biagiotti & Melchiorri, Trajectory Planning for Automatic "
                      "Machines and Robots, §2.1.5",
         .params = {vector_param("start", "m", "start point").def("[0, 0, 0]"),
                    vector_param("end", "m", "end point"),
                    real_param("duration", "s", "move time").above(0),
                    real_param("start_time", "s", "time the move starts").def("0").at_least(0)},
         .example = {{"start", "[0, 0, -0.55]"}, {"end", "[0.1, 0, -0.6]"}, {"duration", "3 s"}},
         .factory = blk::factory<Quintic>()});
  r.add({.name = "traj.star",
         .summary = "Five-pointed star loop of seed 000 eq (35), edges of length S.",
         .doc = "From first_vertex P1 along the five edges of eq (35): (-S sin72, S sin18), (S sin36, -S sin54), (0, S), "
                "(-S sin36, -S sin54), (S sin72, S sin18) (degrees), at constant z, each in edge_time, `loops` times, "
                "then holding at P1. profile: quintic = rest-to-rest fifth-order per edge (smooth, zero velocity at "
                "every vertex); linear = constant speed S/edge_time along each edge (velocity steps at the vertices, "
                "acceleration reported 0). With home given, a fifth-order approach from home to P1 in approach_time "
                "comes first (the paper's 3 s segment from the zero position). Defaults: S = 19 cm, 2 s per edge, "
                "P1 = (10, 0, -60) cm, giving the vertices P2..P5 printed in seed 000 §5.1.",
         .reference = "seed 000 §5.1, eq (35), Fig. 9",
         .params = {vector_param("first_vertex", "m", "P1 [x, y, z]").def("[0.10, 0, -0.60]"),
                    real_param("edge", "m", "edge length S").def("19 cm").above(0),
                    real_param("edge_time", "s", "time per edge").def("2 s").above(0),
                    real_param("start_time", "s", "time the trajectory starts").def("0").at_least(0),
                    int_param("loops", "times around the star").def("1").at_least(1),
                    enum_param("profile", {"quintic", "linear"}, "time profile along each edge").def("quintic"),
                    home_param(), approach_time_param()},
         .example = {{"home", "[0, 0, -0.55]"}},
         .factory = blk::factory<Star>()});
  r.add({.name = "traj.helix",
         .summary = "Helix of seed 000 eq (36): x = cx + gamma sin(theta), y = cy + gamma cos(theta), z linear in theta.",
         .doc = "theta = (dtheta / step_time) (t - start_time) over [0, theta_end], then holding at the end; z goes "
                "linearly from z_start to z_end with theta (pitch (z_end - z_start) 2 pi / theta_end per turn). "
                "Seed 000 gives dtheta = pi/300 per step but no step time (step_time is an assumption, 10 ms by "
                "default: 5 turns in 30 s, 0.105 m/s along the circle), and dz = 1/50 mm per step, which would "
                "give 6 cm over the 3000 steps against the stated -65 to -60 cm; z is interpolated to end at z_end "
                "(1/60 mm per step). The velocity steps from 0 to its constant value at the start, as in eq (36), unless "
                "ramp_time > 0: then theta' rises (and at the end falls) by a smoothstep over ramp_time, so "
                "velocity and acceleration are continuous and the helix ends ramp_time later. "
                "With home given, a fifth-order approach from home to the first point (cx, cy + gamma, z_start) "
                "in approach_time comes first.",
         .reference = "seed 000 §5.2, eq (36), Fig. 14",
         .params = {vector_param("center", "m", "centre [cx, cy] (the paper's bias)").def("[0, 0]"),
                    real_param("radius", "m", "radius gamma").def("10 cm").above(0),
                    real_param("theta_end", "rad", "final angle").def("31.415926535897932").above(0),
                    real_param("dtheta", "rad", "angle increment per step").def("0.010471975511965976").above(0),
                    real_param("step_time", "s", "time per step (not in the paper)").def("10 ms").above(0),
                    real_param("z_start", "m", "z at theta = 0").def("-65 cm"),
                    real_param("z_end", "m", "z at theta_end").def("-60 cm"),
                    real_param("start_time", "s", "time the helix (or its approach) starts").def("0").at_least(0),
                    real_param("ramp_time", "s", "smooth start and stop of theta' (0 = eq 36's velocity steps)")
                        .def("0")
                        .at_least(0),
                    home_param(), approach_time_param()},
         .example = {},
         .factory = blk::factory<HelixBlock>()});
  r.add({.name = "traj.sine",
         .summary = "y = offset + amplitude sin(2 pi f t + phase), with its derivatives.",
         .doc = "Element-wise; each parameter is one value or one per element (the longest sets the width). "
                "v = A w cos(w t + phase), a = -A w^2 sin(w t + phase), w = 2 pi f.",
         .reference = "seed 003 §5 (sinusoidal tracking, 8 deg roll/pitch and 50 mm height amplitudes)",
         .params = {vector_param("amplitude", "1", "amplitude").def("1"),
                    vector_param("frequency", "Hz", "frequency").def("0.1 Hz").at_least(0),
                    vector_param("phase", "rad", "phase").def("0"),
                    vector_param("offset", "1", "offset").def("0")},
         .example = {{"amplitude", "[0.1396, 0.1396, 0.05]"}, {"frequency", "0.1 Hz"}},
         .factory = blk::factory<Sine>()});
  r.add({.name = "traj.multisine",
         .summary = "Seeded pseudo-random multi-sine: sum of sines with random phases (seed 003 §5).",
         .doc = "y_j = offset_j + sum_i A_i sin(2 pi f_i t + phi_ij), j < width; the phases phi_ij are uniform on "
                "[0, 2 pi), drawn at build time from SplitMix64 seeded with `seed` (same seed, same signal, on every "
                "platform). Seed 003 says only 'several sinusoidal signals in various periods'; the default is "
                "periods 10, 5, 2 and 1 s with amplitude 1/4 each (peak |y - offset| <= 1), to be scaled per axis.",
         .reference = "seed 003 §5 (pseudo-random tracking signal, Fig. 8)",
         .params = {vector_param("amplitudes", "1", "amplitude A_i of each component").def("[0.25, 0.25, 0.25, 0.25]"),
                    vector_param("frequencies", "Hz", "frequency f_i of each component")
                        .def("[0.1, 0.2, 0.5, 1.0]")
                        .at_least(0),
                    vector_param("offset", "1", "offset (one value or one per channel)").def("0"),
                    int_param("width", "number of channels (independent phases each)").def("1").at_least(1),
                    int_param("seed", "seed of the phase generator").def("1").at_least(0)},
         .example = {{"width", "3"}, {"seed", "42"}},
         .factory = blk::factory<MultiSineBlock>()});
}

}  // namespace plcrt::traj
