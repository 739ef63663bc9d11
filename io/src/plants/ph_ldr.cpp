#include "plcrt/io/plants/ph_ldr.hpp"

#include <cmath>
#include <string>

#include "plcrt/io/plants/plant_util.hpp"

namespace plcrt::plants {

namespace {
// The hand constructor's unused Diagnostics: a temporary living until the delegated constructor
// returns (ModuleBase reports nothing into it).
Diagnostics& scratch(Diagnostics&& d) { return d; }
}  // namespace

PhLdrPlant::PhLdrPlant(std::string name, const PhLdrConfig& cfg, double base_period)
    : PhLdrPlant(name, cfg, ParamSet{}, IoContext{name, {}, base_period, {}}, scratch(Diagnostics{})) {}

PhLdrPlant::PhLdrPlant(std::string name, const PhLdrConfig& cfg, const ParamSet& p, const IoContext& ctx, Diagnostics& d)
    : ModuleBase(std::move(name), p, ctx, d), cfg_(cfg), base_period_(ctx.base_period), wall_(cfg.cylinder.area), rng_(cfg.seed) {
  ch_cmd_ = add_out("valve_cmd", 3, "V", "MPYE setpoints, 0..10 V, 5 V = closed centre (safe value)", 5.0);
  ch_q_ = add_in("q", 3, "m", "carriage positions from the 1 um encoders (quantized)");
  ch_temp_ = add_in("temperature", 1, "K", "ambient temperature reading (seeded noise)");
  ch_pressure_ = add_in("pressure", 6, "Pa", "chamber gauge pressures A1 B1 A2 B2 A3 B3 (SDE1 sensors, unquantized)");
  ch_true_q_ = add_in("true_q", 3, "m", "ground truth carriage positions");
  ch_true_p_ = add_in("true_p", 3, "m", "ground truth platform position x y z");
  ch_true_qdot_ = add_in("true_qdot", 3, "m/s", "ground truth carriage velocities");
  finish_channels(p);
  // The seed's temperature effect (seed 000 §4: the NNPC compensates 24 vs 28 degC) is taken as
  // friction of the seals falling linearly with temperature (coefficient assumed); the flow's
  // own sqrt(T0/T) dependence comes from ISO 6358.
  friction_scale_ = std::max(0.0, 1.0 - cfg_.friction_temp_coeff * (cfg_.temperature - 297.15));

  Vec3 q0;
  ldr_ik(cfg_.geometry, cfg_.initial_p, q0);  // reachability checked by the factory
  const double h = base_period_ / std::max(1, cfg_.substeps);
  sensor_noise_ = dev::Noise(cfg_.seed + 0x5DE1);  // its own stream: the other noise stays as it was
  const double peq = setup_pneumatics(cfg_, h, valves_, sensors_);
  x0_.setZero();
  x0_.segment<3>(0) = q0;
  x0_.segment<3>(6).setConstant(peq);
  x0_.segment<3>(9).setConstant(peq);
  // At the centre equilibrium with energy chambers the gas has the wall's temperature.
  x0_.segment<6>(18).setConstant(cfg_.temperature);
  on_reset();
}

void PhLdrPlant::on_reset() {
  x_ = x0_;
  ldr_fk(cfg_.geometry, x_.segment<3>(0), p_);
  u_ = Vec3::Constant(5.0);
  const bool can_stick = std::min(cfg_.friction.static_fwd, cfg_.friction.static_bwd) * friction_scale_ > 0.0;
  stuck_ = {can_stick, can_stick, can_stick};
  slide_dir_ = {0.0, 0.0, 0.0};
  lost_ = false;
  valves_.reset();
  for (int j = 0; j < 6; ++j) sensors_[static_cast<std::size_t>(j)].reset(x_[6 + (j % 2) * 3 + j / 2]);
  sensor_noise_.reset();
  rng_.seed(cfg_.seed);
  noise_.reset();
}

std::vector<std::pair<std::string, std::string>> PhLdrPlant::derived() const {
  const Vec3 q0 = x0_.segment<3>(0);
  return {{"initial_q", "[" + std::to_string(q0[0]) + ", " + std::to_string(q0[1]) + ", " + std::to_string(q0[2]) + "]"},
          {"centre_pressure", std::to_string(x0_[6]) + " Pa (abs)"},
          {"friction_scale", std::to_string(friction_scale_)},
          {"substep", std::to_string(base_period_ / cfg_.substeps) + " s"}};
}

// Cylinder forces (pressure + end stop) and chamber rates, no friction, through the valves' ports
// of the current substep (ports_).
bool PhLdrPlant::generalized_force(const State& x, AxisRates& r) const {
  const CylinderGeometry& c = cfg_.cylinder;
  EndStops stops{cfg_.q_min, c.stroke, 2e6, 2e3};
  const double T = cfg_.temperature;
  const double sq = std::sqrt(phys::kRefTemperature / T);  // once, not in each of the 12 flows
  for (int i = 0; i < 3; ++i) {
    const double s = x[i], v = x[3 + i], pA = x[6 + i], pB = x[9 + i];
    const phys::ValvePorts& pt = ports_[static_cast<std::size_t>(i)];
    // The slider may travel into the penalty zone of an end stop; the chamber volumes are kept
    // positive there (the dead volume is much larger than the penetration).
    const double VA = c.volume_a(s), VB = c.volume_b(s);
    if (!(VA > 0.0) || !(VB > 0.0)) return false;
    if (cfg_.energy_chambers) {
      // Each flow at its upstream temperature: supply and atmosphere at ambient, the chamber's own.
      const double TA = x[18 + i], TB = x[21 + i];
      // sqrt(T0 / T) of the inflows (ambient) once per call, of each chamber's outflows once per
      // chamber, the wall's constant part once (ChamberWall): the same values as
      // chamber_port_flows and wall_area compute.
      const phys::ChamberFlows fa = chamber_port_flows_at(pt.pa, pt.ar, cfg_.supply_abs, cfg_.atmosphere, T, sq, pA,
                                                          std::sqrt(phys::kRefTemperature / TA));
      const phys::ChamberFlows fb = chamber_port_flows_at(pt.pb, pt.br, cfg_.supply_abs, cfg_.atmosphere, T, sq, pB,
                                                          std::sqrt(phys::kRefTemperature / TB));
      const double QA = cfg_.heat.h * wall_.at(VA) * (T - TA);
      const double QB = cfg_.heat.h * wall_.at(VB) * (T - TB);
      const phys::ChamberRates ra = phys::chamber_energy_rates(pA, TA, VA, c.area * v, fa, QA);
      const phys::ChamberRates rb = phys::chamber_energy_rates(pB, TB, VB, -c.area * v, fb, QB);
      r.mA[i] = fa.net();
      r.mB[i] = fb.net();
      r.dpA[i] = ra.dp;
      r.dpB[i] = rb.dp;
      r.dTA[i] = ra.dT;
      r.dTB[i] = rb.dT;
    } else {
      r.mA[i] = phys::orifice_flow_at(pt.pa, cfg_.supply_abs, pA, sq) - phys::orifice_flow_at(pt.ar, pA, cfg_.atmosphere, sq);
      r.mB[i] = phys::orifice_flow_at(pt.pb, cfg_.supply_abs, pB, sq) - phys::orifice_flow_at(pt.br, pB, cfg_.atmosphere, sq);
      r.dpA[i] = phys::chamber_pressure_rate(pA, VA, c.area * v, r.mA[i], T, cfg_.poly);
      r.dpB[i] = phys::chamber_pressure_rate(pB, VB, -c.area * v, r.mB[i], T, cfg_.poly);
      r.dTA[i] = 0.0;
      r.dTB[i] = 0.0;
    }
    r.F[i] = (pA - pB) * c.area + stops.force(s, v);
  }
  return true;
}

bool PhLdrPlant::forces(const State& x, Forces& f) const {
  return ldr_fk(cfg_.geometry, x.segment<3>(0), f.p) &&
         ldr_dynamics(cfg_.geometry, cfg_.masses, x.segment<3>(0), f.p, x.segment<3>(3), f.dyn) && generalized_force(x, f.ar);
}

// The carriages' accelerations under the current stick/slip switch: M qddot = F - bias - friction,
// a held axis's row replaced by qddot_i = 0 (Karnopp: friction supplies whatever keeps it held).
Vec3 PhLdrPlant::accelerations(const Vec3& qd, const Forces& f) const {
  Mat3 A = f.dyn.M;
  Vec3 rhs = f.ar.F - f.dyn.bias;
  for (int i = 0; i < 3; ++i) {
    if (stuck_[static_cast<std::size_t>(i)]) {
      A.row(i) = Vec3::Unit(i).transpose();
      rhs[i] = 0.0;
    } else {
      const double dir = slide_dir_[static_cast<std::size_t>(i)];
      rhs[i] -= dir * friction_scale_ * phys::sliding_friction(cfg_.friction, qd[i], dir);
    }
  }
  return A.inverse() * rhs;
}

bool PhLdrPlant::rates(const State& x, const Forces& f, State& dx) const {
  const AxisRates& ar = f.ar;
  if (all_stuck()) {
    // Every axis held: the mechanics do not move (f.dyn is not read, see derivative()).
    dx.segment<6>(0).setZero();
  } else {
    const Vec3 qd = x.segment<3>(3);
    const Vec3 qdd = accelerations(qd, f);
    for (int i = 0; i < 3; ++i) {
      const bool st = stuck_[static_cast<std::size_t>(i)];
      dx[i] = st ? 0.0 : qd[i];
      dx[3 + i] = st ? 0.0 : qdd[i];
    }
  }
  dx.segment<3>(6) = ar.dpA;
  dx.segment<3>(9) = ar.dpB;
  dx.segment<3>(12) = ar.mA;
  dx.segment<3>(15) = ar.mB;
  dx.segment<3>(18) = ar.dTA;
  dx.segment<3>(21) = ar.dTB;
  return dx.allFinite();
}

bool PhLdrPlant::derivative(const State& x, State& dx) const {
  Forces f;
  // With every axis held through the substep (half of the star's stages: the stick-slip limit
  // cycle), q and qdot are those of the substep's start, where forces() succeeded: only the
  // chambers' rates are needed, the kinematics and the mass matrix are not. The same numbers.
  if (all_stuck()) return generalized_force(x, f.ar) && rates(x, f, dx);
  return forces(x, f) && rates(x, f, dx);
}

// Stick/slip decisions at the start of a substep: a stuck axis breaks away when the friction
// needed to hold it exceeds the (temperature-scaled) static friction. The Forces are the first
// RK stage's: an axis sticks most of the time in the limit cycles these loops run (97 % of the
// substeps of the star have one held), and evaluating the mechanics once for both made the
// plant a quarter cheaper, with the same numbers.
void PhLdrPlant::update_stick(const State& x, const Forces* f) {
  const double fs_fwd = cfg_.friction.static_fwd * friction_scale_, fs_bwd = cfg_.friction.static_bwd * friction_scale_;
  for (int i = 0; i < 3; ++i) {
    const double v = x[3 + i];
    if (v != 0.0) {
      slide_dir_[static_cast<std::size_t>(i)] = v > 0.0 ? 1.0 : -1.0;
      stuck_[static_cast<std::size_t>(i)] = false;  // a moving axis is sliding by definition
    }
  }
  bool any = false;
  for (bool s : stuck_) any = any || s;
  if (!any || f == nullptr) return;
  const LdrDynamics& dyn = f->dyn;
  const Vec3& F = f->ar.F;
  const Vec3 qdd = accelerations(x.segment<3>(3), *f);
  const Vec3 drive = (F - dyn.bias) - (dyn.M * qdd - dyn.M.diagonal().cwiseProduct(qdd));
  for (int i = 0; i < 3; ++i) {
    auto& st = stuck_[static_cast<std::size_t>(i)];
    if (st && (drive[i] > fs_fwd || -drive[i] > fs_bwd)) {
      st = false;
      slide_dir_[static_cast<std::size_t>(i)] = drive[i] > 0.0 ? 1.0 : -1.0;
    }
  }
}

bool PhLdrPlant::advance(double dt) {
  const int n = std::max(1, cfg_.substeps);
  const double h = dt / n;
  const bool sticks = std::min(cfg_.friction.static_fwd, cfg_.friction.static_bwd) * friction_scale_ > 0.0;
  State k1, k2, k3, k4;
  Forces f0;
  for (int s = 0; s < n; ++s) {
    valves_.step(u_.data());  // the spools move (device valves); their ports hold over the substep
    for (int i = 0; i < 3; ++i) ports_[static_cast<std::size_t>(i)] = valves_.ports(i, u_[i]);
    // One evaluation at the substep's start serves the stick/slip decision and the first stage.
    const bool ok = forces(x_, f0);
    update_stick(x_, ok ? &f0 : nullptr);
    if (!ok || !rates(x_, f0, k1)) return false;
    if (cfg_.order == 4) {
      // Classical RK4 on (q, qdot, pA, pB, mass counters), commands held over the period.
      if (!derivative(x_ + 0.5 * h * k1, k2)) return false;
      if (!derivative(x_ + 0.5 * h * k2, k3)) return false;
      if (!derivative(x_ + h * k3, k4)) return false;
      x_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    } else {
      // Heun's method (explicit trapezoidal rule, second order), the default: see PhLdrConfig.
      if (!derivative(x_ + h * k1, k2)) return false;
      x_ += (0.5 * h) * (k1 + k2);
    }
    for (int i = 0; i < 3; ++i) {
      auto& st = stuck_[static_cast<std::size_t>(i)];
      const double dir = slide_dir_[static_cast<std::size_t>(i)];
      // Velocity reversal while sliding: friction would reverse too, so the axis sticks.
      if (!st && sticks && dir != 0.0 && x_[3 + i] * dir < 0.0) {
        x_[3 + i] = 0.0;
        st = true;
      }
    }
    if (cfg_.pressure_sensors)
      for (int j = 0; j < 6; ++j) sensors_[static_cast<std::size_t>(j)].step(x_[6 + (j % 2) * 3 + j / 2]);
  }
  if (!ldr_fk(cfg_.geometry, x_.segment<3>(0), p_) || !x_.allFinite()) return false;
  return true;
}

void PhLdrPlant::set_state(const State& x) {
  x_ = x;
  if (!cfg_.energy_chambers) x_.segment<6>(18).setConstant(cfg_.temperature);
  const bool can_stick = std::min(cfg_.friction.static_fwd, cfg_.friction.static_bwd) * friction_scale_ > 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const double v = x_[3 + static_cast<int>(i)];
    stuck_[i] = can_stick && v == 0.0;
    slide_dir_[i] = v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0;
  }
  ldr_fk(cfg_.geometry, x_.segment<3>(0), p_);
}

