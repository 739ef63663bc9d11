// Tests of the multi-body plant emulators against independent references: closed-form
// kinematics and the paper's own FK formulas, finite differences, conservation laws, a hand
// computation of the static equilibrium, and the linearized model of seed 002 eq (2.1.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "harness.hpp"
#include "plcrt/io/plants/angle_manipulator.hpp"
#include "plcrt/io/plants/ldr_mechanics.hpp"
#include "plcrt/io/plants/muscle_platform.hpp"
#include "plcrt/io/plants/ph_ldr.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/node.hpp"

using namespace plcrt;
using namespace plcrt::plants;

namespace {

const LdrGeometry G;

std::unique_ptr<IoModule> build(const std::string& type, const std::vector<std::pair<std::string, std::string>>& params,
                                std::string* errors = nullptr, double base = 0.001) {
  IoRegistry reg;
  register_plant_modules(reg);
  const IoModuleType* t = reg.find(type);
  if (!t) return nullptr;
  Diagnostics diag;
  auto file = std::make_shared<const std::string>("plant.yaml");
  std::vector<Node::Entry> given;
  int line = 1;
  for (const auto& [k, v] : params) {
    SourceMark m{file, line++, 7};
    Node n;
    if (!parse_flow(v, m, n)) return nullptr;
    given.push_back({k, m, n});
  }
  ParamSet ps;
  SourceMark bm{file, 0, 0};
  std::unique_ptr<IoModule> mod;
  if (build_params(t->params, given, bm, "io 'plant' (" + type + ")", ps, diag))
    mod = t->factory(ps, IoContext{"plant", bm, base, ""}, diag);
  if (errors) *errors = diag.str();
  return diag.has_errors() ? nullptr : std::move(mod);
}

PhLdrConfig frictionless_closed() {
  PhLdrConfig c;
  c.friction = phys::StribeckFriction{};  // no friction at all
  c.valve.leak_fraction = 0.0;
  return c;
}

}  // namespace

// ---- kinematics ----------------------------------------------------------------------------
TEST(LdrKinematics, IkFkRoundTripAndPaperFormulas) {
  for (double x : {-0.08, 0.0, 0.05}) {
    for (double y : {-0.06, 0.0, 0.07}) {
      for (double z : {-0.55, -0.64}) {
        const Vec3 p(x, y, z);
        Vec3 q, back;
        ASSERT_TRUE(ldr_ik(G, p, q));
        for (int i = 0; i < 3; ++i)
          EXPECT_NEAR((p + G.r * ldr_rail(i) - q[i] * ldr_rail(i)).norm(), G.l, 1e-12);  // eq (3)
        ASSERT_TRUE(ldr_fk(G, q, back));
        EXPECT_NEAR((back - p).norm(), 0.0, 1e-10);
        // Seed 000 eqs (12), (13) as printed, an independent closed form.
        const double r = G.r, q1 = q[0], q2 = q[1], q3 = q[2];
        const double den = q1 * q2 + q1 * q3 + q2 * q3 - 2 * r * q1 - 2 * r * q2 - 2 * r * q3 + 3 * r * r;
        const double xp = (q2 + q3 - 2 * r) * (q1 * q1 - 2 * r * q1 - q2 * q3 + r * q2 + r * q3) / (2 * den);
        const double yp = (q2 - q3) * (2 * q1 * q2 + 2 * q1 * q3 + q2 * q3 - 6 * r * q1 - 3 * r * q2 - 3 * r * q3 + q1 * q1 + 6 * r * r) /
                          (2 * std::sqrt(3.0) * den);
        EXPECT_NEAR(back[0], xp, 1e-10);
        EXPECT_NEAR(back[1], yp, 1e-10);
        // eq (9), first line, as printed
        EXPECT_NEAR(q1, x + r + std::sqrt(G.l * G.l - y * y - z * z), 1e-12);
      }
    }
  }
}

TEST(LdrKinematics, JacobianMatchesFiniteDifferencesAndH32IsQ3) {
  const Vec3 p(0.04, -0.05, -0.6);
  Vec3 q;
  ASSERT_TRUE(ldr_ik(G, p, q));
  const Mat3 J = ldr_jacobian(G, q, p);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Vec3 qp, qm;
    ldr_ik(G, p + h * Vec3::Unit(k), qp);
    ldr_ik(G, p - h * Vec3::Unit(k), qm);
    const Vec3 col = (qp - qm) / (2 * h);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(J(i, k), col[i], 1e-7) << i << "," << k;
  }
  // The printed h32 (with q2) disagrees with the finite difference; the q3 form agrees.
  const double d33 = -2 * q[2] + 2 * G.r - p[0] - std::sqrt(3.0) * p[1];
  const double h32_q3 = std::sqrt(3.0) * q[2] - std::sqrt(3.0) * G.r + 2 * p[1];
  const double h32_q2 = std::sqrt(3.0) * q[1] - std::sqrt(3.0) * G.r + 2 * p[1];
  EXPECT_NEAR(h32_q3 / d33, J(2, 1), 1e-9);
  EXPECT_GT(std::abs(h32_q2 / d33 - J(2, 1)), 1e-3);
}

TEST(LdrDynamicsTest, KdotQdotMatchesFiniteDifferenceOfPlatformVelocity) {
  // pddot = K qddot + Kdot qdot: with qddot = 0 (constant qdot) the platform acceleration from
  // FK by central differences must equal Kdot qdot = -(bias/m_P - ...) -> check via K(t).
  const Vec3 p0(0.03, 0.02, -0.62), qd(0.1, -0.05, 0.07);
  Vec3 q0;
  ldr_ik(G, p0, q0);
  const double h = 1e-4;
  Vec3 pm, pc, pp;
  ldr_fk(G, q0 - h * qd, pm);
  ldr_fk(G, q0, pc);
  ldr_fk(G, q0 + h * qd, pp);
  const Vec3 acc_fd = (pp - 2 * pc + pm) / (h * h);
  LdrMasses m;
  m.gravity = 0.0;
  LdrDynamics dyn;
  ASSERT_TRUE(ldr_dynamics(G, m, q0, pc, qd, dyn));
  // bias = m_P K^T (Kdot qdot) with g = 0  ->  Kdot qdot = (m_P K^T)^-1 bias
  const Vec3 kdq = (m.platform_eff() * dyn.K.transpose()).inverse() * dyn.bias;
  EXPECT_NEAR((kdq - acc_fd).norm(), 0.0, 1e-5 * (1.0 + acc_fd.norm()));
  EXPECT_NEAR((dyn.pdot - (pp - pm) / (2 * h)).norm(), 0.0, 1e-8);
}

