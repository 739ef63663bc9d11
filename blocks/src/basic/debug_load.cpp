// debug.load: a known amount of CPU work inside a scan, for commissioning the runtime itself:
// overrun policies, the watchdog and latency measurements need a scan that takes as long as
// the user says, without a block that reads a clock or sleeps (which no block may do).
#include "basic.hpp"

namespace plcrt::basic {
namespace {

class Load final : public Block {
 public:
  Load(const ParamSet& p, const BlockContext&, Diagnostics&)
      : work_(p.integer("work")), from_(p.real("from")), until_(p.real("until")) {
    add_input("u", 1);
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In u, ConstState, Out y, std::span<double>) const override {
    double x = u[0][0];
    if (si.t >= from_ && si.t < until_) {
      // A dependent chain of multiply-adds: one iteration cannot start before the previous one
      // ends, so the time is proportional to `work` (about 4 cycles each) and cannot be
      // vectorised away; the fixed point 1 keeps x finite for any count.
      for (long long i = 0; i < work_; ++i) x = x * 0.999999 + 1e-6;
    }
    y[0][0] = x;
    return BlockStatus::Ok;
  }

 private:
  long long work_;
  double from_, until_;
};

}  // namespace

void register_debug_load(Registry& r) {
  r.add({.name = "debug.load",
         .summary = "Spend a given amount of CPU work per scan (overrun, watchdog and latency tests).",
         .doc = "y = u after `work` dependent multiply-adds (x <- 0.999999 x + 1e-6, about 4 CPU cycles each), done "
                "only while from <= t < until; outside that window y = u at no cost. Tunable while running, so an "
                "integrator can load a running scan step by step and watch the overrun counters and the watchdog.",
         .reference = "-",
         .params = {int_param("work", "multiply-adds per scan").def("0").range(0, 1e12).tune(),
                    real_param("from", "s", "start of the loaded window").def("0").at_least(0).tune(),
                    real_param("until", "s", "end of the loaded window (exclusive)").def("1e9").at_least(0).tune()},
         .example = {{"work", "1000"}},
         .factory = blk::factory<Load>()});
}

}  // namespace plcrt::basic
