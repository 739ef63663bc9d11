#pragma once
// Small helpers shared by the plant emulators (off the scan path unless noted).
#include "plcrt/io/plants/pneumatic_axis.hpp"

namespace plcrt::plants {

// Pressure [Pa abs] at which a chamber fed from ps and vented to pa through the MPYE's two
// centre leak paths (equal conductances) is in equilibrium: the initial chamber state of a valve
// held at 5 V. Bisection on the monotone net flow (constructor only).
inline double centre_equilibrium_pressure(const MpyeValve& v, double ps, double pa, double T) {
  if (!(v.leak_fraction > 0.0)) return 0.5 * (ps + pa);  // no leak: any pressure holds; take mid
  const auto paths = v.paths(5.0);
  double lo = pa, hi = ps;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double m = chamber_net_flow(paths.supply_a, paths.a_exhaust, v.b, ps, pa, mid, T);
    if (m > 0.0) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace plcrt::plants

#include <string>
#include <vector>

#include "plcrt/runtime/param.hpp"

namespace plcrt::plants {

// Parameters every valve-driven plant shares (supply, valve, exponents, substeps, seed), and
// their reading into the config structs. Registration time only.
// `scheme` names the plant's integration method in the parameter's description.
std::vector<ParamSpec> pneumatic_params(const char* substeps_default = "10", const char* scheme = "RK4");
void append_params(std::vector<ParamSpec>& to, const char* substeps_default = "10", const char* scheme = "RK4");
phys::Polytropic polytropic_from(const std::string& name);
void read_pneumatic_params(const ParamSet& p, double& supply_abs, MpyeValve& valve, phys::Polytropic& poly,
                           int& substeps, unsigned long long& seed);

}  // namespace plcrt::plants