// ---- PH-LDR plant ---------------------------------------------------------------------------
TEST(PhLdr, EnergyConservedFrictionOffValvesClosed) {
  PhLdrPlant plant("p", frictionless_closed(), 0.001);
  plant.mutable_state().segment<3>(3) = Vec3(0.05, -0.03, 0.02);  // a kick
  const double e0 = plant.mechanical_energy() + plant.gas_energy();
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(plant.advance(0.001));
    worst = std::max(worst, std::abs(plant.mechanical_energy() + plant.gas_energy() - e0));
  }
  // Kinetic energy of the kick ~ 2 mJ; total (gas) energy ~ 60 J. Drift must be tiny vs the kick.
  EXPECT_LT(worst, 1e-6) << "e0 = " << e0;
  EXPECT_GT(plant.qdot().norm(), 0.0);  // it did move (gas springs oscillate)
}

TEST(PhLdr, ArmLengthsStayLWhileDriven) {
  PhLdrConfig c;
  PhLdrPlant plant("p", c, 0.001);
  plant.set_commands(Vec3(7.0, 4.0, 5.5));
  for (int k = 0; k < 400; ++k) ASSERT_TRUE(plant.advance(0.001));
  EXPECT_GT((plant.q() - plant.config().initial_p).norm(), 0.0);
  const Vec3 p = plant.platform(), q = plant.q();
  EXPECT_GT(std::abs(q[0] - q[1]), 1e-3);  // axes moved differently
  for (int i = 0; i < 3; ++i) EXPECT_NEAR((p + G.r * ldr_rail(i) - q[i] * ldr_rail(i)).norm(), G.l, 1e-12);
}

TEST(PhLdr, StaticEquilibriumUnderGravityMatchesHandComputation) {
  // At the symmetric point q1 = q2 = q3 = q, virtual work for a common dq: 3 F dq = m_P g dz,
  // and (q - r)^2 + z^2 = l^2 gives dz/dq = (q - r)/|z|, so F = m_P g (q - r) / (3 |z|).
  auto run = [](double factor) {
    PhLdrConfig c = frictionless_closed();
    PhLdrPlant plant("p", c, 0.001);
    const double q = plant.q()[0], z = plant.platform()[2];
    const double mP = c.masses.platform + 1.5 * c.masses.arm;
    const double F = mP * c.masses.gravity * (q - c.geometry.r) / (3.0 * std::abs(z));
    const double dp = factor * F / c.cylinder.area;
    auto& x = plant.mutable_state();
    for (int i = 0; i < 3; ++i) {
      x[6 + i] += 0.5 * dp;
      x[9 + i] -= 0.5 * dp;
    }
    const Vec3 q0 = plant.q();
    double dev = 0.0;
    for (int k = 0; k < 300; ++k) {
      plant.advance(0.001);
      dev = std::max(dev, (plant.q() - q0).norm());
    }
    return dev;
  };
  EXPECT_LT(run(1.0), 1e-9);
  EXPECT_GT(run(1.3), 1e-6);  // a wrong hand force would move it
  EXPECT_GT(run(0.0), 1e-5);
}

TEST(PhLdr, MassBalancePerChamberIsothermal) {
  PhLdrConfig c;
  c.poly = {1.0, 1.0, 1.0};  // isothermal: m = pV/(RT) exactly, so the mass balance is exact
  PhLdrPlant plant("p", c, 0.001);
  plant.set_commands(Vec3(8.0, 2.5, 6.0));
  double m0[3][2];
  for (int i = 0; i < 3; ++i)
    for (int s = 0; s < 2; ++s) m0[i][s] = plant.chamber_mass(i, s);
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(plant.advance(0.001));
  for (int i = 0; i < 3; ++i) {
    for (int s = 0; s < 2; ++s) {
      const double flowed = plant.state()[12 + 3 * s + i];
      EXPECT_GT(std::abs(flowed), 1e-6);
      EXPECT_NEAR(plant.chamber_mass(i, s) - m0[i][s], flowed, 1e-9 * (1.0 + std::abs(flowed)) + 1e-11);
    }
  }
}

TEST(PhLdr, EnergyChambersConserveMassWhileMovingAndHeatTheFillingSide) {
  // The energy chamber model (gas temperature as a state, heat exchanged with the wall): the
  // content p V / (R T) of every chamber is its initial content plus the integrated flows, to
  // 1e-6 of the content, while the carriages move under open valves.
  PhLdrConfig c;
  c.energy_chambers = true;
  PhLdrPlant plant("p", c, 0.001);
  plant.set_commands(Vec3(8.0, 2.5, 6.0));
  const Vec3 q0 = plant.q();
  double m0[3][2];
  for (int i = 0; i < 3; ++i)
    for (int s = 0; s < 2; ++s) m0[i][s] = plant.chamber_mass(i, s);
  double T_max = 0.0, T_min = 1e9;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(plant.advance(0.001));
    for (int j = 18; j < 24; ++j) {
      T_max = std::max(T_max, plant.state()[j]);
      T_min = std::min(T_min, plant.state()[j]);
    }
  }
  EXPECT_GT((plant.q() - q0).norm(), 1e-2);  // the carriages moved centimetres
  for (int i = 0; i < 3; ++i) {
    for (int s = 0; s < 2; ++s) {
      const double flowed = plant.state()[12 + 3 * s + i], m = plant.chamber_mass(i, s);
      EXPECT_GT(std::abs(flowed), 0.05 * m0[i][s]);
      EXPECT_NEAR(m - m0[i][s], flowed, 1e-6 * m) << "axis " << i << " side " << s;
    }
  }
  // Filling compresses the gas above ambient, venting expands it below.
  EXPECT_GT(T_max, c.temperature + 5.0);
  EXPECT_LT(T_min, c.temperature - 5.0);
}

