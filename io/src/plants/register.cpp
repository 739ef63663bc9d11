// Registration of the multi-body plant emulators (module types, parameters with their sources,
// factories that validate every parameter and report with its file:line:col).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "plcrt/io/plants/angle_manipulator.hpp"
#include "plcrt/io/plants/muscle_platform.hpp"
#include "plcrt/io/plants/ph_ldr.hpp"
#include "plcrt/io/plants/plant_util.hpp"
#include "plcrt/io/plants/plants.hpp"
#include "plcrt/io/standard.hpp"

namespace plcrt {
namespace {

using plants::Vec3;

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::vector<ParamSpec> friction_params(const char* fs, const char* fc) {
  return {
      vector_param("static_friction", "N", "Stribeck static (breakaway) friction F_S, one value or [forward, backward] (assumed; OSP-P25 ≈45 N [S1])").def(fs).at_least(0),
      vector_param("coulomb_friction", "N", "Stribeck Coulomb friction F_C, one value or [forward, backward] (assumed)").def(fc).at_least(0),
      real_param("stribeck_speed", "m/s", "Stribeck speed v_s (assumed)").def("0.01").above(0),
      vector_param("viscous_friction", "N*s/m", "viscous coefficient, one value or [forward, backward] (11.6 N s/m example rig [S7])").def("11.6").at_least(0),
  };
}

void append(std::vector<ParamSpec>& a, std::vector<ParamSpec> b) {
  for (auto& s : b) a.push_back(std::move(s));
}

// ---------------------------------------------------------------------------------------------
IoModuleType ph_ldr_type() {
  IoModuleType t;
  t.name = "emulator.ph_ldr";
  t.summary = "PH-LDR of seed 000: three rod-less cylinders on MPYE valves driving a linear delta robot";
  t.doc =
      "Output channels: valve_cmd (3, V, 0..10 V, safe 5 V = closed centre; fault_policy on a non-finite command "
      "or a lost state). Input channels: q (3, m, encoder quantized), temperature (K), pressure (6, Pa gauge), "
      "true_q, true_p (platform x y z), true_qdot, health (1 + 7: module, then valve_cmd q temperature pressure "
      "true_q true_p true_qdot; 4 = lost after a non-finite state). "
      "Coupled dynamics of three carriages and a translating platform through the delta kinematics (seed 000 "
      "eqs 1-23, h32 of eq 20 corrected): (m_c I + m_P K^T K) q'' = F - m_P K^T (K' q' + g e_z), K = dp/dq, "
      "half of each arm's mass lumped to its carriage and half to the platform. Chambers: Richer & Hurmuzlu "
      "2000 energy equation, ISO 6358 valve flow, Stribeck friction with stick/slip, penalty end stops. "
      "read() integrates one base period in fixed substeps of Heun's method (default 4: 0.25 ms at 1 kHz; the "
      "error against a reference integration is in docs/plants.md) with the commands latched at the previous write().";
  t.reference =
      "seed 000 (PH-LDR, Table 1: r = 60 mm, l = 670 mm, stroke 500 mm); E. Richer, Y. Hurmuzlu, ASME JDSMC "
      "122(3):416-425, 2000; ISO 6358 (C, b); devices-facts §1, §2, §6";
  t.params = {
      real_param("temperature", "K", "ambient and gas temperature (seed 000 experiments at 24 and 28 degC)").def("24 degC").range(263.15, 333.15),
      real_param("payload", "kg", "mass carried by the platform").def("0 kg").range(0.0, 20.0),
      vector_param("initial_p", "m", "initial platform position x y z (z < 0 below the base)").def("[0, 0, -0.6425]"),
      real_param("platform_mass", "kg", "platform mass without payload (assumed)").def("0.5 kg").above(0),
      real_param("arm_mass", "kg", "mass of one arm (assumed)").def("0.15 kg").at_least(0),
      real_param("carriage_mass", "kg", "slider + carriage per axis (assumed; DGC slide mass not found)").def("0.9 kg").above(0),
      real_param("dead_volume", "m^3", "dead volume per chamber incl. tubing (assumed within [S7] range)").def("2.5e-5").above(0),
      real_param("friction_temp_coeff", "1/K", "relative friction change per K above 24 degC (assumed)").def("0.01").range(0.0, 0.05),
      real_param("encoder_resolution", "m", "encoder resolution (seed 000 §2: 1 um)").def("0.001 mm").at_least(0),
      real_param("temperature_noise", "K", "std dev of the temperature reading (assumed, Pt100 class A band)").def("0.05").at_least(0),
  };
  append(t.params, friction_params("50 N", "35 N"));
  plants::append_params(t.params, "4", "Heun");
  // Default "fault": a plant whose state became non-finite cannot be continued meaningfully.
  append(t.params, ModuleBase::common_params("fault"));
  t.example = {{"temperature", "24 degC"}, {"payload", "0.5 kg"}};
  t.factory = [](const ParamSet& p, const IoContext& c, Diagnostics& d) -> std::unique_ptr<IoModule> {
    plants::PhLdrConfig cfg;
    cfg.temperature = p.real("temperature");
    cfg.masses.platform = p.real("platform_mass") + p.real("payload");
    cfg.masses.arm = p.real("arm_mass");
    cfg.masses.carriage = p.real("carriage_mass");
    cfg.cylinder.dead_volume = p.real("dead_volume");
    cfg.friction_temp_coeff = p.real("friction_temp_coeff");
    cfg.encoder_resolution = p.real("encoder_resolution");
    cfg.temperature_noise = p.real("temperature_noise");
    bool ok = plants::read_friction_params(p, c.instance, cfg.friction, d);
    cfg.friction.temp_ref = 297.15;  // the PH-LDR scales friction itself (friction_temp_coeff)
    plants::read_pneumatic_params(p, cfg);
    const auto& ip = p.vec("initial_p");
    if (ip.size() != 3) {
      d.error(p.mark("initial_p"), "emulator '" + c.instance + "': initial_p has " + std::to_string(ip.size()) +
                                       " elements; expected 3 (x, y, z)");
      return nullptr;
    }
    cfg.initial_p = Vec3(ip[0], ip[1], ip[2]);
    Vec3 q;
    if (!plants::ldr_ik(cfg.geometry, cfg.initial_p, q) || !(cfg.initial_p[2] < 0.0)) {
      d.error(p.mark("initial_p"), "emulator '" + c.instance + "': initial_p [" + fmt(ip[0]) + ", " + fmt(ip[1]) +
                                       ", " + fmt(ip[2]) + "] m is out of reach of arms of l = 0.67 m; expected a "
                                       "point below the base (z < 0) within the workspace");
      ok = false;
    } else {
      for (int i = 0; i < 3; ++i) {
        if (q[i] < cfg.q_min || q[i] > cfg.cylinder.stroke) {
          d.error(p.mark("initial_p"), "emulator '" + c.instance + "': initial_p needs q" + std::to_string(i + 1) +
                                           " = " + fmt(q[i]) + " m; expected every carriage within [" +
                                           fmt(cfg.q_min) + ", " + fmt(cfg.cylinder.stroke) + "] m");
          ok = false;
        }
      }
    }
    if (!(c.base_period > 0.0)) {
      d.error(c.mark, "emulator '" + c.instance + "': base period " + fmt(c.base_period) + " s; expected > 0");
      ok = false;
    }
    if (!ok) return nullptr;
    return std::make_unique<plants::PhLdrPlant>(c.instance, cfg, p, c, d);
  };
  return t;
}

}  // namespace

void register_plant_modules(IoRegistry& r) {
  r.add(ph_ldr_type());
  r.add(plants::angle_manipulator_type());
  r.add(plants::muscle_platform_type());
}

}  // namespace plcrt
