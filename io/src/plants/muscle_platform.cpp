#include "plcrt/io/plants/muscle_platform.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "plcrt/io/plants/plant_util.hpp"

namespace plcrt::plants {

using Eigen::Matrix3d;
using Eigen::Vector3d;

MuscleModel::Coefficients MuscleModel::coefficients() const {
  const double ta = std::tan(alpha0), sa = std::sin(alpha0), ca = std::cos(alpha0);
  return {3.0 / (ta * ta),
          1.0 / (sa * sa),
          std::numbers::pi * r0 * r0,
          std::numbers::pi * 4.0 * r0 * r0 * length0 / (4.0 * sa * sa),
          std::numbers::pi * 4.0 * r0 * r0 / (4.0 * sa * sa),
          ca};
}

double MuscleModel::potential(double p, double L) const {
  const double ta = std::tan(alpha0), sa = std::sin(alpha0);
  const double a = 3.0 / (ta * ta), b = 1.0 / (sa * sa);
  const double s = 1.0 - k * (length0 - L) / length0;  // ds/dL = k / L0
  return std::numbers::pi * r0 * r0 * p * (a * length0 * s * s * s / (3.0 * k) - b * L);
}

namespace {
// The hand constructor's unused Diagnostics: a temporary living until the delegated constructor
// returns (ModuleBase reports nothing into it).
Diagnostics& scratch(Diagnostics&& d) { return d; }

// Directions of the three muscle attachments (0, 120, 240 deg), computed once: muscle_geometry()
// runs in every RK stage.
const std::array<Vector3d, 3> kMuscleDirections = [] {
  std::array<Vector3d, 3> u;
  for (int i = 0; i < 3; ++i) {
    const double ang = static_cast<double>(i) * 2.0 * std::numbers::pi / 3.0;
    u[static_cast<std::size_t>(i)] = Vector3d(std::cos(ang), std::sin(ang), 0.0);
  }
  return u;
}();
}  // namespace

MusclePlatformPlant::MusclePlatformPlant(std::string name, const MusclePlatformConfig& cfg, double base_period)
    : MusclePlatformPlant(name, cfg, ParamSet{}, IoContext{name, {}, base_period, {}}, scratch(Diagnostics{})) {}

MusclePlatformPlant::MusclePlatformPlant(std::string name, const MusclePlatformConfig& cfg, const ParamSet& p,
                                         const IoContext& ctx, Diagnostics& d)
    : ModuleBase(std::move(name), p, ctx, d), cfg_(cfg), base_period_(ctx.base_period) {
  if (cfg_.valve_drive) {
    ch_cmd_ = add_out("valve_cmd", 3, "V", "MPYE setpoints of the muscles 1..3, 0..10 V, 5 V closed (safe 0 V = vented)", 0.0);
    ch_cyl_cmd_ = add_out("cylinder_pressure_cmd", 1, "Pa", "gauge pressure setpoint of the cylinder's pressure valve (safe 0 = vented)", 0.0);
  } else {
    ch_cmd_ = add_out("pressure_cmd", 4, "Pa",
                      "gauge pressure setpoints: muscles 1..3, cylinder (safe 0 = vented, plate on its stop)", 0.0);
  }
  ch_pose_ = add_in("pose", 3, "", "measured roll [rad], pitch [rad], height [m] (quantized; mixed units)");
  ch_len_ = add_in("muscle_length", 3, "m", "muscle lengths (displacement sensors, quantized)");
  ch_pressure_ = add_in("pressure", 4, "Pa", "gauge pressures of muscles 1..3 and cylinder");
  ch_true_pose_ = add_in("true_pose", 3, "", "ground truth roll [rad], pitch [rad], height [m] (mixed units)");
  finish_channels(p);
  k_.muscle = cfg_.muscle.coefficients();
  k_.hysteresis_scale = cfg_.hysteresis * std::numbers::pi * cfg_.muscle.r0 * cfg_.muscle.r0;
  k_.a_minus_b = k_.muscle.a - k_.muscle.b;
  for (std::size_t i = 0; i < 3; ++i) {
    k_.plate_attach[i] = cfg_.plate_radius * kMuscleDirections[i];
    k_.base_attach[i] = cfg_.base_radius * kMuscleDirections[i];
  }
  k_.wall = phys::ChamberWall(std::numbers::pi * cfg_.muscle.r0 * cfg_.muscle.r0);
  k_.sqrt_t0_ambient = std::sqrt(phys::kRefTemperature / cfg_.temperature);
  x0_.setZero();
  x0_.head<3>() = cfg_.initial_pose;
  x0_.segment<3>(10).setConstant(cfg_.temperature);
  if (cfg_.valve_drive) {
    MpyeValve unused;
    valves_.configure(ValveBank<3>::Model::Mpye, unused, cfg_.muscle_valve, base_period_ / std::max(1, cfg_.substeps));
  }
  on_reset();
}

void MusclePlatformPlant::on_reset() {
  x_ = x0_;
  cmd_.setZero();
  valves_.reset();
  lost_ = false;
}

void MusclePlatformPlant::muscle_geometry(const Vector3d& X, Vector3d& L, Matrix3d& dLdX) const {
  double cy, sy;
  geometry(X, L, dLdX, cy, sy);
}

void MusclePlatformPlant::geometry(const Vector3d& X, Vector3d& L, Matrix3d& dLdX, double& cy, double& sy) const {
  const double cx = std::cos(X[0]), sx = std::sin(X[0]), cp = std::cos(X[1]), sp = std::sin(X[1]);
  cy = cp;
  sy = sp;
  // R = Rx(roll) Ry(pitch) and its partial derivatives dRx Ry and Rx dRy, written out: each
  // entry of the 3 x 3 products is one nonzero product plus products with the zeros of the
  // factors, so it is that product, or that product + 0.0 where the sum holds a +0 (which turns
  // a -0 into +0), or 0.0: the same bits as the matrix products (Eigen) for cos(roll),
  // cos(pitch) >= 0, i.e. |roll|, |pitch| <= pi/2 (the workspace is 0.5 rad)
  // (tests/plants: MuscleGeometryIsTheRotationProductsBitForBit).
  Matrix3d R, dR_dx, dR_dy;
  R << cp, 0.0, sp + 0.0,                 //
      (-sx) * (-sp) + 0.0, cx, (-sx) * cp + 0.0,  //
      cx * (-sp) + 0.0, sx + 0.0, cx * cp;
  dR_dx << 0.0, 0.0, 0.0,                      //
      (-cx) * (-sp) + 0.0, -sx + 0.0, (-cx) * cp,  //
      (-sx) * (-sp) + 0.0, cx, (-sx) * cp + 0.0;
  dR_dy << -sp + 0.0, 0.0, cp,                    //
      (-sx) * (-cp) + 0.0, 0.0, (-sx) * (-sp) + 0.0,  //
      cx * (-cp), 0.0, cx * (-sp) + 0.0;
  for (int i = 0; i < 3; ++i) {
    const Vector3d& r = k_.plate_attach[static_cast<std::size_t>(i)];
    const Vector3d& A = k_.base_attach[static_cast<std::size_t>(i)];
    const Vector3d d = Vector3d(0.0, 0.0, X[2]) + R * r - A;
    L[i] = d.norm();
    const Vector3d n = d / L[i];
    dLdX(i, 0) = n.dot(dR_dx * r);
    dLdX(i, 1) = n.dot(dR_dy * r);
    dLdX(i, 2) = n[2];
  }
}

void MusclePlatformPlant::derivative(const State& x, State& dx, Damping* damping) const {
  const Vector3d X = x.head<3>(), V = x.segment<3>(3);
  Vector3d L;
  Matrix3d dL;
  double c, s;  // cos and sin of the pitch
  geometry(X, L, dL, c, s);
  const Vector3d Ldot = dL * V;
  Vector3d Q = Vector3d::Zero();
  const MuscleModel::Coefficients& mc = k_.muscle;
  if (damping) damping->D.setZero();
  for (int i = 0; i < 3; ++i) {
    double F = cfg_.muscle.force(x[6 + i], L[i], mc);
    if (F > 0.0) {
      // Damping and braid friction (hysteresis) only while taut.
      const double ch = k_.hysteresis_scale * std::max(x[6 + i], 0.0) * k_.a_minus_b;
      const double th = cfg_.hysteresis > 0.0 ? phys::tanh_saturating(Ldot[i] / 1e-3) : 0.0;
      const double fh = cfg_.hysteresis > 0.0 ? ch * th : 0.0;
      F = std::max(0.0, F + cfg_.muscle_damping * Ldot[i] + fh);
      // dF/dLdot = d + ch sech^2(Ldot / 1 mm/s) / 1 mm/s while the sum stays positive; its force
      // acts along dL_i, so it damps V by (dF/dLdot) dL_i^T dL_i.
      if (damping && F > 0.0) {
        const double dFdv = cfg_.muscle_damping + (cfg_.hysteresis > 0.0 ? ch * (1.0 - th * th) / 1e-3 : 0.0);
        damping->D.noalias() += dFdv * dL.row(i).transpose() * dL.row(i);
      }
    }
    Q -= F * dL.row(i).transpose();
  }
  const double m = cfg_.plate_mass + cfg_.piston_mass;
  const double vz = V[2];
  const double FN = x[9] * cfg_.cylinder_area;
  const double tz = phys::tanh_saturating(vz / 1e-3);
  const double fric = cfg_.cylinder_friction * tz + cfg_.cylinder_viscous * vz;
  EndStops stops{cfg_.z_min, cfg_.z_max, 2e6, 2e4};
  Q[2] += FN - fric - m * cfg_.gravity + stops.force(X[2], vz);
  Q[0] -= cfg_.rotational_damping * V[0];
  Q[1] -= cfg_.rotational_damping * V[1];
  const double I = cfg_.plate_inertia, Iz = cfg_.plate_inertia_z;
  const double m_roll = I * c * c + Iz * s * s;  // the roll's inertia at this pitch
  if (damping) {
    damping->D(0, 0) += cfg_.rotational_damping;
    damping->D(1, 1) += cfg_.rotational_damping;
    const bool on_stop = X[2] < cfg_.z_min || X[2] > cfg_.z_max;
    damping->D(2, 2) += cfg_.cylinder_friction * (1.0 - tz * tz) / 1e-3 + cfg_.cylinder_viscous + (on_stop ? stops.damping : 0.0);
    damping->mass = Vector3d(m_roll, I, m);
  }
  dx.head<3>() = V;
  dx[3] = (Q[0] - 2.0 * (Iz - I) * s * c * V[0] * V[1]) / m_roll;
  dx[4] = (Q[1] + (Iz - I) * s * c * V[0] * V[0]) / I;
  dx[5] = Q[2] / m;
  if (cfg_.valve_drive) {
    // Each muscle's gas through its valve's port A (supply -> muscle, muscle -> exhaust), the
    // energy chamber model in the muscle's volume (plus its fitting), heat to the braid.
    constexpr double pa = phys::kAtmosphere;
    const double ps = cfg_.supply_gauge + pa, T = cfg_.temperature;
    for (int i = 0; i < 3; ++i) {
      const phys::ValvePorts& pt = ports_[static_cast<std::size_t>(i)];
      const double p = x[6 + i] + pa, Tg = x[10 + i];
      const double vol = cfg_.muscle.volume(L[i], mc) + cfg_.muscle_dead_volume;
      const double dvol = cfg_.muscle.volume_rate(L[i], mc) * Ldot[i];
      const phys::ChamberFlows f =
          chamber_port_flows_at(pt.pa, pt.ar, ps, pa, T, k_.sqrt_t0_ambient, p, std::sqrt(phys::kRefTemperature / Tg));
      const double Qh = cfg_.heat.h * k_.wall.at(vol) * (T - Tg);
      const phys::ChamberRates r = phys::chamber_energy_rates(p, Tg, vol, dvol, f, Qh);
      dx[6 + i] = r.dp;
      dx[10 + i] = r.dT;
    }
  } else {
    for (int i = 0; i < 3; ++i) dx[6 + i] = cfg_.tau_muscle > 0.0 ? (cmd_[i] - x[6 + i]) / cfg_.tau_muscle : 0.0;
    dx.segment<3>(10).setZero();
  }
  dx[9] = cfg_.tau_cylinder > 0.0 ? (cmd_[3] - x[9]) / cfg_.tau_cylinder : 0.0;
}

bool MusclePlatformPlant::advance(double dt) {
  const int n = std::max(1, cfg_.substeps);
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    valves_.step(cmd_.data());  // drive: valves: the spools move; their ports hold over the substep
    if (cfg_.valve_drive)
      for (int j = 0; j < 3; ++j) ports_[static_cast<std::size_t>(j)] = valves_.ports(j, cmd_[j]);
    if (cfg_.integrator == MusclePlatformConfig::Integrator::Ros2)
      ros2_substep(h);
    else
      rk4_substep(h);
  }
  return x_.allFinite();
}