TEST(PhLdr, EnergyChambersConserveEnergyFrictionOffValvesClosedNoHeat) {
  PhLdrConfig c = frictionless_closed();
  c.energy_chambers = true;
  c.heat.h = 0.0;
  PhLdrPlant plant("p", c, 0.001);
  plant.mutable_state().segment<3>(3) = Vec3(0.05, -0.03, 0.02);
  const double e0 = plant.mechanical_energy() + plant.gas_energy();  // gas: internal energy p V / (k - 1)
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(plant.advance(0.001));
    worst = std::max(worst, std::abs(plant.mechanical_energy() + plant.gas_energy() - e0));
  }
  EXPECT_LT(worst, 1e-6) << "e0 = " << e0;
  EXPECT_GT(plant.qdot().norm(), 0.0);
  // With heat exchange the gas springs lose energy to the wall instead.
  PhLdrConfig h = c;
  h.heat.h = 30.0;
  PhLdrPlant warm("p", h, 0.001);
  warm.mutable_state().segment<3>(3) = Vec3(0.05, -0.03, 0.02);
  const double w0 = warm.mechanical_energy() + warm.gas_energy();
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(warm.advance(0.001));
  EXPECT_NE(warm.mechanical_energy() + warm.gas_energy(), w0);
}

TEST(PhLdr, PressuresStayBetweenAtmosphereAndSupply) {
  // Filling and venting alone (carriages held by a large breakaway force) can never leave
  // [atmosphere, supply]. While moving, the piston may compress a chamber above supply (real:
  // the valve then flows back into the supply), bounded here by a few percent.
  for (bool held : {true, false}) {
    PhLdrConfig c;
    if (held) c.friction = {1e6, 1e6, 1e6, 1e6, 0.0, 0.0, 0.01, 0.0, 297.15};
    PhLdrPlant plant("p", c, 0.001);
    double hi = 0.0, lo = 1e9;
    for (int k = 0; k < 3000; ++k) {
      const double u = (k / 250) % 2 ? 10.0 : 0.0;  // bang-bang, full opening
      plant.set_commands(Vec3(u, 10.0 - u, u));
      ASSERT_TRUE(plant.advance(0.001));
      for (int j = 6; j < 12; ++j) {
        hi = std::max(hi, plant.state()[j]);
        lo = std::min(lo, plant.state()[j]);
      }
    }
    EXPECT_GE(lo, c.atmosphere - 1.0) << held;
    if (held) {
      EXPECT_LE(hi, c.supply_abs + 1.0);
      EXPECT_GT(hi, c.supply_abs - 1e3);  // and it does fill to supply
    } else {
      EXPECT_LE(hi, 1.03 * c.supply_abs);
    }
  }
}

TEST(PhLdr, FrictionHoldsBelowBreakawayAndSlipsAbove) {
  auto run = [](double factor) {
    PhLdrConfig c;
    c.valve.leak_fraction = 0.0;
    PhLdrPlant plant("p", c, 0.001);
    const double dp = factor * c.friction.static_fwd / c.cylinder.area;
    plant.mutable_state()[6] += 0.5 * dp;
    plant.mutable_state()[9] -= 0.5 * dp;
    const Vec3 q0 = plant.q();
    for (int k = 0; k < 200; ++k) plant.advance(0.001);
    return std::abs(plant.q()[0] - q0[0]);
  };
  EXPECT_EQ(run(0.8), 0.0);  // stuck exactly (Karnopp)
  EXPECT_GT(run(1.3), 1e-4);
}

TEST(PhLdr, BreakawayDependsOnTheDirection) {
  // Seed 000: forward and backward friction differ. F_S 40 N forward (+q), 60 N backward: a
  // 50 N push breaks away forward and is held backward.
  auto run = [](double force) {
    PhLdrConfig c;
    c.valve.leak_fraction = 0.0;
    c.friction = {40.0, 60.0, 30.0, 45.0, 11.6, 11.6, 0.01, 0.0, 297.15};
    PhLdrPlant plant("p", c, 0.001);
    // Axis 1 alone, beyond what gravity and the coupling add (they are small against 10 N).
    const double dp = force / c.cylinder.area;
    plant.mutable_state()[6] += 0.5 * dp;
    plant.mutable_state()[9] -= 0.5 * dp;
    const Vec3 q0 = plant.q();
    for (int k = 0; k < 200; ++k) plant.advance(0.001);
    return plant.q()[0] - q0[0];
  };
  EXPECT_GT(run(50.0), 1e-4);
  EXPECT_EQ(run(-50.0), 0.0);
  EXPECT_LT(run(-70.0), -1e-4);
}

TEST(PhLdr, EnergyDissipatedNotCreatedWithFriction) {
  PhLdrConfig c;
  c.valve.leak_fraction = 0.0;
  PhLdrPlant plant("p", c, 0.001);
  plant.mutable_state().segment<3>(3) = Vec3(0.2, -0.1, 0.15);
  plant.mutable_state()[6] += 1e5;  // and a pressure imbalance
  double prev = plant.mechanical_energy() + plant.gas_energy();
  for (int k = 0; k < 500; ++k) {
    plant.advance(0.001);
    const double e = plant.mechanical_energy() + plant.gas_energy();
    EXPECT_LE(e, prev + 1e-9);
    prev = e;
  }
}

