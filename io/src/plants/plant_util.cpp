#include "plcrt/io/plants/plant_util.hpp"

#include <cstdio>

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
                 "MPYE sonic conductance C at full opening, ISO 6358: 2.75e-8 passes the MPYE-5-1/8-HF's catalogue 700 l/min "
                 "(the -LF's 350 l/min: 1.375e-8; the [S6] area fit: 6.2e-9, 158 l/min; docs/devices.md §2a)")
          .def("2.75e-8")
          .above(0),
      real_param("valve_b", "1", "critical pressure ratio b (assumed 0.3; literature 0.21 [S7] ... 0.52 [S6])")
          .def("0.3")
          .range(0.0, 0.99),
      real_param("valve_leak", "1", "centre leakage conductance / C (≈0.04 from the [S6] fit A(5 V)/A_max)")
          .def("0.04")
          .range(0.0, 1.0),
      enum_param("polytropic", {"richer_hurmuzlu", "isothermal", "adiabatic", "energy"},
                 "chamber model: fixed exponents of Richer & Hurmuzlu 2000 (1.4 in, 1.0 out, 1.2 motion; gas held at the "
                 "supply temperature, not mass-conserving), all 1, all 1.4, or energy: the gas temperature as a state, mass- "
                 "and energy-conserving, heat exchanged with the wall (docs/plants.md, Chambers)")
          .def("energy"),
      real_param("heat_transfer", "W/m^2*K",
                 "convection coefficient gas-wall of the energy chamber model (assumed; plausible 10 ... 100)")
          .def("30")
          .at_least(0),
      enum_param("valve_model", {"ideal", "mpye"},
                 "ideal: opening linear in the command, no spool dynamics, one centre leak (valve_leak); mpye: the device model of "
                 "emulator.cylinder (NI 9263 16-bit command, spool omega 100 rad/s zeta 0.7, 2 % overlap, land leakage 3.8 / 2 % of "
                 "C fading over 10 % travel; docs/devices.md §2a), valve_conductance and valve_b applying")
          .def("mpye"),
      enum_param("pressure_sensors", {"ideal", "sde1"},
                 "ideal: the true chamber pressures; sde1: through the SDE1 model (0-10 bar, 3 ms lag, 0.1 % FS noise) and the NI 9215's "
                 "16 bits, as emulator.cylinder reads them")
          .def("sde1"),
      int_param("substeps", std::string("fixed ") + scheme + " substeps per base period").def(substeps_default).range(1, 1000),
      int_param("seed", "seed of the sensor noise (seeded, deterministic)").def("1").at_least(0),
  };
}

void append_params(std::vector<ParamSpec>& to, const char* substeps_default, const char* scheme) {
  for (auto& s : pneumatic_params(substeps_default, scheme)) to.push_back(std::move(s));
}

bool read_forward_backward(const ParamSet& p, const char* name, const std::string& who, bool keep_when_empty, double& fwd,
                           double& bwd, Diagnostics& d) {
  const std::vector<double>& v = p.vec(name);
  if (v.size() == 1 || v.size() == 2) {
    fwd = v[0];
    bwd = v.back();
    return true;
  }
  if (keep_when_empty && v.empty()) return true;
  d.error(p.mark(name), who + ": " + name + " has " + std::to_string(v.size()) + " elements; expected " +
                            (keep_when_empty ? "[] (the preset's), " : "") + "one value or [forward, backward]");
  return false;
}

bool read_friction_params(const ParamSet& p, const std::string& instance, phys::StribeckFriction& f, Diagnostics& d) {
  const std::string who = "emulator '" + instance + "'";
  bool ok = read_forward_backward(p, "static_friction", who, false, f.static_fwd, f.static_bwd, d);
  ok = read_forward_backward(p, "coulomb_friction", who, false, f.coulomb_fwd, f.coulomb_bwd, d) && ok;
  ok = read_forward_backward(p, "viscous_friction", who, false, f.viscous_fwd, f.viscous_bwd, d) && ok;
  f.stribeck_velocity = p.real("stribeck_speed");
  if (!ok) return false;
  for (int dir = 0; dir < 2; ++dir) {
    const double fs = dir ? f.static_bwd : f.static_fwd, fc = dir ? f.coulomb_bwd : f.coulomb_fwd;
    if (fc > fs) {
      char b[64];
      std::snprintf(b, sizeof b, "%.6g N exceeds static_friction %.6g N", fc, fs);
      d.error(p.mark("coulomb_friction"), "emulator '" + instance + "': " + (dir ? "backward" : "forward") + " coulomb_friction " + b +
                                              "; expected F_C <= F_S");
      ok = false;
    }
  }
  return ok;
}

}  // namespace plcrt::plants
