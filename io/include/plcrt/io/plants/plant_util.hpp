#pragma once
// Small helpers shared by the plant emulators (off the scan path unless noted).
#include <array>
#include <span>

#include "plcrt/io/devices/sensors.hpp"
#include "plcrt/io/plants/pneumatic_axis.hpp"

namespace plcrt::plants {

// Pressure [Pa abs] at which a chamber fed from ps and vented to pa through the MPYE's two
// centre leak paths (equal conductances) is in equilibrium: the initial chamber state of a valve
// held at 5 V. Bisection on the monotone net flow (constructor only).
inline double centre_equilibrium_pressure(const MpyeValve& v, double ps, double pa, double T) {
  if (!(v.leak_fraction > 0.0)) return 0.5 * (ps + pa);  // no leak: any pressure holds; take mid
  const auto paths = v.paths(5.0);
  double lo = pa, hi = ps;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double m = chamber_net_flow(paths.supply_a, paths.a_exhaust, v.b, ps, pa, mid, T);
    if (m > 0.0) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace plcrt::plants

#include <string>
#include <vector>

#include "plcrt/io/physics/cylinder.hpp"
#include "plcrt/runtime/diagnostics.hpp"
#include "plcrt/runtime/param.hpp"

namespace plcrt::plants {

// Parameters every valve-driven plant shares (supply, valve, exponents, substeps, seed), and
// their reading into the config structs. Registration time only.
// `scheme` names the plant's integration method in the parameter's description.
std::vector<ParamSpec> pneumatic_params(const char* substeps_default = "10", const char* scheme = "RK4");
void append_params(std::vector<ParamSpec>& to, const char* substeps_default = "10", const char* scheme = "RK4");
phys::Polytropic polytropic_from(const std::string& name);
// Reads them into a plant's config (fields supply_abs, valve, poly, energy_chambers, heat,
// device_valves, pressure_sensors, substeps, seed).
template <class Config>
void read_pneumatic_params(const ParamSet& p, Config& c) {
  c.supply_abs = p.real("supply_pressure_gauge") + phys::kAtmosphere;
  c.valve = {p.real("valve_conductance"), p.real("valve_b"), p.real("valve_leak")};
  c.poly = polytropic_from(p.text("polytropic"));
  c.energy_chambers = p.text("polytropic") == "energy";
  c.heat.h = p.real("heat_transfer");
  c.device_valves = p.text("valve_model") == "mpye";
  c.pressure_sensors = p.text("pressure_sensors") == "sde1";
  c.substeps = static_cast<int>(p.integer("substeps"));
  c.seed = static_cast<unsigned long long>(p.integer("seed"));
}

// A parameter given as one value or [forward, backward] into fwd and bwd; false with a
// diagnostic for any other length. `keep_when_empty`: [] leaves fwd and bwd as they are (a
// preset's). `who` begins the message ("emulator 'x'").
bool read_forward_backward(const ParamSet& p, const char* name, const std::string& who, bool keep_when_empty, double& fwd,
                           double& bwd, Diagnostics& d);

// The seal friction parameters static_friction, coulomb_friction, viscous_friction (each one
// value or [forward, backward]) and stribeck_speed; false with a diagnostic when the lengths are
// wrong or F_C > F_S in a direction.
bool read_friction_params(const ParamSet& p, const std::string& instance, phys::StribeckFriction& f, Diagnostics& d);

// Sets up a plant's valves and pressure sensors for substep h (fields valve, valve_device,
// device_valves, energy_chambers, poly, supply_abs, atmosphere, temperature) and returns the
// chambers' rest pressure: where a centred valve's leaks balance (the mass balance for the energy
// model and the device valve; the fixed exponents weigh in- and outflow). Start-up only.
template <class Config, int N, std::size_t S>
double setup_pneumatics(const Config& c, double h, ValveBank<N>& valves, std::array<dev::PressureSensor, S>& sensors) {
  dev::MpyeParams device = c.valve_device;
  device.flow.C_max = c.valve.C_max;
  device.flow.b = c.valve.b;
  valves.configure(c.device_valves ? ValveBank<N>::Model::Mpye : ValveBank<N>::Model::Ideal, c.valve, device, h);
  for (auto& ps : sensors) ps = dev::PressureSensor(dev::PressureSensorParams{}, h);
  if (!c.device_valves) return centre_equilibrium_pressure(c.valve, c.supply_abs, c.atmosphere, c.temperature);
  return dev::centre_equilibrium_pressure(device.flow, c.energy_chambers ? phys::Polytropic{1.0, 1.0, 1.0} : c.poly, c.supply_abs,
                                          c.atmosphere, c.temperature);
}

// The SDE1 readings (0-10 bar relative, 0-10 V, into the NI 9215) of every sensor, in gauge Pa
// into `out`; true when one was out of its range or clipped.
template <std::size_t S>
bool read_pressure_sensors(const std::array<dev::PressureSensor, S>& sensors, dev::Noise& noise, const dev::Converter& adc,
                           double atmosphere, std::span<double> out) {
  bool bad = false;
  for (std::size_t j = 0; j < S && j < out.size(); ++j) {
    bool oor = false, clip = false;
    out[j] = sensors[j].pressure(adc.quantize(sensors[j].voltage(noise, oor), &clip)) - atmosphere;
    bad = bad || oor || clip;
  }
  return bad;
}

}  // namespace plcrt::plants
