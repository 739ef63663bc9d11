// Trajectories (see trajectory.hpp for the sources and the choices made).
#include "plcrt/blocks/math/trajectory.hpp"

#include <cmath>
#include <numbers>

namespace plcrt::math {
namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }

void line(const std::array<double, 3>& from, const std::array<double, 3>& to, double s, double ds, double dds,
          Pva3& out) {
  for (std::size_t i = 0; i < 3; ++i) {
    const double d = to[i] - from[i];
    out.p[i] = from[i] + d * s;
    out.v[i] = d * ds;
    out.a[i] = d * dds;
  }
}

void hold(const std::array<double, 3>& at, Pva3& out) {
  out.p = at;
  out.v = {0, 0, 0};
  out.a = {0, 0, 0};
}

}  // namespace

void quintic_profile(double t, double T, double& s, double& ds, double& dds) {
  if (t <= 0) {
    s = ds = dds = 0;
    return;
  }
  if (t >= T) {
    s = 1;
    ds = dds = 0;
    return;
  }
  const double tau = t / T, t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10 - 15 * tau + 6 * t2);
  ds = 30 * t2 * (1 - 2 * tau + t2) / T;
  dds = 60 * tau * (1 - 3 * tau + 2 * t2) / (T * T);
}

void quintic_segment(const std::array<double, 3>& from, const std::array<double, 3>& to, double t0, double T, double t,
                     Pva3& out) {
  double s, ds, dds;
  quintic_profile(t - t0, T, s, ds, dds);
  line(from, to, s, ds, dds, out);
}

std::array<std::array<double, 3>, 5> StarLoop::vertices() const {
  // Seed 000 eq (35), increments of edges 1..4 (edge 5 returns to P1).
  const double S = edge;
  const double dx[4] = {-S * std::sin(deg(72)), S * std::sin(deg(36)), 0.0, -S * std::sin(deg(36))};
  const double dy[4] = {S * std::sin(deg(18)), -S * std::sin(deg(54)), S, -S * std::sin(deg(54))};
  std::array<std::array<double, 3>, 5> v{};
  v[0] = first_vertex;
  for (std::size_t i = 1; i < 5; ++i) v[i] = {v[i - 1][0] + dx[i - 1], v[i - 1][1] + dy[i - 1], first_vertex[2]};
  return v;
}

double StarLoop::duration() const { return (approach ? approach_time : 0.0) + loops * 5 * edge_time; }

void StarLoop::eval(double t, Pva3& out) const {
  const auto v = vertices();
  double tau = t - start_time;
  if (approach) {
    if (tau < approach_time) {
      quintic_segment(home, v[0], 0.0, approach_time, tau, out);
      return;
    }
    tau -= approach_time;
  }
  if (tau <= 0) {
    hold(v[0], out);
    return;
  }
  const double loop_time = 5 * edge_time;
  if (tau >= loops * loop_time) {
    hold(v[0], out);
    return;
  }
  const double in_loop = std::fmod(tau, loop_time);
  auto e = static_cast<std::size_t>(in_loop / edge_time);
  if (e > 4) e = 4;
  const double te = in_loop - static_cast<double>(e) * edge_time;
  double s, ds, dds;
  if (profile == EdgeProfile::Quintic) {
    quintic_profile(te, edge_time, s, ds, dds);
  } else {
    s = te / edge_time;
    ds = 1.0 / edge_time;
    dds = 0.0;
  }
  line(v[e], v[(e + 1) % 5], s, ds, dds, out);
}

double Helix::duration() const { return (approach ? approach_time : 0.0) + theta_end / omega() + ramp_time; }

void Helix::eval(double t, Pva3& out) const {
  const std::array<double, 3> first{cx, cy + radius, z_start};  // theta = 0 in eq (36)
  double tau = t - start_time;
  if (approach) {
    if (tau < approach_time) {
      quintic_segment(home, first, 0.0, approach_time, tau, out);
      return;
    }
    tau -= approach_time;
  }
  const double w = omega();
  double th = w * tau, dth = w, ddth = 0.0;
  if (ramp_time > 0) {
    // Speed profile w f(t): f rises from 0 to 1 over ramp_time by the smoothstep 3u^2 - 2u^3,
    // stays 1, and falls back symmetrically, so theta' and theta'' are continuous (no velocity
    // step at either end) and theta_end is reached ramp_time later than with the plain rule.
    // theta = w * integral of f: R (u^3 - u^4/2) on the ramps, R/2 + (tau - R) between.
    const double R = ramp_time, T = theta_end / w + R;
    if (tau <= 0) {
      th = dth = 0;
    } else if (tau >= T) {
      th = theta_end;
      dth = 0;
    } else if (tau < R) {
      const double u = tau / R;
      th = w * R * (u * u * u - 0.5 * u * u * u * u);
      dth = w * (3 * u * u - 2 * u * u * u);
      ddth = w * (6 * u - 6 * u * u) / R;
    } else if (tau > T - R) {
      const double u = (T - tau) / R;
      th = theta_end - w * R * (u * u * u - 0.5 * u * u * u * u);
      dth = w * (3 * u * u - 2 * u * u * u);
      ddth = -w * (6 * u - 6 * u * u) / R;
    } else {
      th = w * (0.5 * R + (tau - R));
    }
  } else if (tau <= 0) {
    th = 0;
    dth = 0;
  } else if (th >= theta_end) {
    th = theta_end;
    dth = 0;
  }
  const double s = std::sin(th), c = std::cos(th);
  const double dz = (z_end - z_start) / theta_end;  // per radian
  out.p = {cx + radius * s, cy + radius * c, z_start + dz * th};
  out.v = {radius * c * dth, -radius * s * dth, dz * dth};
  out.a = {-radius * s * dth * dth + radius * c * ddth, -radius * c * dth * dth - radius * s * ddth, dz * ddth};
}

void sine_eval(double amplitude, double frequency_hz, double phase, double offset, double t, double& p, double& v,
               double& a) {
  const double w = 2 * kPi * frequency_hz;
  const double arg = w * t + phase;
  const double s = std::sin(arg), c = std::cos(arg);
  p = offset + amplitude * s;
  v = amplitude * w * c;
  a = -amplitude * w * w * s;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

MultiSine::MultiSine(std::vector<double> amplitudes, std::vector<double> frequencies_hz, std::vector<double> offsets,
                     int width, std::uint64_t seed)
    : amps_(std::move(amplitudes)), freqs_(std::move(frequencies_hz)), offsets_(std::move(offsets)), width_(width) {
  std::uint64_t st = seed;
  phases_.resize(static_cast<std::size_t>(width_) * amps_.size());
  for (auto& ph : phases_) {
    // 53 random bits -> [0, 1) -> [0, 2 pi).
    const double u = static_cast<double>(splitmix64(st) >> 11) * 0x1.0p-53;
    ph = 2 * kPi * u;
  }
}

void MultiSine::eval(int channel, double t, double& p, double& v, double& a) const {
  const auto ch = static_cast<std::size_t>(channel);
  p = offsets_.empty() ? 0.0 : offsets_[offsets_.size() == 1 ? 0 : ch];
  v = a = 0;
  for (std::size_t i = 0; i < amps_.size(); ++i) {
    double pi, vi, ai;
    sine_eval(amps_[i], freqs_[i], phases_[ch * amps_.size() + i], 0.0, t, pi, vi, ai);
    p += pi;
    v += vi;
    a += ai;
  }
}

}  // namespace plcrt::math
