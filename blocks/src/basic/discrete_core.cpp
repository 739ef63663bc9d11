// discrete.unit_delay: y_k = x_k, x_{k+1} = u_k. No direct feedthrough, so it breaks loops.
#include "basic.hpp"

namespace plcrt::basic {
namespace {

class UnitDelay final : public Block {
 public:
  UnitDelay(const ParamSet& p, const BlockContext& c, Diagnostics& d) : init_(p.vec("initial")) {
    width_ = static_cast<int>(p.integer("width"));
    if (init_.size() != 1 && static_cast<int>(init_.size()) != width_)
      d.error(p.mark("initial"), blk::where(c) + ": 'initial' has " + std::to_string(init_.size()) +
                                     " elements; expected 1 or width = " + std::to_string(width_));
    add_input("u", width_);
    add_output("y", width_);
    set_no_feedthrough();
    declare_state({{"u_prev", width_}});
  }
  void initialize(State s) const override {
    for (int i = 0; i < width_; ++i) s.x[static_cast<std::size_t>(i)] = blk::elem(init_, static_cast<std::size_t>(i));
  }
  BlockStatus output(const ScanInfo&, In, ConstState x, Out y, std::span<double>) const override {
    for (int i = 0; i < width_; ++i) y[0][static_cast<std::size_t>(i)] = x.x[static_cast<std::size_t>(i)];
    return BlockStatus::Ok;
  }
  void update(const ScanInfo&, In u, State x) const override {
    for (int i = 0; i < width_; ++i) x.x[static_cast<std::size_t>(i)] = u[0][static_cast<std::size_t>(i)];
  }

 private:
  std::vector<double> init_;
  int width_ = 1;
};

}  // namespace

void register_discrete_core(Registry& r) {
  r.add({.name = "discrete.unit_delay",
         .summary = "One-scan delay: y_k = u_{k-1}; breaks algebraic loops.",
         .doc = "y_k = x_k, x_{k+1} = u_k, x_0 = initial. Runs at its task's rate, so in a slow task it "
                "delays by one slow period.",
         .reference = "z^-1",
         .params = {int_param("width", "number of elements").def("1").at_least(1),
                    vector_param("initial", "1", "initial output (one value, or one per element)").def("0")},
         .example = {{"width", "2"}},
         .factory = blk::factory<UnitDelay>()});
}

}  // namespace plcrt::basic