TEST(PhLdr, ModuleLockstepDeterministicAndReset) {
  auto m = build("emulator.ph_ldr", {{"payload", "1 kg"}});
  ASSERT_TRUE(m);
  std::vector<std::vector<double>> buf;
  for (const auto& ch : m->channels()) buf.emplace_back(static_cast<std::size_t>(ch.size), 0.0);
  const int cmd = m->channel_index("valve_cmd"), q = m->channel_index("q"), tq = m->channel_index("true_q");
  auto run = [&] {
    std::vector<double> trace;
    m->reset();
    for (int k = 0; k < 500; ++k) {
      ScanInfo si{k, k * 0.001, 0.001};
      plcrt::testing::io_read(*m, si, buf);
      for (int i = 0; i < 3; ++i) {
        const double err = 0.25 + 0.02 * std::sin(0.01 * k + i) - buf[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)];
        buf[static_cast<std::size_t>(cmd)][static_cast<std::size_t>(i)] = 5.0 + 200.0 * err;
      }
      plcrt::testing::io_write(*m, si, buf);
      for (double v : buf[static_cast<std::size_t>(tq)]) trace.push_back(v);
      trace.push_back(buf[static_cast<std::size_t>(m->channel_index("temperature"))][0]);
    }
    return trace;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]);  // bitwise
  // encoder quantization to 1 um
  const double qv = buf[static_cast<std::size_t>(q)][0];
  EXPECT_NEAR(qv * 1e6, std::round(qv * 1e6), 1e-6);
  // non-finite command -> closed centre, health out of range, no NaN in the plant
  buf[static_cast<std::size_t>(cmd)][0] = std::nan("");
  plcrt::testing::io_write(*m, {}, buf);
  plcrt::testing::io_read(*m, {}, buf);
  const auto& health = buf[static_cast<std::size_t>(m->channel_index("health"))];
  EXPECT_EQ(health[0], static_cast<double>(Health::OutOfRange));
  EXPECT_EQ(health[static_cast<std::size_t>(1 + cmd)], static_cast<double>(Health::OutOfRange));
  EXPECT_EQ(health[static_cast<std::size_t>(1 + q)], 0.0);
  EXPECT_TRUE(std::isfinite(buf[static_cast<std::size_t>(tq)][0]));
}

namespace {

// A bound emulator.ph_ldr with the given fault_policy, driven by hand one scan at a time.
struct BoundLdr {
  std::unique_ptr<IoModule> m;
  PhLdrPlant* plant = nullptr;
  std::vector<std::vector<double>> buf;
  int cmd = -1, health = -1;
  long long k = 0;
  // The ideal valve: commands() is then the command as the policy left it, not the NI 9263's
  // 16-bit code of it (the device model's DAC, tested with devices/mpye.hpp).
  explicit BoundLdr(const std::string& policy) {
    m = build("emulator.ph_ldr", {{"fault_policy", policy}, {"valve_model", "ideal"}});
    if (!m) return;
    plant = dynamic_cast<PhLdrPlant*>(m.get());
    for (const auto& ch : m->channels()) buf.emplace_back(static_cast<std::size_t>(ch.size), 0.0);
    cmd = m->channel_index("valve_cmd");
    health = m->channel_index("health");
  }
  void scan(double u0, double u1, double u2) {
    const ScanInfo si{k, static_cast<double>(k) * 0.001, 0.001};
    ++k;
    plcrt::testing::io_read(*m, si, buf);
    set(u0, u1, u2);
    plcrt::testing::io_write(*m, si, buf);
  }
  void set(double u0, double u1, double u2) {  // in place: the bound span stays valid
    auto& c = buf[static_cast<std::size_t>(cmd)];
    c[0] = u0;
    c[1] = u1;
    c[2] = u2;
  }
  double h(int element) const { return buf[static_cast<std::size_t>(health)][static_cast<std::size_t>(element)]; }
};

}  // namespace

TEST(PhLdr, HealthChannelHasModuleThenEveryChannel) {
  BoundLdr b("safe");
  ASSERT_TRUE(b.m);
  const auto& chans = b.m->channels();
  EXPECT_EQ(b.health, static_cast<int>(chans.size()) - 1);  // added last by ModuleBase
  EXPECT_EQ(chans[static_cast<std::size_t>(b.health)].size, static_cast<int>(chans.size()));  // 1 + N
  int n = 0;
  for (const auto& ch : chans) n += ch.name == "health";
  EXPECT_EQ(n, 1);
  b.scan(5.0, 5.0, 5.0);
  plcrt::testing::io_read(*b.m, {}, b.buf);
  for (double v : b.buf[static_cast<std::size_t>(b.health)]) EXPECT_EQ(v, 0.0);
  b.scan(11.0, 5.0, 5.0);  // beyond 0..10 V: clamped, out of range
  plcrt::testing::io_read(*b.m, {}, b.buf);
  EXPECT_EQ(b.plant->commands()[0], 10.0);
  EXPECT_EQ(b.h(0), static_cast<double>(Health::OutOfRange));
  EXPECT_EQ(b.h(1 + b.cmd), static_cast<double>(Health::OutOfRange));
  EXPECT_FALSE(b.m->fault_requested());
}

