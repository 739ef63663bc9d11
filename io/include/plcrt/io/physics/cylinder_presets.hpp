#pragma once
// Parameter sets of the two rigs of the seeds. Every number's source (or "assumed") is listed in
// docs/devices.md; the short tags here say which.
#include <string>

#include "plcrt/io/devices/current_valve.hpp"
#include "plcrt/io/devices/mpye.hpp"
#include "plcrt/io/physics/cylinder.hpp"

namespace plcrt::phys {

// Festo DGC-25-500-KF-PPV-A of seed 000 (three of them drive the PH-LDR).
inline CylinderParams dgc25_500() {
  CylinderParams c;
  c.area = 4.909e-4;           // pi 0.025^2 / 4 (d = 25 mm, type code)                      [Δ]
  c.stroke = 0.5;              // "-500" (seed 000)                                           [✔]
  c.dead_volume_a = 1e-5;      // inside the 2e-6 ... 2.5e-5 m^3 range of [S7]               [assumed]
  c.dead_volume_b = 1e-5;
  c.mass = 1.1;                // slide 0.6 kg + share of the PH-LDR arm 0.5 kg               [assumed]
  c.friction.static_fwd = 45.0;   // OSP-P25 theoretical - effective force at 6 bar [S1]      [Δ analogue]
  c.friction.static_bwd = 54.0;   // +20 % backward: seed 000 says only "different"           [assumed]
  c.friction.coulomb_fwd = 0.7 * 45.0;  // F_c / F_s = 0.7                                    [assumed]
  c.friction.coulomb_bwd = 0.7 * 54.0;
  c.friction.viscous_fwd = 11.6;  // [S7] (Abed & Daher rig)                                  [◐]
  c.friction.viscous_bwd = 13.9;  // +20 % like the static part                               [assumed]
  c.friction.stribeck_velocity = 0.01;  //                                                    [assumed]
  c.friction.temp_coeff = -0.005;       // seals soften with temperature: -0.5 %/K            [assumed]
  c.friction.temp_ref = 293.15;
  c.cushion_length = 0.017;    // OSP-P25 cushion length [S1]                                 [analogue]
  c.cushion_C = 0.3e-9;        // cushion throttle, ~5 % of the valve's C                      [assumed]
  c.stop_stiffness = 1e7;      // end cap contact                                             [assumed]
  c.stop_damping = 2e3;        //                                                             [assumed]
  return c;
}

// Origa P210, 1200 mm stroke, 25 mm bore, of seed 002 (the long linear stage).
inline CylinderParams origa_p210_1200() {
  CylinderParams c;
  c.area = 4.909e-4;           // d = 25 mm (seed 002)                                        [Δ]
  c.stroke = 1.2;              // 1200 mm (seed 002)                                          [✔]
  // 4 mm inner diameter nylon tubes (seed 002), 1 m long each (assumed) + 5e-6 m^3 port volume
  // (assumed): pi 0.002^2 * 1 + 5e-6.
  c.dead_volume_a = 1.7566e-5;
  c.dead_volume_b = 1.7566e-5;
  c.mass = 47.0;               // payload 46 kg (seed 002) + carriage 1 kg (assumed)
  c.friction.static_fwd = 3.5 * 9.80665;  // "medium static friction is 3.5 kgf" (seed 002)    [✔]
  c.friction.static_bwd = 3.5 * 9.80665;  // the seed gives one value for both directions
  c.friction.coulomb_fwd = 0.7 * 3.5 * 9.80665;  //                                            [assumed]
  c.friction.coulomb_bwd = 0.7 * 3.5 * 9.80665;
  c.friction.viscous_fwd = 11.6;  // [S7]                                                     [◐]
  c.friction.viscous_bwd = 11.6;
  c.friction.stribeck_velocity = 0.01;  //                                                    [assumed]
  c.friction.temp_coeff = -0.005;       //                                                    [assumed]
  c.cushion_length = 0.017;    // OSP-P25 [S1]                                                [analogue]
  c.cushion_C = 0.3e-9;        //                                                             [assumed]
  c.stop_stiffness = 1e7;
  c.stop_damping = 2e4;
  return c;
}

// MPYE-5-1/8-HF-010-B: C_max from [S6]'s open area 3.1 mm^2 (Δ 6.2e-9 m^3/(s Pa)), b = 0.21 of
// the servo valve of [S7], overlap 2 % of the travel (assumed), leakage fractions from [S6]'s
// centre area 0.118 / 3.1 = 3.8 % (supply lands) and 2 % (exhaust lands, assumed: the seed-000
// rig shows both chambers near supply pressure at 5 V), spool omega = 100 rad/s, zeta = 0.7 [S7].
inline dev::MpyeParams mpye_5_18_hf() { return dev::MpyeParams{}; }

// The current-commanded valve of seed 002: zones from the seed, flow as the MPYE (assumed: the
// seed names no valve type), hysteresis 40 mA and dither 30 mA amplitude (assumed), 50 Hz (seed).
inline dev::CurrentValveParams current5_valve() { return dev::CurrentValveParams{}; }

}  // namespace plcrt::phys
