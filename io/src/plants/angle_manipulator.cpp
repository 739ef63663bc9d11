#include "plcrt/io/plants/angle_manipulator.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "plcrt/io/plants/plant_util.hpp"

namespace plcrt::plants {

namespace {
// The hand constructor's unused Diagnostics: a temporary living until the delegated constructor
// returns (ModuleBase reports nothing into it).
Diagnostics& scratch(Diagnostics&& d) { return d; }
}  // namespace

AngleManipulatorPlant::AngleManipulatorPlant(std::string name, const AngleManipulatorConfig& cfg, double base_period)
    : AngleManipulatorPlant(name, cfg, ParamSet{}, IoContext{name, {}, base_period, {}}, scratch(Diagnostics{})) {}

AngleManipulatorPlant::AngleManipulatorPlant(std::string name, const AngleManipulatorConfig& cfg, const ParamSet& p,
                                             const IoContext& ctx, Diagnostics& d)
    : ModuleBase(std::move(name), p, ctx, d), cfg_(cfg), base_period_(ctx.base_period), wall_(cfg.cylinder.area) {
  ch_cmd_ = add_out("valve_cmd", 2, "V", "MPYE setpoints of the two cylinders, 5 V = centre", 5.0);
  ch_angle_ = add_in("angle", 1, "rad", "arm angle from the encoder (quantized)");
  ch_pressure_ = add_in("pressure", 4, "Pa", "gauge pressures A1 B1 A2 B2");
  ch_true_angle_ = add_in("true_angle", 1, "rad", "ground truth angle");
  ch_true_rate_ = add_in("true_rate", 1, "rad/s", "ground truth angular rate");
  finish_channels(p);
  const double h = base_period_ / std::max(1, cfg_.substeps);
  sensor_noise_ = dev::Noise(cfg_.seed + 0x5DE1);  // its own stream: the other noise stays as it was
  const double peq = setup_pneumatics(cfg_, h, valves_, sensors_);
  x0_ << cfg_.initial_angle, 0.0, peq, peq, peq, peq, cfg_.temperature, cfg_.temperature, cfg_.temperature, cfg_.temperature;
  on_reset();
}

void AngleManipulatorPlant::on_reset() {
  x_ = x0_;
  u_ = {5.0, 5.0};
  lost_ = false;
  valves_.reset();
  for (int j = 0; j < 4; ++j) sensors_[static_cast<std::size_t>(j)].reset(x_[2 + j]);
  sensor_noise_.reset();
}

void AngleManipulatorPlant::derivative(const State& x, State& dx, double* applied) const {
  const CylinderGeometry& c = cfg_.cylinder;
  const double phi = x[0], w = x[1], l = cfg_.lever;
  const double s = 0.5 * c.stroke + l * phi;  // piston position of both cylinders
  const double sdot = l * w;
  // End stops of the cylinders, reflected to the shaft (penalty spring-damper, assumed).
  // Damping sized for the large reflected mass J/l^2 (~1400 kg with the defaults): zeta ~ 0.7.
  EndStops stops{0.0, c.stroke, 2e6, 5e4};
  double torque = 0.0;
  const double T = cfg_.temperature;
  const double sq = std::sqrt(phys::kRefTemperature / T);  // once, not in each of the 8 flows
  for (int j = 0; j < 2; ++j) {
    const double pA = x[2 + 2 * j], pB = x[3 + 2 * j];
    const phys::ValvePorts pt = valves_.ports(j, u_[j]);
    const double VA = c.volume_a(s), VB = c.volume_b(s);
    if (cfg_.energy_chambers) {
      const double TA = x[6 + 2 * j], TB = x[7 + 2 * j];
      // As the PH-LDR: the inflows' sqrt(T0/T) once, each chamber's once, the wall's constant once.
      const phys::ChamberFlows fa = chamber_port_flows_at(pt.pa, pt.ar, cfg_.supply_abs, cfg_.atmosphere, T, sq, pA,
                                                          std::sqrt(phys::kRefTemperature / TA));
      const phys::ChamberFlows fb = chamber_port_flows_at(pt.pb, pt.br, cfg_.supply_abs, cfg_.atmosphere, T, sq, pB,
                                                          std::sqrt(phys::kRefTemperature / TB));
      const phys::ChamberRates ra = phys::chamber_energy_rates(pA, TA, VA, c.area * sdot, fa, cfg_.heat.h * wall_.at(VA) * (T - TA));
      const phys::ChamberRates rb = phys::chamber_energy_rates(pB, TB, VB, -c.area * sdot, fb, cfg_.heat.h * wall_.at(VB) * (T - TB));
      dx[2 + 2 * j] = ra.dp;
      dx[3 + 2 * j] = rb.dp;
      dx[6 + 2 * j] = ra.dT;
      dx[7 + 2 * j] = rb.dT;
    } else {
      const double mA = phys::orifice_flow_at(pt.pa, cfg_.supply_abs, pA, sq) - phys::orifice_flow_at(pt.ar, pA, cfg_.atmosphere, sq);
      const double mB = phys::orifice_flow_at(pt.pb, cfg_.supply_abs, pB, sq) - phys::orifice_flow_at(pt.br, pB, cfg_.atmosphere, sq);
      dx[2 + 2 * j] = phys::chamber_pressure_rate(pA, VA, c.area * sdot, mA, T, cfg_.poly);
      dx[3 + 2 * j] = phys::chamber_pressure_rate(pB, VB, -c.area * sdot, mB, T, cfg_.poly);
      dx[6 + 2 * j] = 0.0;
      dx[7 + 2 * j] = 0.0;
    }
    torque += l * ((pA - pB) * c.area + stops.force(s, sdot));
  }
  // Seal friction of the two cylinders at the piston speed, reflected to the shaft: sliding by
  // the Stribeck curve, and at rest (w == 0 exactly) whatever holds the arm up to breakaway.
  const double drive = torque - cfg_.viscous * w;
  if (applied) *applied = drive;
  // Without seal friction (all set to 0) the term is left out, not added as a zero, so a
  // frictionless arm computes exactly eq (2.1.1).
  const double f = cfg_.friction.static_fwd > 0.0 || cfg_.friction.static_bwd > 0.0 || cfg_.friction.coulomb_fwd > 0.0 ||
                           cfg_.friction.coulomb_bwd > 0.0 || cfg_.friction.viscous_fwd > 0.0 || cfg_.friction.viscous_bwd > 0.0
                       ? 2.0 * l * phys::friction_force(cfg_.friction, sdot, drive / (2.0 * l), T)
                       : 0.0;
  dx[0] = w;
  dx[1] = (drive + f) / cfg_.inertia();  // seed 002 eq (2.1.1), f = c phi'/J, plus seal friction
}

bool AngleManipulatorPlant::advance(double dt) {
  const int n = std::max(1, cfg_.substeps);
  const double h = dt / n;
  const double fs_fwd = 2.0 * cfg_.lever * cfg_.friction.static_fwd * phys::friction_scale(cfg_.friction, cfg_.temperature);
  const double fs_bwd = 2.0 * cfg_.lever * cfg_.friction.static_bwd * phys::friction_scale(cfg_.friction, cfg_.temperature);
  State k1, k2, k3, k4;
  for (int i = 0; i < n; ++i) {
    valves_.step(u_.data());
    const double w0 = x_[1];
    derivative(x_, k1);
    derivative(x_ + 0.5 * h * k1, k2);
    derivative(x_ + 0.5 * h * k2, k3);
    derivative(x_ + h * k3, k4);
    x_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    // Stiction (as phys::cylinder_step): a rate that crossed zero while the driving torque is
    // within the breakaway torque of that direction stops exactly, so friction holds the arm.
    if ((fs_fwd > 0.0 || fs_bwd > 0.0) && ((w0 > 0.0 && x_[1] <= 0.0) || (w0 < 0.0 && x_[1] >= 0.0))) {
      State probe = x_, dprobe;
      probe[1] = 0.0;
      double drive = 0.0;
      derivative(probe, dprobe, &drive);
      if (drive <= fs_fwd && drive >= -fs_bwd) x_[1] = 0.0;
    }
    if (cfg_.pressure_sensors)
      for (int j = 0; j < 4; ++j) sensors_[static_cast<std::size_t>(j)].step(x_[2 + j]);
  }
  return x_.allFinite();
}

// The command image is sanitised by ModuleBase (finite: the diagram's value, or the policy's).
void AngleManipulatorPlant::apply(const ScanInfo&) {
  for (int j = 0; j < 2; ++j) {
    const double v = cmd(ch_cmd_, j);
    if (v < 0.0 || v > 10.0) set_health(ch_cmd_, Health::OutOfRange);
    u_[j] = valves_.command(std::clamp(v, 0.0, 10.0));
  }
}

void AngleManipulatorPlant::sample(const ScanInfo&) {
  if (!lost_ && !advance(base_period_)) {
    // Non-finite state: the plant is lost; the fault policy acts on valve_cmd from the next write.
    lost_ = true;
    mark_device_fault(ch_cmd_, Health::Lost);
    x_ = x0_;
  }
  std::span<double> a = in(ch_angle_), pr = in(ch_pressure_), ta = in(ch_true_angle_), tr = in(ch_true_rate_);
  if (a.empty() || pr.size() < 4 || ta.empty() || tr.empty()) return;
  const double step = 2.0 * std::numbers::pi / cfg_.encoder_counts;
  a[0] = step * std::round(x_[0] / step);
  ta[0] = x_[0];
  tr[0] = x_[1];
  for (std::size_t i = 0; i < 4; ++i) pr[i] = x_[2 + static_cast<int>(i)] - cfg_.atmosphere;
  if (cfg_.pressure_sensors) {
    if (read_pressure_sensors(sensors_, sensor_noise_, adc_, cfg_.atmosphere, pr)) set_health(ch_pressure_, Health::OutOfRange);
  }
}

IoModuleType angle_manipulator_type() {
  IoModuleType t;
  t.name = "emulator.angle_manipulator";
  t.summary = "angle manipulator of seed 002 §2: arm driven by two double-acting cylinders through a gear";
  t.doc =
      "Output channels: valve_cmd (2, V, safe 5 V; fault_policy on a non-finite command or a lost state). Input "
      "channels: angle (rad, encoder quantized), pressure (4, Pa gauge), true_angle, true_rate, health (1 + 5: "
      "module, then valve_cmd angle pressure true_angle true_rate; 4 = lost after a non-finite state). Horizontal arm of length L with mass m at its end, "
      "pinion lever l, two double-acting cylinders on MPYE valves (ISO 6358), chambers by Richer & Hurmuzlu "
      "2000; linearized this is seed 002 eq (2.1.1) with V = one chamber volume at mid-stroke.";
  t.reference = "seed 002 §2.1, eqs (2.1.1)-(2.1.3), Fig. 1; Richer & Hurmuzlu 2000; ISO 6358; devices-facts §2";
  t.params = {
      real_param("mass", "kg", "gripper + object mass m (assumed)").def("5 kg").above(0),
      real_param("arm_length", "m", "arm length L (assumed)").def("0.5 m").above(0),
      real_param("arm_inertia", "kg*m^2", "inertia beyond m L^2 (assumed 0)").def("0").at_least(0),
      real_param("lever", "m", "gear lever l (pinion radius, assumed)").def("30 mm").above(0),
      real_param("bore", "m", "cylinder bore (assumed)").def("32 mm").above(0),
      real_param("stroke", "m", "cylinder stroke (assumed)").def("100 mm").above(0),
      real_param("dead_volume", "m^3", "dead volume per chamber (assumed)").def("1e-5").above(0),
      real_param("viscous", "N*m*s", "viscous friction torque coefficient, f = c phi'/J (assumed)").def("0.5").at_least(0),
      vector_param("static_friction", "N", "breakaway force of each cylinder's seals, [forward, backward] or one value (forward = +angle; assumed, plausible 30 ... 80 N for a 32 mm bore)").def("50 N").at_least(0),
      vector_param("coulomb_friction", "N", "Coulomb friction of each cylinder, [forward, backward] or one value (assumed, plausible 20 ... 60 N)").def("40 N").at_least(0),
      vector_param("viscous_friction", "N*s/m", "viscous friction of each cylinder's piston, [forward, backward] or one value").def("0").at_least(0),
      real_param("stribeck_speed", "m/s", "Stribeck speed v_s of the seals (assumed)").def("0.01").above(0),
      real_param("temperature", "K", "gas temperature").def("20 degC").range(263.15, 333.15),
      real_param("initial_angle", "rad", "initial angle (0 = mid-stroke)").def("0 deg"),
      real_param("encoder_counts", "1", "encoder counts per revolution (assumed)").def("40000").above(0),
  };
  append_params(t.params);
  // Default "fault": a plant whose state became non-finite cannot be continued meaningfully.
  for (auto& c : ModuleBase::common_params("fault")) t.params.push_back(std::move(c));
  t.example = {{"mass", "5 kg"}};
  t.factory = [](const ParamSet& p, const IoContext& c, Diagnostics& d) -> std::unique_ptr<IoModule> {
    AngleManipulatorConfig cfg;
    cfg.mass = p.real("mass");
    cfg.arm_length = p.real("arm_length");
    cfg.arm_inertia = p.real("arm_inertia");
    cfg.lever = p.real("lever");
    const double bore = p.real("bore");
    cfg.cylinder = {std::numbers::pi * bore * bore / 4.0, p.real("stroke"), p.real("dead_volume")};
    cfg.viscous = p.real("viscous");
    bool ok = read_friction_params(p, c.instance, cfg.friction, d);
    cfg.temperature = p.real("temperature");
    cfg.initial_angle = p.real("initial_angle");
    cfg.encoder_counts = p.real("encoder_counts");
    read_pneumatic_params(p, cfg);
    if (std::abs(cfg.initial_angle) > cfg.angle_limit()) {
      char b[200];
      std::snprintf(b, sizeof b, "emulator '%s': initial_angle %.4g rad is beyond the stroke; expected |angle| <= %.4g rad (stroke/2 / lever)",
                    c.instance.c_str(), cfg.initial_angle, cfg.angle_limit());
      d.error(p.mark("initial_angle"), b);
      ok = false;
    }
    if (!(c.base_period > 0.0)) {
      d.error(c.mark, "emulator '" + c.instance + "': base period must be > 0");
      ok = false;
    }
    if (!ok) return nullptr;
    return std::make_unique<AngleManipulatorPlant>(c.instance, cfg, p, c, d);
  };
  return t;
}

}  // namespace plcrt::plants