Vec3 PhLdrPlant::platform_velocity() const {
  LdrDynamics dyn;
  if (!ldr_dynamics(cfg_.geometry, cfg_.masses, x_.segment<3>(0), p_, x_.segment<3>(3), dyn)) return Vec3::Zero();
  return dyn.pdot;
}

double PhLdrPlant::gas_energy() const {
  double e = 0.0;
  for (int i = 0; i < 3; ++i) {
    e += x_[6 + i] * cfg_.cylinder.volume_a(x_[i]) + x_[9 + i] * cfg_.cylinder.volume_b(x_[i]);
  }
  return e / ((cfg_.energy_chambers ? phys::kHeatRatioAir : cfg_.poly.alpha) - 1.0);
}

double PhLdrPlant::mechanical_energy() const {
  return ldr_mechanical_energy(cfg_.masses, x_.segment<3>(3), platform_velocity(), p_);
}

double PhLdrPlant::chamber_mass(int axis, int side) const {
  const double s = x_[axis];
  const double V = side == 0 ? cfg_.cylinder.volume_a(s) : cfg_.cylinder.volume_b(s);
  return phys::chamber_mass(x_[6 + 3 * side + axis], V, x_[18 + 3 * side + axis]);
}

// The command image is sanitised by ModuleBase (finite: the diagram's value, or the policy's).
void PhLdrPlant::apply(const ScanInfo&) {
  for (int i = 0; i < 3; ++i) {
    const double v = cmd(ch_cmd_, i);
    if (v < 0.0 || v > 10.0) set_health(ch_cmd_, Health::OutOfRange);
    u_[i] = valves_.command(std::clamp(v, 0.0, 10.0));
  }
}