TEST(PhLdr, FaultPolicySafeDrivesClosedCentreOnNaN) {
  BoundLdr b("safe");
  ASSERT_TRUE(b.m);
  for (int i = 0; i < 5; ++i) b.scan(6.5, 4.0, 5.5);
  EXPECT_EQ(b.plant->commands(), Vec3(6.5, 4.0, 5.5));
  b.scan(std::nan(""), 4.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(b.plant->commands(), Vec3(5.0, 4.0, 5.0));  // safe value 5 V = closed centre
  plcrt::testing::io_read(*b.m, {}, b.buf);
  EXPECT_EQ(b.h(0), static_cast<double>(Health::OutOfRange));
  EXPECT_EQ(b.h(1 + b.cmd), static_cast<double>(Health::OutOfRange));
  EXPECT_FALSE(b.m->fault_requested());
  EXPECT_TRUE(b.plant->state().allFinite());
  b.set(7.0, 4.0, 5.5);  // a good value again: taken, health clears
  plcrt::testing::io_write(*b.m, {}, b.buf);
  plcrt::testing::io_read(*b.m, {}, b.buf);
  EXPECT_EQ(b.plant->commands(), Vec3(7.0, 4.0, 5.5));
  EXPECT_EQ(b.h(0), 0.0);
}

TEST(PhLdr, FaultPolicyHoldKeepsLastGoodValueOnNaN) {
  BoundLdr b("hold");
  ASSERT_TRUE(b.m);
  b.scan(6.5, 4.0, 5.5);
  b.scan(6.25, 4.0, 5.5);
  b.scan(std::nan(""), 3.5, 5.5);
  EXPECT_EQ(b.plant->commands(), Vec3(6.25, 3.5, 5.5));  // element 0 held, the others taken
  b.scan(std::nan(""), 3.5, 5.5);
  EXPECT_EQ(b.plant->commands()[0], 6.25);
  plcrt::testing::io_read(*b.m, {}, b.buf);
  EXPECT_EQ(b.h(1 + b.cmd), static_cast<double>(Health::OutOfRange));
  EXPECT_FALSE(b.m->fault_requested());
  // Before any good value, hold drives the safe value.
  b.m->reset();
  b.scan(std::nan(""), 5.0, 5.0);
  EXPECT_EQ(b.plant->commands()[0], 5.0);
}

TEST(PhLdr, FaultPolicyFaultRequestsDiagramFaultOnNaN) {
  BoundLdr b("fault");
  ASSERT_TRUE(b.m);
  b.scan(6.5, 4.0, 5.5);
  EXPECT_FALSE(b.m->fault_requested());
  b.scan(6.5, std::nan(""), 5.5);
  EXPECT_TRUE(b.m->fault_requested());
  EXPECT_EQ(b.plant->commands()[1], 5.0);  // the safe value reaches the valve
  EXPECT_NE(std::string(b.m->fault_reason()).find("valve_cmd"), std::string::npos) << b.m->fault_reason();
  b.scan(6.5, 4.0, 5.5);  // latched until reset()
  EXPECT_TRUE(b.m->fault_requested());
  b.m->reset();
  EXPECT_FALSE(b.m->fault_requested());
  EXPECT_STREQ(b.m->fault_reason(), "");
}

TEST(PhLdr, NonFiniteStateMarksTheValvesLost) {
  for (const char* policy : {"safe", "fault"}) {
    BoundLdr b(policy);
    ASSERT_TRUE(b.m);
    b.scan(6.5, 4.0, 5.5);
    b.plant->mutable_state()[6] = std::nan("");  // chamber A1 pressure
    b.scan(6.5, 4.0, 5.5);                        // read() finds the state lost, write() applies the policy
    EXPECT_TRUE(b.plant->state_lost()) << policy;
    EXPECT_EQ(b.plant->commands(), Vec3(5.0, 5.0, 5.0)) << policy;
    plcrt::testing::io_read(*b.m, {}, b.buf);
    EXPECT_EQ(b.h(0), static_cast<double>(Health::Lost)) << policy;
    EXPECT_EQ(b.h(1 + b.cmd), static_cast<double>(Health::Lost)) << policy;
    EXPECT_EQ(b.m->fault_requested(), std::string(policy) == "fault") << policy;
    b.m->reset();
    EXPECT_FALSE(b.plant->state_lost());
    EXPECT_FALSE(b.m->fault_requested());
    b.scan(6.5, 4.0, 5.5);
    plcrt::testing::io_read(*b.m, {}, b.buf);
    EXPECT_EQ(b.h(0), 0.0) << policy;
  }
}

TEST(PhLdr, BadParametersReportedWithMarks) {
  std::string err;
  EXPECT_FALSE(build("emulator.ph_ldr", {{"initial_p", "[0, 0, -0.2]"}}, &err));
  EXPECT_NE(err.find("plant.yaml:1:7"), std::string::npos) << err;
  EXPECT_NE(err.find("expected every carriage within"), std::string::npos) << err;
  EXPECT_FALSE(build("emulator.ph_ldr", {{"initial_p", "[0, 0]"}}, &err));
  EXPECT_NE(err.find("expected 3"), std::string::npos) << err;
  EXPECT_FALSE(build("emulator.ph_ldr", {{"static_friction", "10 N"}, {"coulomb_friction", "20 N"}}, &err));
  EXPECT_NE(err.find("plant.yaml:2:7"), std::string::npos) << err;
  // [forward, backward]: each direction checked, and no third value.
  EXPECT_FALSE(build("emulator.ph_ldr", {{"static_friction", "[40 N, 60 N]"}, {"coulomb_friction", "[30 N, 70 N]"}}, &err));
  EXPECT_NE(err.find("backward coulomb_friction 70 N exceeds static_friction 60 N"), std::string::npos) << err;
  EXPECT_FALSE(build("emulator.ph_ldr", {{"viscous_friction", "[1, 2, 3]"}}, &err));
  EXPECT_NE(err.find("viscous_friction has 3 elements; expected one value or [forward, backward]"), std::string::npos) << err;
  EXPECT_TRUE(build("emulator.ph_ldr", {{"static_friction", "[40 N, 60 N]"}, {"coulomb_friction", "[30 N, 45 N]"}}, &err)) << err;
  EXPECT_FALSE(build("emulator.angle_manipulator", {{"static_friction", "10 N"}, {"coulomb_friction", "20 N"}}, &err));
  EXPECT_NE(err.find("forward coulomb_friction 20 N exceeds static_friction 10 N"), std::string::npos) << err;
  EXPECT_FALSE(build("emulator.ph_ldr", {{"polytropic", "energetic"}}, &err));
  EXPECT_NE(err.find("energy"), std::string::npos) << err;  // the choices are listed
}

TEST(Plants, EveryExampleBuildsAndRunsFinite) {
  IoRegistry reg;
  register_plant_modules(reg);
  EXPECT_EQ(reg.size(), 3u);
  for (const auto& name : reg.names()) {
    auto m = build(name, reg.find(name)->example);
    ASSERT_TRUE(m) << name;
    std::vector<std::vector<double>> buf;
    for (const auto& ch : m->channels())
      buf.emplace_back(static_cast<std::size_t>(ch.size), ch.dir == Direction::Output ? ch.safe_value : 0.0);
    for (int k = 0; k < 2000; ++k) {
      plcrt::testing::io_read(*m, {k, k * 1e-3, 1e-3}, buf);
      plcrt::testing::io_write(*m, {k, k * 1e-3, 1e-3}, buf);
    }
    EXPECT_FALSE(m->fault_requested()) << name;
    for (const auto& b : buf)
      for (double v : b) EXPECT_TRUE(std::isfinite(v)) << name;
    // ModuleBase: one `health` channel, last, 1 + N elements; every plant has fault_policy.
    const int h = m->channel_index("health");
    EXPECT_EQ(h, static_cast<int>(m->channels().size()) - 1) << name;
    EXPECT_EQ(m->channels().back().size, static_cast<int>(m->channels().size())) << name;
    EXPECT_TRUE(dynamic_cast<ModuleBase*>(m.get())) << name;
    bool policy = false;
    for (const auto& ps : reg.find(name)->params) policy = policy || ps.name == "fault_policy";
    EXPECT_TRUE(policy) << name;
  }
}

// ---- angle manipulator ------------------------------------------------------------------------
TEST(AngleManipulator, SmallSignalFrequencyMatchesSeed002LinearModel) {
  AngleManipulatorConfig c;
  c.valve.leak_fraction = 0.0;
  c.viscous = 0.0;
  c.poly = {1.0, 1.0, 1.0};  // eq (2.1.1) is isothermal
  AngleManipulatorPlant plant("a", c, 0.001);
  const double P = plant.state()[2];
  plant.mutable_state()[1] = 0.01;  // small rate kick
  // eq (2.1.3): a13 = 2 F_n l / (m L^2), a31 = 2 P F_n l / V, V = one chamber at mid-stroke
  const double Fn = c.cylinder.area, l = c.lever;
  const double V = c.cylinder.volume_a(0.5 * c.cylinder.stroke);
  const double a13 = 2 * Fn * l / c.inertia(), a31 = 2 * P * Fn * l / V;
  const double period = 2 * std::numbers::pi / std::sqrt(a13 * a31);
  // measure the period from the zero crossings of the rate
  double last = plant.state()[1], t = 0, first_cross = -1, last_cross = -1;
  int crossings = 0;
  const double dt = 1e-4;
  while (t < 5 * period) {
    plant.advance(dt);
    t += dt;
    const double w = plant.state()[1];
    if ((last > 0) != (w > 0)) {
      const double tc = t - dt * w / (w - last);
      if (first_cross < 0) first_cross = tc;
      last_cross = tc;
      ++crossings;
    }
    last = w;
  }
  ASSERT_GE(crossings, 6);
  const double measured = 2 * (last_cross - first_cross) / (crossings - 1);
  EXPECT_NEAR(measured / period, 1.0, 0.01) << measured << " vs " << period;
}

TEST(AngleManipulator, ValveOpenTurnsTheArmAndStopsAtTheStroke) {
  auto m = build("emulator.angle_manipulator", {});
  ASSERT_TRUE(m);
  auto* plant = dynamic_cast<AngleManipulatorPlant*>(m.get());
  plant->set_commands(8.0, 8.0);
  for (int k = 0; k < 3000; ++k) ASSERT_TRUE(plant->advance(0.001));
  EXPECT_GT(plant->state()[0], 0.9 * plant->config().angle_limit());
  EXPECT_LT(plant->state()[0], 1.01 * plant->config().angle_limit());
}

// ---- muscle platform ------------------------------------------------------------------------
TEST(MusclePlatform, ForceModelMatchesDmsp40Data) {
  MuscleModel mm;
  EXPECT_NEAR(mm.force(6e5, mm.length0), 6000.0, 30.0);         // [S31] 6 kN max at 6 bar
  EXPECT_NEAR(mm.force(6e5, 0.75 * mm.length0), 0.0, 30.0);     // [S30] ~25 % max contraction
  EXPECT_GT(mm.force(3e5, 0.9 * mm.length0), mm.force(3e5, 0.85 * mm.length0));  // falls with contraction
  // potential is the integral of the force (central difference)
  const double L = 0.52, h = 1e-6;
  EXPECT_NEAR((mm.potential(3e5, L + h) - mm.potential(3e5, L - h)) / (2 * h), mm.force(3e5, L), 1e-3);
}

TEST(MusclePlatform, MuscleJacobianMatchesFiniteDifferences) {
  MusclePlatformConfig c;
  MusclePlatformPlant plant("m", c, 0.001);
  const Eigen::Vector3d X(0.07, -0.05, 0.52);
  Eigen::Vector3d L;
  Eigen::Matrix3d dL;
  plant.muscle_geometry(X, L, dL);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d Lp, Lm;
    Eigen::Matrix3d tmp;
    plant.muscle_geometry(X + 1e-6 * Eigen::Vector3d::Unit(k), Lp, tmp);
    plant.muscle_geometry(X - 1e-6 * Eigen::Vector3d::Unit(k), Lm, tmp);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(dL(i, k), (Lp[i] - Lm[i]) / 2e-6, 1e-8);
  }
}

