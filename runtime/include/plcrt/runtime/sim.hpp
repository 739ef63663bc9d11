#pragma once
// Running a diagram on the virtual clock: as fast as the CPU allows, bit-identical on every
// rerun. Stimuli force signals between scans (piecewise constant or linear in time); observers
// see the arena after every scan. Used by `plcrt sim` and `plcrt test`.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "plcrt/runtime/executor.hpp"

namespace plcrt {

struct Stimulus {
  int signal = -1;
  int element = -1;  // -1 = every element
  bool linear = false;
  std::vector<std::pair<double, double>> points;  // (t [s], value), t increasing
  double value_at(double t) const;
};

struct SimResult {
  std::int64_t scans = 0;
  double t_end = 0;       // time of the last scan [s]
  bool faulted = false;
  std::string fault;      // the executor's fault message
};

// Number of base scans in `duration` (rounded to the nearest scan, at least 1).
std::int64_t scans_for(double duration, double period);

// Runs `scans` scans from the executor's current state. `observe(t)` is called after each scan
// with t = the scan's time (k * period). Stops at the first fault when stop_on_fault.
SimResult run_virtual(Executor& ex, std::int64_t scans, const std::vector<Stimulus>& stimuli,
                      const std::function<void(double)>& observe, bool stop_on_fault = true);

}  // namespace plcrt
