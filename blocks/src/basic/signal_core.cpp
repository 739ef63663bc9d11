// signal.step
#include "basic.hpp"

namespace plcrt::basic {
namespace {

class Step final : public Block {
 public:
  Step(const ParamSet& p, const BlockContext&, Diagnostics&)
      : t_(p.real("time")), y0_(p.real("initial")), y1_(p.real("final")) {
    add_output("y", 1);
  }
  BlockStatus output(const ScanInfo& si, In, ConstState, Out y, std::span<double>) const override {
    y[0][0] = si.t >= t_ ? y1_ : y0_;
    return BlockStatus::Ok;
  }

 private:
  double t_, y0_, y1_;
};

}  // namespace

void register_signal_core(Registry& r) {
  r.add({.name = "signal.step",
         .summary = "Step from `initial` to `final` at `time`.",
         .doc = "y = initial for t < time, final for t >= time (t = k * base period).",
         .reference = "-",
         .params = {real_param("time", "s", "step time").def("0").at_least(0),
                    real_param("initial", "any", "value before the step").def("0"),
                    real_param("final", "any", "value from the step on").def("1")},
         .example = {{"time", "10 ms"}, {"final", "2"}},
         .factory = blk::factory<Step>()});
}

}  // namespace plcrt::basic