// muscle_geometry() writes the rotation products out (their zeros dropped); the lengths and
// dL/dX are the same bits as with the products taken by Eigen, as the geometry was first written.
TEST(MusclePlatform, MuscleGeometryIsTheRotationProductsBitForBit) {
  MusclePlatformConfig c;
  MusclePlatformPlant plant("m", c, 0.001);
  const auto reference = [&](const Eigen::Vector3d& X, Eigen::Vector3d& L, Eigen::Matrix3d& dLdX) {
    const double cx = std::cos(X[0]), sx = std::sin(X[0]), cy = std::cos(X[1]), sy = std::sin(X[1]);
    Eigen::Matrix3d Rx, Ry, dRx, dRy;
    Rx << 1, 0, 0, 0, cx, -sx, 0, sx, cx;
    Ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
    dRx << 0, 0, 0, 0, -sx, -cx, 0, cx, -sx;
    dRy << -sy, 0, cy, 0, 0, 0, -cy, 0, -sy;
    const Eigen::Matrix3d R = Rx * Ry, DX = dRx * Ry, DY = Rx * dRy;
    for (int i = 0; i < 3; ++i) {
      const double ang = static_cast<double>(i) * 2.0 * std::numbers::pi / 3.0;
      const Eigen::Vector3d u(std::cos(ang), std::sin(ang), 0.0);
      const Eigen::Vector3d r = c.plate_radius * u, A = c.base_radius * u;
      const Eigen::Vector3d d = Eigen::Vector3d(0.0, 0.0, X[2]) + R * r - A;
      L[i] = d.norm();
      const Eigen::Vector3d n = d / L[i];
      dLdX(i, 0) = n.dot(DX * r);
      dLdX(i, 1) = n.dot(DY * r);
      dLdX(i, 2) = n[2];
    }
  };
  const auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  std::vector<double> angles = {0.0, -0.0, 1e-300, -1e-300, 1e-9, -1e-9, 0.5, -0.5, 1.5707963267948966, -1.5707963267948966};
  for (int k = 0; k <= 200; ++k) angles.push_back(-1.5 + 3.0 * k / 200.0);
  int n = 0;
  for (double roll : angles)
    for (double pitch : angles)
      for (double z : {0.40, 0.52, 0.65}) {
        const Eigen::Vector3d X(roll, pitch, z);
        Eigen::Vector3d L, Lr;
        Eigen::Matrix3d dL, dLr;
        plant.muscle_geometry(X, L, dL);
        reference(X, Lr, dLr);
        for (int i = 0; i < 3; ++i) {
          ASSERT_TRUE(same_bits(L[i], Lr[i])) << roll << " " << pitch << " " << z;
          for (int j = 0; j < 3; ++j) ASSERT_TRUE(same_bits(dL(i, j), dLr(i, j))) << roll << " " << pitch << " " << z << " " << i << j;
        }
        ++n;
      }
  EXPECT_GT(n, 100000);
}