void PhLdrPlant::sample(const ScanInfo&) {
  if (!lost_ && !advance(base_period_)) {
    // The integration left the workspace or became non-finite: the valves' plant is lost; the
    // fault policy acts on valve_cmd from the next write (fault: the diagram faults).
    lost_ = true;
    mark_device_fault(ch_cmd_, Health::Lost);
  }
  publish();
}

void PhLdrPlant::publish() {
  const double res = cfg_.encoder_resolution;
  std::span<double> q = in(ch_q_), tq = in(ch_true_q_), tp = in(ch_true_p_), tv = in(ch_true_qdot_),
                    pr = in(ch_pressure_);
  if (q.size() < 3 || tq.size() < 3 || tp.size() < 3 || tv.size() < 3 || pr.size() < 6) return;  // unbound
  for (std::size_t i = 0; i < 3; ++i) {
    const double qi = x_[static_cast<int>(i)];
    q[i] = res > 0.0 ? res * std::round(qi / res) : qi;
    tq[i] = qi;
    tp[i] = p_[static_cast<int>(i)];
    tv[i] = x_[3 + static_cast<int>(i)];
    pr[2 * i] = x_[6 + static_cast<int>(i)] - cfg_.atmosphere;
    pr[2 * i + 1] = x_[9 + static_cast<int>(i)] - cfg_.atmosphere;
  }
  if (cfg_.pressure_sensors) {
    // SDE1 (0-10 bar relative, 0-10 V) into the NI 9215: the reading in gauge Pa.
    if (read_pressure_sensors(sensors_, sensor_noise_, adc_, cfg_.atmosphere, pr)) set_health(ch_pressure_, Health::OutOfRange);
  }
  if (in(ch_temp_).empty()) return;
  in(ch_temp_)[0] = cfg_.temperature + cfg_.temperature_noise * noise_(rng_);
}

}  // namespace plcrt::plants
