#pragma once
// Reference trajectories with position, velocity and acceleration in closed form (seed 000 §5,
// seed 003 §5). Everything is a pure function of time; evaluation never allocates.
#include <array>
#include <cstdint>
#include <vector>

namespace plcrt::math {

// Fifth-order rest-to-rest profile on [0, T] (seed 000 §5 "fifth-order path"): the unique quintic
// with s(0) = 0, s(T) = 1 and zero velocity and acceleration at both ends,
//   s = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / T,
// clamped to 0 before and 1 after. ds and dds are the time derivatives [1/s], [1/s^2].
void quintic_profile(double t, double T, double& s, double& ds, double& dds);

struct Pva3 {
  std::array<double, 3> p{}, v{}, a{};
};

// Point to point along a straight line with the quintic profile: start for t < t0, end for
// t > t0 + T.
void quintic_segment(const std::array<double, 3>& from, const std::array<double, 3>& to, double t0, double T, double t,
                     Pva3& out);

enum class EdgeProfile { Quintic, Linear };

// The five-pointed star loop of seed 000 eq (35): from the first vertex P1, five edges of length S
// with the increments
//   1: (-S sin72, S sin18)  2: (S sin36, -S sin54)  3: (0, S)  4: (-S sin36, -S sin54)  5: (S sin72, S sin18)
// (degrees), which sum to zero, so edge 5 ends at P1. With S = 19 cm and P1 = (10, 0, -60) cm the
// vertices are the paper's P1..P5 to the 1 mm it prints. Each edge takes edge_time (2 s in the
// paper); an optional approach (the paper's 3 s fifth-order path from the zero position) comes first.
struct StarLoop {
  std::array<double, 3> first_vertex{0.10, 0.0, -0.60};
  double edge = 0.19;       // S [m]
  double edge_time = 2.0;   // [s]
  double start_time = 0.0;  // [s]
  int loops = 1;
  EdgeProfile profile = EdgeProfile::Quintic;
  bool approach = false;
  std::array<double, 3> home{};
  double approach_time = 3.0;  // [s]

  std::array<std::array<double, 3>, 5> vertices() const;
  double duration() const;  // approach + loops * 5 edges
  void eval(double t, Pva3& out) const;
};

// The helix of seed 000 eq (36): x = cx + gamma sin(theta), y = cy + gamma cos(theta), z rising
// linearly with theta from z_start to z_end while theta runs over [0, theta_end]. Eq (36) advances
// theta by dtheta per control step; the time per step is not given in the paper, so it is a
// parameter (step_time), and theta(t) = (dtheta / step_time) (t - t_start). The paper's numbers
// (theta in [0, 10 pi], dtheta = pi/300, z from -65 cm to -60 cm) are inconsistent with its
// dz = 1/50 mm per step (3000 steps x 1/50 mm = 6 cm, not 5 cm); z is therefore interpolated so
// that it ends at z_end exactly (dz = 5 cm / 3000 = 1/60 mm per step), and the pitch is
// (z_end - z_start) / (theta_end / 2 pi) per turn (1 cm).
struct Helix {
  double cx = 0.0, cy = 0.0;  // [m]
  double radius = 0.10;       // gamma [m]
  double theta_end = 31.415926535897932385;  // 10 pi [rad]
  double dtheta = 0.010471975511965977;      // pi / 300 [rad per step]
  double step_time = 0.01;                   // [s per step] (assumption, see above)
  double z_start = -0.65, z_end = -0.60;     // [m]
  double start_time = 0.0;                   // [s]
  bool approach = false;
  std::array<double, 3> home{};
  double approach_time = 3.0;  // [s]
  double ramp_time = 0.0;      // [s] smooth start/stop of theta' (0: the velocity steps of eq 36)

  double omega() const { return dtheta / step_time; }
  double duration() const;  // approach + theta_end / omega + ramp_time
  void eval(double t, Pva3& out) const;
};

// y = offset + amplitude sin(2 pi f t + phase), per element.
void sine_eval(double amplitude, double frequency_hz, double phase, double offset, double t, double& p, double& v,
               double& a);

// Pseudo-random multi-sine (seed 003 §5: "several sinusoidal signals in various periods"):
//   y_j(t) = offset_j + sum_i A_i sin(2 pi f_i t + phi_ij),
// with the phases phi_ij uniform on [0, 2 pi) from a SplitMix64 generator seeded with `seed`
// (reproducible on every platform: no std:: distribution, whose output is library-defined).
class MultiSine {
 public:
  MultiSine() = default;
  MultiSine(std::vector<double> amplitudes, std::vector<double> frequencies_hz, std::vector<double> offsets,
            int width, std::uint64_t seed);
  int width() const { return width_; }
  double phase(int channel, int component) const {
    return phases_[static_cast<std::size_t>(channel) * amps_.size() + static_cast<std::size_t>(component)];
  }
  void eval(int channel, double t, double& p, double& v, double& a) const;

 private:
  std::vector<double> amps_, freqs_, offsets_, phases_;
  int width_ = 1;
};

// SplitMix64 (Steele, Lea, Flood 2014), the seeding generator of xoshiro; one step.
std::uint64_t splitmix64(std::uint64_t& state);

}  // namespace plcrt::math