TEST(MusclePlatform, EnergyConservedWithoutDampingAndDissipatedWithIt) {
  auto run = [](bool damped) {
    MusclePlatformConfig c;
    if (!damped) {
      c.muscle_damping = 0;
      c.cylinder_friction = 0;
      c.cylinder_viscous = 0;
      c.rotational_damping = 0;
    }
    MusclePlatformPlant plant("m", c, 0.001);
    auto& x = plant.mutable_state();
    x.head<3>() << 0.03, -0.02, 0.52;
    x.segment<3>(3) << 0.1, 0.05, 0.02;
    x.segment<4>(6) << 1e5, 1e5, 1e5, 2.9e5;  // taut muscles, cylinder near balance
    plant.set_commands(x.segment<4>(6));      // pressures constant
    const double e0 = plant.total_energy();
    double drift = 0, prev = e0;
    bool monotone = true;
    for (int k = 0; k < 1000; ++k) {
      plant.advance(0.001);
      const double e = plant.total_energy();
      drift = std::max(drift, std::abs(e - e0));
      monotone = monotone && e <= prev + 1e-9;
      prev = e;
    }
    return std::make_pair(drift, monotone ? e0 - prev : -1.0);
  };
  EXPECT_LT(run(false).first, 1e-6);
  const auto d = run(true);
  EXPECT_GT(d.second, 1e-4);  // dissipated, and never created
}

TEST(MusclePlatform, PressuresFollowCommandsFirstOrderAndPlateRises) {
  auto m = build("emulator.muscle_platform", {{"drive", "pressure"}});
  ASSERT_TRUE(m);
  auto* plant = dynamic_cast<MusclePlatformPlant*>(m.get());
  plant->set_commands(Eigen::Vector4d(1e5, 1e5, 1e5, 3.5e5));
  for (int k = 0; k < 50; ++k) plant->advance(0.001);  // one muscle time constant, at the base period
  EXPECT_NEAR(plant->state()[6], 1e5 * (1 - std::exp(-1.0)), 50.0);
  for (int k = 0; k < 3000; ++k) plant->advance(0.001);
  EXPECT_GT(plant->state()[2], 0.45);  // lifted off the lower stop to an equilibrium
  EXPECT_LT(plant->state()[2], 0.65);
  EXPECT_NEAR(plant->state()[0], 0.0, 1e-9);  // symmetric commands: level
}

TEST(MusclePlatform, MuscleVolumeIsTheBraidGeometryAndItsRateTheDerivative) {
  const MuscleModel m;
  // At the rest length the braid is the cylinder of diameter 2 r0: V0 = pi r0^2 L0.
  EXPECT_NEAR(m.volume(m.length0), std::numbers::pi * m.r0 * m.r0 * m.length0, 1e-12);
  // Contracting, the muscle swells first (the volume peaks where lambda^2 cos^2 alpha0 = 1/3,
  // beyond the 25 % the DMSP-40 allows) and dV/dL is the volume's derivative.
  for (double L : {0.45, 0.5, 0.55, 0.6}) {
    const double h = 1e-6;
    EXPECT_NEAR(m.volume_rate(L), (m.volume(L + h) - m.volume(L - h)) / (2 * h), 1e-8) << L;
    EXPECT_LT(m.volume_rate(L), 0.0) << L;  // shorter is larger in this range
  }
  EXPECT_GT(m.volume(0.45), m.volume(0.6));
}

TEST(MusclePlatform, ValveDriveFillsAndVentsTheMusclesThroughTheirValves) {
  MusclePlatformConfig c;
  c.valve_drive = true;
  MusclePlatformPlant plant("m", c, 0.001);
  // Muscles: valve fully open to supply (10 V), cylinder at 3.5 bar; the muscles fill towards
  // the supply and contract; then venting (0 V) empties them. A DMSP-40 of 0.6 m swells to about
  // 1.6 l at 22 % contraction (the braid geometry), so an MPYE-1/8 takes seconds for it.
  plant.set_commands(Eigen::Vector4d(10.0, 10.0, 10.0, 3.5e5));
  double T_max = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(plant.advance(0.001));
    T_max = std::max(T_max, plant.state()[10]);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(plant.state()[6 + i], 0.99 * c.supply_gauge) << i;
    EXPECT_LE(plant.state()[6 + i], c.supply_gauge + 1.0) << i;
  }
  EXPECT_GT(T_max, c.temperature + 5.0);  // filling heats the gas (energy chambers)
  EXPECT_NEAR(plant.state()[0], 0.0, 1e-9);  // symmetric: level
  plant.set_commands(Eigen::Vector4d(0.0, 0.0, 0.0, 3.5e5));
  for (int k = 0; k < 8000; ++k) ASSERT_TRUE(plant.advance(0.001));
  for (int i = 0; i < 3; ++i) EXPECT_LT(plant.state()[6 + i], 0.1e5) << i;
  // A centred valve (5 V) holds a muscle's gas.
  plant.set_commands(Eigen::Vector4d(10.0, 10.0, 10.0, 3.5e5));
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(plant.advance(0.001));
  plant.set_commands(Eigen::Vector4d(5.0, 5.0, 5.0, 3.5e5));
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(plant.advance(0.001));
  const double held = plant.state()[6];
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(plant.advance(0.001));
  EXPECT_NEAR(plant.state()[6], held, 0.05 * held);
}

