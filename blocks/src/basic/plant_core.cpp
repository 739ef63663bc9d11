// plant.fopdt: first-order plus dead time, for examples and controller tests.
#include <cmath>

#include "basic.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::basic {
namespace {

// G(s) = K e^{-L s} / (tau s + 1), discretised exactly for a zero-order-held input:
//   x_{k+1} = a x_k + (1 - a) K u_{k-d},  a = exp(-dt / tau),  d = round(L / dt) scans.
// The dead time is a ring buffer of d samples in the block's state. y_k = x_k (no feedthrough).
class Fopdt final : public Block {
 public:
  Fopdt(const ParamSet& p, const BlockContext& c, Diagnostics& d)
      : k_(p.real("gain")), tau_(p.real("tau")), y0_(p.real("initial")) {
    const double dt = c.period;
    a_ = std::exp(-dt / tau_);
    std::int64_t scans = 0;
    std::string err;
    // The ring buffer is state: at most 2^26 scans (512 MiB), far beyond any real dead time.
    if (!whole_scans(p.real("delay"), dt, std::int64_t{1} << 26, scans, err))
      d.error(p.mark("delay"), blk::where(c) + ": dead time " + err);
    delay_ = static_cast<int>(scans);
    if (err.empty() && std::abs(delay_ * dt - p.real("delay")) > 1e-9 + 1e-6 * p.real("delay"))
      d.warning(p.mark("delay"), blk::where(c) + ": dead time " + std::to_string(p.real("delay")) +
                                     " s is not a multiple of the period; rounded to " + std::to_string(delay_) + " scans");
    add_input("u", 1);
    add_output("y", 1);
    set_no_feedthrough();
    declare_state({{"x", 1}, {"delay_line", delay_}}, {{"delay_pos", 1}});
  }
  void initialize(State s) const override {
    s.x[0] = y0_;
    for (int i = 0; i < delay_; ++i) s.x[static_cast<std::size_t>(1 + i)] = k_ != 0 ? y0_ / k_ : 0.0;
    s.w[0] = 0;
  }
  BlockStatus output(const ScanInfo&, In, ConstState x, Out y, std::span<double>) const override {
    y[0][0] = x.x[0];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    double ud = u[0][0];
    if (delay_ > 0) {
      const auto pos = static_cast<std::size_t>(x.w[0]);
      ud = x.x[1 + pos];
      x.x[1 + pos] = u[0][0];
      x.w[0] = (pos + 1) % static_cast<std::size_t>(delay_);
    }
    x.x[0] = a_ * x.x[0] + (1.0 - a_) * k_ * ud;
  }
  std::vector<std::pair<std::string, std::string>> derived() const override {
    return {{"a", std::to_string(a_)}, {"delay_scans", std::to_string(delay_)}};
  }

 private:
  double k_, tau_, y0_;
  double a_ = 0;
  int delay_ = 0;
};

}  // namespace

void register_plant_core(Registry& r) {
  r.add({.name = "plant.fopdt",
         .summary = "First-order plus dead-time plant K e^{-Ls}/(tau s + 1), exact ZOH discretisation.",
         .doc = "x_{k+1} = a x_k + (1-a) K u_{k-d}, a = exp(-dt/tau), d = round(L/dt); y = x. "
                "No direct feedthrough.",
         .reference = "exact zero-order-hold discretisation of a first-order lag",
         .params = {real_param("gain", "1", "static gain K").def("1"),
                    real_param("tau", "s", "time constant").above(0),
                    real_param("delay", "s", "dead time L (rounded to whole scans)").def("0").at_least(0),
                    real_param("initial", "1", "initial output").def("0")},
         .example = {{"tau", "0.5 s"}, {"delay", "20 ms"}},
         .factory = blk::factory<Fopdt>()});
}

}  // namespace plcrt::basic
