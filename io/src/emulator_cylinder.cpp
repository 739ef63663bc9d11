#include "plcrt/io/emulator_cylinder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "plcrt/io/physics/cylinder_presets.hpp"
#include "plcrt/io/plants/plant_util.hpp"

namespace plcrt {

namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

IoModuleType EmulatorCylinder::type() {
  IoModuleType t;
  t.name = "emulator.cylinder";
  t.summary = "one rod-less pneumatic cylinder + valve + sensors + cards, emulated on the virtual clock";
  t.doc =
      "A rod-less double-acting cylinder (Festo DGC-25-500 of seed 000 or the 1200 mm Origa P210 of seed 002) "
      "driven by a proportional valve (Festo MPYE-5-1/8-HF-010-B, 0-10 V, 5 V closed centre; or seed 002's "
      "five-zone current valve, 0-300-500-600-800 mA, 50 Hz dither), seen through an optical encoder on an NI 9411 "
      "counter (position), two Festo SDE1 sensors on an NI 9215 (p_a, p_b, absolute) and a Pt100 (temperature). "
      "read() integrates the physics over one base period in `substeps` fixed RK4 steps with the command latched by "
      "the previous write(); ISO 6358 flow (choked/subsonic/laminar), Richer-Hurmuzlu polytropic chambers with dead "
      "volumes, Stribeck friction (static/Coulomb/viscous, forward and backward), cushioned end stops. Ground truth "
      "on `true_*` channels is for metrics only. x = 0 is the chamber-A end; a command above centre (MPYE > 5 V, "
      "current < 500 mA) drives +x. Noise is seeded (own generator, restored by reset()).";
  t.reference =
      "Richer & Hurmuzlu, ASME JDSMC 122(3):416-425, 2000 (chamber model); ISO 6358 flow characteristic (MathWorks/"
      "MapleSim ISO 6358 orifice docs); seed 000 (DGC-25-500, MPYE, SDE1, NI 9215/9263/9411, 1 um encoders); seed 002 "
      "(Origa P210 1200 mm, 46 kg, 3.5 kgf, current valve, 12-bit DAC, 6 bar, 4 mm tubes); numbers and their sources: "
      "docs/devices.md";
  t.params = {
      enum_param("preset", {"dgc25_500", "origa_p210_1200"}, "cylinder parameter set").def("dgc25_500"),
      enum_param("valve", {"mpye", "current5"}, "valve: MPYE (valve_cmd in V) or seed 002's current valve (in A)").def("mpye"),
      real_param("payload_extra", "kg", "mass added to the preset's moving mass (DGC: 1.1 kg, Origa: 47 kg)").def("0 kg").at_least(0),
      real_param("supply_pressure_gauge", "Pa(g)", "supply pressure, gauge like every emulator (6 bar = 701325 Pa absolute)").def("6 bar").above(0),
      real_param("temperature", "K", "air and rig temperature (flow, friction)").def("293.15 K").range(233.15, 373.15),
      real_param("initial_position", "1", "initial slider position as a fraction of the stroke").def("0.5").range(0, 1),
      real_param("load_force", "N", "constant external force along +x").def("0 N"),
      int_param("substeps", "fixed integration steps per base period").def("10").range(1, 10000),
      int_param("seed", "seed of the sensor noise").def("1").at_least(0),
      bool_param("noise", "sensor noise and the Pt100 calibration offset on (false: quantization only)").def("true"),
      real_param("encoder_resolution", "m", "edge spacing of the linear encoder (X4)").def("1 um").above(0),
      vector_param("static_friction", "N", "breakaway force [forward, backward] or one value; [] = the preset's (docs/devices.md §3)").def("[]").at_least(0),
      vector_param("coulomb_friction", "N", "Coulomb friction [forward, backward] or one value; [] = the preset's").def("[]").at_least(0),
      vector_param("viscous_friction", "N*s/m", "viscous coefficient [forward, backward] or one value; [] = the preset's").def("[]").at_least(0),
      real_param("friction_scale", "1", "factor on all of the friction above (an uncertainty envelope's friction +-30 %)").def("1").at_least(0),
      real_param("valve_conductance", "m^3/s*Pa",
                 "sonic conductance C of a fully open valve path, ISO 6358 (6.2e-9: the [S6] area fit; an MPYE-5-1/8-HF's catalogue "
                 "700 l/min is 2.75e-8 at b = 0.3, docs/devices.md §2a)")
          .def("6.2e-9")
          .above(0),
      enum_param("polytropic", {"richer_hurmuzlu", "isothermal", "adiabatic", "energy"},
                 "chamber model: fixed exponents of Richer & Hurmuzlu 2000 (1.4 in, 1.0 out, 1.2 motion; not mass-conserving), "
                 "all 1, all 1.4, or energy: the gas temperature as a state, mass- and energy-conserving, heat exchanged with the "
                 "wall (docs/plants.md, Chambers)")
          .def("energy"),
      real_param("heat_transfer", "W/m^2*K", "convection coefficient gas-wall of the energy chamber model (assumed; plausible 10 ... 100)")
          .def("30")
          .at_least(0),
  };
  for (auto& c : common_params("safe")) t.params.push_back(std::move(c));
  t.example = {{"preset", "dgc25_500"}, {"valve", "mpye"}};
  t.factory = [](const ParamSet& p, const IoContext& ctx, Diagnostics& d) -> std::unique_ptr<IoModule> {
    const std::size_t before = d.error_count();
    auto m = std::make_unique<EmulatorCylinder>(p, ctx, d);
    if (d.error_count() != before) return nullptr;
    return m;
  };
  return t;
}

EmulatorCylinder::EmulatorCylinder(const ParamSet& p, const IoContext& ctx, Diagnostics& d)
    : ModuleBase(ctx.instance, p, ctx, d) {
  const bool origa = p.text("preset") == "origa_p210_1200";
  cyl_ = origa ? phys::origa_p210_1200() : phys::dgc25_500();
  cyl_.mass += p.real("payload_extra");
  // Friction: the preset's unless given, then scaled; each one value or [forward, backward].
  const std::string who = "I/O module '" + ctx.instance + "'";
  plants::read_forward_backward(p, "static_friction", who, true, cyl_.friction.static_fwd, cyl_.friction.static_bwd, d);
  plants::read_forward_backward(p, "coulomb_friction", who, true, cyl_.friction.coulomb_fwd, cyl_.friction.coulomb_bwd, d);
  plants::read_forward_backward(p, "viscous_friction", who, true, cyl_.friction.viscous_fwd, cyl_.friction.viscous_bwd, d);
  if (cyl_.friction.coulomb_fwd > cyl_.friction.static_fwd || cyl_.friction.coulomb_bwd > cyl_.friction.static_bwd)
    d.error(p.mark("coulomb_friction"), "I/O module '" + ctx.instance + "': coulomb_friction [" + num(cyl_.friction.coulomb_fwd) + ", " +
                                            num(cyl_.friction.coulomb_bwd) + "] N exceeds static_friction [" + num(cyl_.friction.static_fwd) +
                                            ", " + num(cyl_.friction.static_bwd) + "] N in a direction; expected F_C <= F_S");
  if (const double fsc = p.real("friction_scale"); fsc != 1.0) {
    for (double* f : {&cyl_.friction.static_fwd, &cyl_.friction.static_bwd, &cyl_.friction.coulomb_fwd, &cyl_.friction.coulomb_bwd,
                      &cyl_.friction.viscous_fwd, &cyl_.friction.viscous_bwd})
      *f *= fsc;
  }
  {
    const std::string law = p.text("polytropic");
    cyl_.energy = law == "energy";
    if (law == "isothermal") cyl_.poly = {1.0, 1.0, 1.0};
    if (law == "adiabatic") cyl_.poly = {1.4, 1.4, 1.4};
    cyl_.heat.h = p.real("heat_transfer");
  }
  current_ = p.text("valve") == "current5";
  substeps_ = static_cast<int>(p.integer("substeps"));
  period_ = ctx.base_period;
  h_ = period_ / substeps_;
  // The explicit RK4 of the chamber equation is stable for h * lambda < 2.78; lambda of the
  // laminar region at the smallest chamber is ~4e3 1/s for these presets, so h must stay below
  // ~0.5 ms; report instead of running an unstable emulator.
  if (h_ > 5e-4) {
    d.error(p.mark("substeps"), "I/O module '" + ctx.instance + "': substep " + num(h_) + " s (base period " + num(period_) +
                                    " s / " + std::to_string(substeps_) +
                                    " substeps) is too long for the pneumatic chambers; expected at most 0.5 ms: raise substeps to " +
                                    std::to_string(static_cast<int>(std::ceil(period_ / 5e-4))) + " or more");
  }
  env_.p_supply = p.real("supply_pressure_gauge") + phys::kAtmosphere;  // the chamber model is absolute
  env_.p_exhaust = phys::kAtmosphere;
  env_.temperature = p.real("temperature");
  env_.force_ext = p.real("load_force");
  dev::MpyeParams mp = phys::mpye_5_18_hf();
  dev::CurrentValveParams cp = phys::current5_valve();
  mp.flow.C_max = p.real("valve_conductance");
  cp.flow.C_max = p.real("valve_conductance");
  mpye_ = dev::MpyeValve(mp, h_);
  cvalve_ = dev::CurrentValve(cp, h_);
  // NI 9263 drives the MPYE (seed 000); the 12-bit DAC of seed 002 drives the current valve,
  // full scale 1 A (assumed).
  dac_ = current_ ? dev::dac12(1.0) : dev::ni9263_dac();
  adc_ = dev::ni9215_adc();
  enc_.resolution = p.real("encoder_resolution");
  const bool noisy = p.boolean("noise");
  dev::PressureSensorParams sp;
  if (!noisy) sp.noise_sigma = 0.0;
  ps_a_ = dev::PressureSensor(sp, h_);
  ps_b_ = dev::PressureSensor(sp, h_);
  dev::TemperatureSensorParams tp;
  if (!noisy) {
    tp.noise_sigma = 0.0;
    tp.calibration_offset = false;
  }
  ts_ = dev::TemperatureSensor(tp);
  noise_ = dev::Noise(static_cast<std::uint64_t>(p.integer("seed")));
  // With energy chambers the centre equilibrium is the mass balance (the gas at the wall's
  // temperature), with the fixed exponents it weighs in- and outflow by alpha_in, alpha_out.
  p_centre_ = dev::centre_equilibrium_pressure(current_ ? cp.flow : mp.flow, cyl_.energy ? phys::Polytropic{1.0, 1.0, 1.0} : cyl_.poly,
                                          env_.p_supply, env_.p_exhaust, env_.temperature);
  x0_ = {p.real("initial_position") * cyl_.stroke, 0.0, p_centre_, p_centre_, env_.temperature, env_.temperature};
  u_safe_ = current_ ? dev::CurrentValve::centre(cp) : mp.u_centre;
  const char* u = current_ ? "A" : "V";
  c_cmd_ = add_out("valve_cmd", 1, u,
                   current_ ? "valve coil current (12-bit DAC, 0-1 A; 500-600 mA closed)" : "MPYE setpoint (NI 9263; 5 V closed centre)",
                   u_safe_);
  c_pos_ = add_in("position", 1, "m", "slider position from the encoder (NI 9411 counter, quantized)");
  c_pa_ = add_in("p_a", 1, "Pa", "chamber A pressure, absolute (SDE1 -> NI 9215)");
  c_pb_ = add_in("p_b", 1, "Pa", "chamber B pressure, absolute (SDE1 -> NI 9215)");
  c_temp_ = add_in("temperature", 1, "K", "ambient temperature (Pt100 class A)");
  c_tpos_ = add_in("true_position", 1, "m", "ground truth: slider position (metrics only)");
  c_tvel_ = add_in("true_velocity", 1, "m/s", "ground truth: slider velocity (metrics only)");
  c_tpa_ = add_in("true_p_a", 1, "Pa", "ground truth: chamber A pressure, absolute (metrics only)");
  c_tpb_ = add_in("true_p_b", 1, "Pa", "ground truth: chamber B pressure, absolute (metrics only)");
  c_tcmd_ = add_in("true_valve_cmd", 1, u, "ground truth: the command reaching the valve after the DAC (metrics only)");
  c_tspool_ = add_in("true_spool", 1, "1", "ground truth: normalised spool position, +1 = fully open towards +x");
  c_tpmin_ = add_in("true_p_min", 1, "Pa", "ground truth: the lower of the two chamber pressures now (for p_min metrics)");
  c_tpmax_ = add_in("true_p_max", 1, "Pa", "ground truth: the higher of the two chamber pressures now (for p_max metrics)");
  finish_channels(p);
  on_reset();
}

void EmulatorCylinder::on_reset() {
  x_ = x0_;
  mpye_.reset();
  cvalve_.reset();
  noise_.reset();
  ps_a_.reset(x0_.pa);
  ps_b_.reset(x0_.pb);
  ts_.reset(noise_, env_.temperature);
  u_ = u_safe_;
  started_ = false;
}

void EmulatorCylinder::apply(const ScanInfo& si) {
  (void)si;
  bool clipped = false;
  u_ = dac_.quantize(cmd(c_cmd_), &clipped);
  // The MPYE's setpoint input spans 0-10 V; beyond it the valve saturates (out of range).
  const bool beyond = !current_ && (u_ < 0.0 || u_ > 10.0);
  if (clipped || beyond) set_health(c_cmd_, Health::OutOfRange);
}

void EmulatorCylinder::sample(const ScanInfo& si) {
  if (started_) {
    const double t0 = si.t - period_;
    for (int j = 0; j < substeps_; ++j) {
      if (current_) {
        cvalve_.step(u_, t0 + j * h_);
        env_.ports = cvalve_.ports();
      } else {
        mpye_.step(u_);
        env_.ports = mpye_.ports();
      }
      x_ = phys::cylinder_step(cyl_, env_, x_, h_);
      ps_a_.step(x_.pa);
      ps_b_.step(x_.pb);
    }
  }
  started_ = true;
  in(c_pos_)[0] = enc_.position(enc_.count(x_.x));
  bool oor = false, clip = false;
  in(c_pa_)[0] = ps_a_.pressure(adc_.quantize(ps_a_.voltage(noise_, oor), &clip));
  if (oor || clip) set_health(c_pa_, Health::OutOfRange);
  in(c_pb_)[0] = ps_b_.pressure(adc_.quantize(ps_b_.voltage(noise_, oor), &clip));
  if (oor || clip) set_health(c_pb_, Health::OutOfRange);
  in(c_temp_)[0] = ts_.read(env_.temperature, noise_);
  in(c_tpos_)[0] = x_.x;
  in(c_tvel_)[0] = x_.v;
  in(c_tpa_)[0] = x_.pa;
  in(c_tpb_)[0] = x_.pb;
  in(c_tcmd_)[0] = u_;
  in(c_tpmin_)[0] = std::min(x_.pa, x_.pb);
  in(c_tpmax_)[0] = std::max(x_.pa, x_.pb);
  in(c_tspool_)[0] = current_ ? cvalve_.spool() : mpye_.spool();
}

std::vector<std::pair<std::string, std::string>> EmulatorCylinder::derived() const {
  return {{"moving mass", num(cyl_.mass) + " kg"},
          {"piston area", num(cyl_.area) + " m^2"},
          {"stroke", num(cyl_.stroke) + " m"},
          {"substep", num(h_) + " s"},
          {"centre equilibrium pressure", num(p_centre_) + " Pa"},
          {"breakaway force fwd/bwd", num(cyl_.friction.static_fwd * phys::friction_scale(cyl_.friction, env_.temperature)) + " / " +
                                          num(cyl_.friction.static_bwd * phys::friction_scale(cyl_.friction, env_.temperature)) + " N"},
          {"command DAC LSB", num(dac_.lsb) + (current_ ? " A" : " V")},
          {"pressure LSB", num(adc_.lsb / 10.0 * 10e5) + " Pa"}};
}

}  // namespace plcrt