TEST(MusclePlatform, BraidFrictionMakesTheForceDependOnTheDirection) {
  // The plate driven down and up at the same pose and pressures: with hysteresis the muscles
  // pull harder while they lengthen than while they shorten, so the height rate differs.
  auto rate_at = [](double h, double vz) {
    MusclePlatformConfig c;
    c.hysteresis = h;
    c.muscle_damping = 0.0;
    MusclePlatformPlant plant("m", c, 0.001);
    auto& x = plant.mutable_state();
    x.head<3>() = Eigen::Vector3d(0.0, 0.0, 0.55);
    x[5] = vz;
    x.segment<4>(6) = Eigen::Vector4d(2e5, 2e5, 2e5, 3e5);
    plant.set_commands(Eigen::Vector4d(2e5, 2e5, 2e5, 3e5));
    const double z0 = x[5];
    plant.advance(1e-4);
    return (plant.state()[5] - z0) / 1e-4;  // vertical acceleration
  };
  // Rising plate: muscles lengthen, braid friction adds to their pull (more downward force).
  const double up0 = rate_at(0.0, 0.05), up = rate_at(0.1, 0.05), down0 = rate_at(0.0, -0.05), down = rate_at(0.1, -0.05);
  EXPECT_LT(up, up0 - 1.0);
  EXPECT_GT(down, down0 + 1.0);
}

// ROS2's W is made of the velocities' damping D = -dQ/dV and the generalized mass: against central
// differences of the derivative's accelerations, M dV'/dV = -D, at states inside and outside the
// braid friction's 1 mm/s band, on pressure lags and on valves. The pitch is 0 so that the
// Coriolis terms, which D leaves out, have no velocity derivative there.
TEST(MusclePlatform, Ros2DampingIsTheAccelerationsVelocityJacobian) {
  for (const bool valves : {false, true}) {
    for (const double v : {2e-4, 3e-3}) {
      MusclePlatformConfig c;
      c.valve_drive = valves;
      c.hysteresis = 0.05;
      MusclePlatformPlant plant("m", c, 0.001);
      if (valves) {
        plant.set_commands(Eigen::Vector4d(6.0, 4.0, 5.5, 3e5));
        ASSERT_TRUE(plant.advance(0.001));  // ports of a substep
      }
      MusclePlatformPlant::State x = plant.state();
      x.head<3>() = Eigen::Vector3d(0.05, 0.0, 0.52);
      x.segment<3>(3) = Eigen::Vector3d(v, -0.5 * v, 0.3 * v);
      x.segment<4>(6) = Eigen::Vector4d(3e5, 2.5e5, 3.5e5, 3e5);
      MusclePlatformPlant::Damping d;
      plant.rate_at(x, &d);
      for (int j = 0; j < 3; ++j) {
        const double step = 1e-8;
        MusclePlatformPlant::State xp = x, xm = x;
        xp[3 + j] += step;
        xm[3 + j] -= step;
        const Eigen::Vector3d fd = (plant.rate_at(xp).segment<3>(3) - plant.rate_at(xm).segment<3>(3)) / (2.0 * step);
        for (int i = 0; i < 3; ++i) {
          const double expected = -d.mass[i] * fd[i];
          EXPECT_NEAR(d.D(i, j), expected, 1e-5 * d.D.cwiseAbs().maxCoeff() + 1e-6)
              << "valves " << valves << " v " << v << " row " << i << " col " << j;
        }
      }
      EXPECT_GT(d.D.maxCoeff(), 0.0);
      EXPECT_LT((d.D - d.D.transpose()).cwiseAbs().maxCoeff(), 1e-9 * d.D.cwiseAbs().maxCoeff());  // symmetric
    }
  }
}

// Where RK4 at 0.2 ms sits on its stability bound (a muscle held in the braid friction's band),
// ROS2 at the module's default step holds the plate: started in the band with the pressures at
// equilibrium, its rates stay at the size of the band, as they do with RK4 at 5 us.
TEST(MusclePlatform, Ros2HoldsTheStiffBraidFrictionWhereRk4AtTheSameCostDoesNot) {
  auto run = [](MusclePlatformConfig::Integrator scheme, int substeps) {
    MusclePlatformConfig c;
    c.hysteresis = 0.1;
    c.integrator = scheme;
    c.substeps = substeps;
    MusclePlatformPlant plant("m", c, 0.001);
    auto& x = plant.mutable_state();
    x.head<3>() = Eigen::Vector3d(0.0, 0.0, 0.5);
    x.segment<4>(6) = Eigen::Vector4d(3e5, 3e5, 3e5, 3.2e5);
    plant.set_commands(x.segment<4>(6));
    double vmax = 0.0;
    for (int k = 0; k < 2000; ++k) {
      EXPECT_TRUE(plant.advance(0.001));
      if (k >= 1000) vmax = std::max(vmax, plant.state().segment<3>(3).cwiseAbs().maxCoeff());
    }
    return vmax;
  };
  using I = MusclePlatformConfig::Integrator;
  const double ref = run(I::Rk4, 200), ros2 = run(I::Ros2, MusclePlatformConfig::kRos2Substeps), rk4 = run(I::Rk4, 2);
  std::cout << "largest rate over the second second: RK4 at 200 substeps " << ref << ", ROS2 at "
            << MusclePlatformConfig::kRos2Substeps << " " << ros2 << ", RK4 at 2 " << rk4 << "\n";
  // Measured: 1.35 mm/s for both; RK4 at 2 substeps (8 derivatives a period, ROS2's 6) 0.11 m/s.
  EXPECT_NEAR(ros2, ref, 0.1 * ref + 1e-6);
  EXPECT_GT(rk4, 10.0 * ref);
}
