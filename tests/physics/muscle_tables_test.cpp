// The tables of the platform's flow-inverting pressure controller (diagrams/seeds/tables/,
// written by tools/gen_muscle_tables.py in Python) against the C++ models the emulator runs:
// the MPYE's inverted flow map through dev::valve_ports and the ISO 6358 flow, and the braid
// volume against its closed form and its derivative by finite differences. An independent
// implementation of the same datasheet model on each side: a table that drifted from the device
// model (a changed overlap, a leak, a units slip) fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/io/devices/valve_ports.hpp"
#include "plcrt/io/physics/pneumatics.hpp"
#include "plcrt/io/plants/muscle_platform.hpp"

using namespace plcrt;

namespace {

std::vector<double> read_list(const Node& n) {
  std::vector<double> v;
  for (const auto& it : n.items()) {
    double x = 0;
    EXPECT_TRUE(it.as_double(x));
    v.push_back(x);
  }
  return v;
}

Node read(const std::string& name) {
  Node n;
  Diagnostics d;
  EXPECT_TRUE(read_yaml_file(std::string(PLCRT_SOURCE_DIR) + "/diagrams/seeds/tables/" + name, n, d)) << d.str();
  return n;
}

// Net mass flow into a muscle at gauge pressure pg through port A of an MPYE-5-1/8-HF
// (C = 2.75e-8 m^3/(s Pa)) at spool s, 6 bar gauge supply, gas and supply at 20 degC.
double net_flow(double s, double pg) {
  dev::ValveFlow f;
  f.C_max = 2.75e-8;
  const phys::ValvePorts ports = dev::valve_ports(f, s);
  const double pa = phys::kAtmosphere, p = pg + pa, ps = 6e5 + pa, T = 293.15;
  return phys::iso6358_mass_flow(ports.pa, ps, p, T) - phys::iso6358_mass_flow(ports.ar, p, pa, T);
}

}  // namespace

TEST(MuscleTables, TheInverseValveMapPassesTheFlowItIsAskedFor) {
  const std::vector<double> rows = read_list(read("mpye_inverse_p.yaml"));
  const std::vector<double> cols = read_list(read("mpye_inverse_mdot.yaml"));
  const Node table = read("mpye_inverse.yaml");
  ASSERT_EQ(table.items().size(), rows.size());
  int checked = 0;
  double worst = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::vector<double> u = read_list(table.items()[r]);
    ASSERT_EQ(u.size(), cols.size());
    for (std::size_t c = 0; c < cols.size(); ++c) {
      // A command at a limit is "as far as it goes": the flow asked for is out of reach there.
      if (u[c] <= 0.0 || u[c] >= 10.0) continue;
      const double s = (u[c] - 5.0) / 5.0;
      const double got = net_flow(s, rows[r]);
      // The table has 4 decimals of a volt (2e-5 of the travel); where the flow is steep in the
      // spool (fully open, 1.5e-2 kg/s over the travel) that is 1e-6 kg/s, plus 1 % of the flow.
      const double tol = 1e-6 + 0.01 * std::abs(cols[c]) + std::abs(net_flow(s + 2e-5, rows[r]) - got);
      EXPECT_NEAR(got, cols[c], tol) << "p = " << rows[r] << " Pa(g), mdot = " << cols[c] << " kg/s, u = " << u[c] << " V";
      worst = std::max(worst, std::abs(got - cols[c]));
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);  // most of the 25 x 37 grid is within the valve's reach
  // Each row is monotonic in the flow asked for (the inverse of a map taken on its running maximum).
  for (const auto& row : table.items()) {
    const std::vector<double> u = read_list(row);
    for (std::size_t c = 1; c < u.size(); ++c) ASSERT_GE(u[c], u[c - 1]);
  }
  std::cout << "inverse valve map: " << checked << " points, worst flow error " << worst << " kg/s\n";
}

TEST(MuscleTables, TheBraidVolumeIsTheMcKibbenGeometryAndItsSlope) {
  const std::vector<double> L = read_list(read("muscle_length.yaml"));
  const std::vector<double> V = read_list(read("muscle_volume.yaml"));
  const std::vector<double> dV = read_list(read("muscle_dvdl.yaml"));
  ASSERT_EQ(L.size(), V.size());
  ASSERT_EQ(L.size(), dV.size());
  // V(L) = pi D0^2 L0 / (4 sin^2 a0) (L/L0) (1 - (L/L0)^2 cos^2 a0) + 20 cm^3 (the braid of a
  // DMSP-40: D0 = 40 mm, L0 = 0.6 m, a0 = 0.4416 rad): the cylinder of the braid's diameter at
  // its length, D = D0 sin(a)/sin(a0) with cos(a) = (L/L0) cos(a0).
  const double D0 = 0.04, L0 = 0.6, a0 = 0.4416, c = std::cos(a0), s = std::sin(a0);
  for (std::size_t i = 0; i < L.size(); ++i) {
    const double l = L[i] / L0;
    const double cos_a = l * c, D = D0 * std::sqrt(1.0 - cos_a * cos_a) / s;
    const double v = M_PI * D * D / 4.0 * L[i] + 2e-5;
    EXPECT_NEAR(V[i], v, 5e-6 * v) << "L = " << L[i];
    // The emulator's own braid (plants::MuscleModel, the DMSP-40 it simulates) plus the fitting.
    const plants::MuscleModel m;
    EXPECT_NEAR(V[i], m.volume(L[i]) + plants::MusclePlatformConfig{}.muscle_dead_volume, 5e-6 * v) << "L = " << L[i];
    EXPECT_NEAR(dV[i], m.volume_rate(L[i]), 5e-6 * std::abs(m.volume_rate(L[i])) + 1e-9) << "L = " << L[i];
    // The slope against the volume's own central difference (the table's 6 digits).
    const double h = 1e-5;
    auto vol = [&](double x) {
      const double cx = x / L0 * c, Dx = D0 * std::sqrt(1.0 - cx * cx) / s;
      return M_PI * Dx * Dx / 4.0 * x;
    };
    const double fd = (vol(L[i] + h) - vol(L[i] - h)) / (2 * h);
    EXPECT_NEAR(dV[i], fd, 5e-6 * std::abs(fd) + 1e-9) << "L = " << L[i];
  }
}
