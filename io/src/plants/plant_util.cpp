#include "plcrt/io/plants/plant_util.hpp"

namespace plcrt::plants {

phys::Polytropic polytropic_from(const std::string& s) {
  if (s == "isothermal") return {1.0, 1.0, 1.0};
  if (s == "adiabatic") return {1.4, 1.4, 1.4};
  return {};  // richer_hurmuzlu: 1.4 charging / 1.0 discharging / 1.2 motion
}

std::vector<ParamSpec> pneumatic_params(const char* substeps_default, const char* scheme) {
  return {
      real_param("supply_pressure_gauge", "Pa(g)", "supply pressure, gauge (seed 000 §2: six bar)").def("6 bar").range(1e5, 1e6),
      real_param("valve_conductance", "m^3/s*Pa",
                 "MPYE sonic conductance C at full opening, ISO 6358 (devices-facts §2: 6.2e-9, Δ from the [S6] area fit)")
          .def("6.2e-9")
          .above(0),
      real_param("valve_b", "1", "critical pressure ratio b (assumed 0.3; literature 0.21 [S7] ... 0.52 [S6])")
          .def("0.3")
          .range(0.0, 0.99),
      real_param("valve_leak", "1", "centre leakage conductance / C (≈0.04 from the [S6] fit A(5 V)/A_max)")
          .def("0.04")
          .range(0.0, 1.0),
      enum_param("polytropic", {"richer_hurmuzlu", "isothermal", "adiabatic"},
                 "chamber exponents: Richer & Hurmuzlu 2000 (1.4 in, 1.0 out, 1.2 motion), all 1, or all 1.4")
          .def("richer_hurmuzlu"),
      int_param("substeps", std::string("fixed ") + scheme + " substeps per base period").def(substeps_default).range(1, 1000),
      int_param("seed", "seed of the sensor noise (seeded, deterministic)").def("1").at_least(0),
  };
}

void append_params(std::vector<ParamSpec>& to, const char* substeps_default, const char* scheme) {
  for (auto& s : pneumatic_params(substeps_default, scheme)) to.push_back(std::move(s));
}

void read_pneumatic_params(const ParamSet& p, double& supply_abs, MpyeValve& valve, phys::Polytropic& poly,
                           int& substeps, unsigned long long& seed) {
  supply_abs = p.real("supply_pressure_gauge") + phys::kAtmosphere;
  valve = {p.real("valve_conductance"), p.real("valve_b"), p.real("valve_leak")};
  poly = polytropic_from(p.text("polytropic"));
  substeps = static_cast<int>(p.integer("substeps"));
  seed = static_cast<unsigned long long>(p.integer("seed"));
}

}  // namespace plcrt::plants