void MusclePlatformPlant::rk4_substep(double h) {
  State k1, k2, k3, k4;
  derivative(x_, k1);
  derivative(x_ + 0.5 * h * k1, k2);
  derivative(x_ + 0.5 * h * k2, k3);
  derivative(x_ + h * k3, k4);
  x_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// ROS2 (Verwer et al. 1999, eq. 2.2), gamma = 1 + 1/sqrt(2):
//   W k1 = f(y),  W k2 = f(y + h k1) - 2 k1,  y+ = y + 3/2 h k1 + 1/2 h k2,  W = I - gamma h J.
// J is the velocities' block alone, J_VV = -M^-1 D (Damping), so W is the identity except there:
// W_VV^-1 r = (M + gamma h D)^-1 M r, a 3 x 3 symmetric positive definite solve (D >= 0), and the
// other rows of k are the derivative's. W is formed once per substep, at its start.
void MusclePlatformPlant::ros2_substep(double h) {
  constexpr double gamma = 1.0 + 0.70710678118654752440;  // 1 + 1/sqrt(2)
  State k1, k2;
  Damping dmp;
  derivative(x_, k1, &dmp);
  const Matrix3d A = Matrix3d(dmp.mass.asDiagonal()) + (gamma * h) * dmp.D;
  const Eigen::LLT<Matrix3d> llt(A);
  const auto solve_v = [&](State& k) { k.segment<3>(3) = llt.solve(dmp.mass.cwiseProduct(k.segment<3>(3))); };
  solve_v(k1);
  derivative(x_ + h * k1, k2);
  k2 -= 2.0 * k1;
  solve_v(k2);
  x_ += (1.5 * h) * k1 + (0.5 * h) * k2;
}

double MusclePlatformPlant::total_energy() const {
  const Vector3d X = x_.head<3>(), V = x_.segment<3>(3);
  const double c = std::cos(X[1]), s = std::sin(X[1]);
  const double m = cfg_.plate_mass + cfg_.piston_mass;
  double e = 0.5 * (cfg_.plate_inertia * c * c + cfg_.plate_inertia_z * s * s) * V[0] * V[0] +
             0.5 * cfg_.plate_inertia * V[1] * V[1] + 0.5 * m * V[2] * V[2] + m * cfg_.gravity * X[2] -
             x_[9] * cfg_.cylinder_area * X[2];
  Vector3d L;
  Matrix3d dL;
  muscle_geometry(X, L, dL);
  for (int i = 0; i < 3; ++i) e += cfg_.muscle.potential(x_[6 + i], L[i]);
  return e;
}

// The command image is sanitised by ModuleBase (finite: the diagram's value, or the policy's).
void MusclePlatformPlant::apply(const ScanInfo&) {
  if (cfg_.valve_drive) {
    for (int i = 0; i < 3; ++i) {
      const double v = cmd(ch_cmd_, i);
      if (v < 0.0 || v > 10.0) set_health(ch_cmd_, Health::OutOfRange);
      cmd_[i] = valves_.command(std::clamp(v, 0.0, 10.0));
    }
    const double pc = cmd(ch_cyl_cmd_, 0);
    if (pc < 0.0 || pc > cfg_.supply_gauge) set_health(ch_cyl_cmd_, Health::OutOfRange);
    cmd_[3] = std::clamp(pc, 0.0, cfg_.supply_gauge);
    return;
  }
  for (int i = 0; i < 4; ++i) {
    const double v = cmd(ch_cmd_, i);
    if (v < 0.0 || v > cfg_.supply_gauge) set_health(ch_cmd_, Health::OutOfRange);
    cmd_[i] = std::clamp(v, 0.0, cfg_.supply_gauge);
  }
}

void MusclePlatformPlant::sample(const ScanInfo&) {
  if (!lost_ && !advance(base_period_)) {
    // Non-finite state: the plant is lost; the fault policy acts on pressure_cmd from the next write.
    lost_ = true;
    mark_device_fault(ch_cmd_, Health::Lost);
    x_ = x0_;
  }
  std::span<double> pose = in(ch_pose_), len = in(ch_len_), pr = in(ch_pressure_), tp = in(ch_true_pose_);
  if (pose.size() < 3 || len.size() < 3 || pr.size() < 4 || tp.size() < 3) return;
  const auto quant = [](double v, double r) { return r > 0.0 ? r * std::round(v / r) : v; };
  Vector3d L;
  Matrix3d dL;
  muscle_geometry(x_.head<3>(), L, dL);
  for (std::size_t i = 0; i < 3; ++i) {
    const int j = static_cast<int>(i);
    tp[i] = x_[j];
    pose[i] = quant(x_[j], i < 2 ? cfg_.angle_resolution : cfg_.height_resolution);
    len[i] = quant(L[j], cfg_.height_resolution);
  }
  for (std::size_t i = 0; i < 4; ++i) pr[i] = x_[6 + static_cast<int>(i)];
}

IoModuleType muscle_platform_type() {
  IoModuleType t;
  t.name = "emulator.muscle_platform";
  t.summary = "parallel platform of seed 003: three pneumatic muscles around a central cylinder (roll, pitch, height)";
  t.doc =
      "Output channels: pressure_cmd (4, Pa gauge: muscles 1..3, cylinder; safe 0 = vented; fault_policy on a "
      "non-finite command or a lost state). Input channels: pose (roll, pitch, height; quantized), muscle_length "
      "(3), pressure (4), true_pose, health (1 + 5: module, then pressure_cmd pose muscle_length pressure "
      "true_pose; 4 = lost after a non-finite state). Muscle force by "
      "Tondu & Lopez 2000 fitted to the Festo DMSP-40 (6 kN at 6 bar, 25 % max contraction); pressures follow "
      "the proportional pressure valves as first-order lags (time constants assumed); plate dynamics by "
      "Lagrange in roll/pitch/height with the cylinder's Coulomb + viscous friction. drive: valves puts the muscles "
      "on MPYE valves instead (output channels valve_cmd (3, V, safe 0 V = vented) and cylinder_pressure_cmd (1, Pa)): "
      "the energy chamber model in each muscle's braid volume V(L), the device valve, optional braid friction.";
  t.reference =
      "seed 003 (Zuo & Tao, J. Cent. South Univ. 23:2036-2047, 2016, §2, §5: 80 mm cylinder, 0.25 m stroke, "
      "40 mm muscles of 0.6 m); B. Tondu, P. Lopez, IEEE Control Systems 20(2):15-38, 2000; devices-facts §7";
  t.params = {
      real_param("plate_mass", "kg", "moving plate + connector (assumed)").def("10 kg").above(0),
      real_param("piston_mass", "kg", "cylinder piston + rod m_N (assumed)").def("1 kg").at_least(0),
      real_param("plate_inertia", "kg*m^2", "roll/pitch inertia about the plate centre (assumed)").def("0.16").above(0),
      real_param("base_radius", "m", "muscle attachment radius on the fixed plate (assumed)").def("200 mm").above(0),
      real_param("plate_radius", "m", "muscle attachment radius on the moving plate (assumed)").def("200 mm").above(0),
      real_param("tau_muscle", "s", "muscle pressure time constant (assumed)").def("50 ms").above(0),
      real_param("tau_cylinder", "s", "cylinder pressure time constant, MPPES + tank (assumed)").def("200 ms").above(0),
      real_param("muscle_damping", "N*s/m", "viscous damping along each muscle (assumed)").def("200").at_least(0),
      real_param("cylinder_friction", "N", "Coulomb friction of the central cylinder, regularised over 1 mm/s (assumed)").def("20 N").at_least(0),
      real_param("cylinder_viscous", "N*s/m", "viscous friction of the central cylinder (assumed)").def("50").at_least(0),
      enum_param("drive", {"pressure", "valves"},
                 "pressure: every pressure follows pressure_cmd as a first-order lag; valves: the muscles on MPYE valves "
                 "(valve_cmd, V; the energy chamber model in the muscle's volume; seed 003 §2: MPYE valves), the cylinder on "
                 "cylinder_pressure_cmd")
          .def("valves"),
      real_param("valve_conductance", "m^3/s*Pa", "C of the muscles' MPYE valves, drive: valves (assumed the 1/8-HF, 700 l/min)")
          .def("2.75e-8")
          .above(0),
      real_param("temperature", "K", "supply, ambient and wall temperature (drive: valves)").def("20 degC").range(263.15, 333.15),
      real_param("heat_transfer", "W/m^2*K", "gas-wall convection in the muscles (drive: valves; assumed, plausible 10 ... 100)").def("30").at_least(0),
      real_param("hysteresis", "1", "braid friction as a fraction of the muscle's force at zero contraction (assumed 5 %, plausible 0 ... 10 %; 0 = none)")
          .def("0.05")
          .range(0.0, 0.5),
      real_param("supply_pressure_gauge", "Pa(g)", "supply pressure, gauge (muscles rated 0-6 bar [S40])").def("6 bar").range(1e5, 1e6),
      vector_param("initial_pose", "1", "initial roll [rad], pitch [rad], height [m]").def("[0, 0, 0.40]"),
      enum_param("integrator", {"auto", "rk4", "ros2"},
                 "the substeps' scheme: rk4 (classical RK4), ros2 (Rosenbrock-W, linearly implicit in the stiff friction); auto: "
                 "ros2 with braid friction (hysteresis > 0), else rk4 (docs/plants.md: the error and cost of each)")
          .def("auto"),
      int_param("substeps", "fixed substeps per base period; 0: the scheme's default, rk4 5, ros2 3 (0.2 and 0.33 ms at 1 kHz)").def("0").range(0, 1000),
  };
  // Default "fault": a plant whose state became non-finite cannot be continued meaningfully.
  for (auto& c : ModuleBase::common_params("fault")) t.params.push_back(std::move(c));
  t.example = {{"plate_mass", "10 kg"}};
  t.factory = [](const ParamSet& p, const IoContext& c, Diagnostics& d) -> std::unique_ptr<IoModule> {
    MusclePlatformConfig cfg;
    cfg.plate_mass = p.real("plate_mass");
    cfg.piston_mass = p.real("piston_mass");
    cfg.plate_inertia = p.real("plate_inertia");
    cfg.plate_inertia_z = 2.0 * cfg.plate_inertia;  // thin disc: Iz = 2 I
    cfg.base_radius = p.real("base_radius");
    cfg.plate_radius = p.real("plate_radius");
    cfg.tau_muscle = p.real("tau_muscle");
    cfg.tau_cylinder = p.real("tau_cylinder");
    cfg.muscle_damping = p.real("muscle_damping");
    cfg.cylinder_friction = p.real("cylinder_friction");
    cfg.cylinder_viscous = p.real("cylinder_viscous");
    cfg.valve_drive = p.text("drive") == "valves";
    cfg.muscle_valve.flow.C_max = p.real("valve_conductance");
    cfg.temperature = p.real("temperature");
    cfg.heat.h = p.real("heat_transfer");
    cfg.hysteresis = p.real("hysteresis");
    cfg.supply_gauge = p.real("supply_pressure_gauge");
    // auto: the braid friction is the stiff term (docs/plants.md), so it gets the scheme made for
    // it; without it the model is smooth and RK4's order pays.
    const std::string scheme = p.text("integrator");
    const bool ros2 = scheme == "ros2" || (scheme == "auto" && cfg.hysteresis > 0.0);
    cfg.integrator = ros2 ? MusclePlatformConfig::Integrator::Ros2 : MusclePlatformConfig::Integrator::Rk4;
    cfg.substeps = static_cast<int>(p.integer("substeps"));
    if (cfg.substeps == 0) cfg.substeps = ros2 ? MusclePlatformConfig::kRos2Substeps : MusclePlatformConfig::kRk4Substeps;
    bool ok = true;
    const auto& ip = p.vec("initial_pose");
    if (ip.size() != 3) {
      d.error(p.mark("initial_pose"), "emulator '" + c.instance + "': initial_pose has " + std::to_string(ip.size()) +
                                          " elements; expected 3 (roll, pitch, height)");
      return nullptr;
    }
    cfg.initial_pose = {ip[0], ip[1], ip[2]};
    if (ip[2] < cfg.z_min || ip[2] > cfg.z_max || std::abs(ip[0]) > 0.5 || std::abs(ip[1]) > 0.5) {
      d.error(p.mark("initial_pose"), "emulator '" + c.instance + "': initial_pose [" + std::to_string(ip[0]) + ", " +
                                          std::to_string(ip[1]) + ", " + std::to_string(ip[2]) +
                                          "] is outside the workspace; expected |roll|, |pitch| <= 0.5 rad and "
                                          "height within [0.40, 0.65] m");
      ok = false;
    }
    if (!(c.base_period > 0.0)) {
      d.error(c.mark, "emulator '" + c.instance + "': base period must be > 0");
      ok = false;
    }
    if (!ok) return nullptr;
    return std::make_unique<MusclePlatformPlant>(c.instance, cfg, p, c, d);
  };
  return t;
}

}  // namespace plcrt::plants
