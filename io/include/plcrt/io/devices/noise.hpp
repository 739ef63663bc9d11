#pragma once
// Seeded, deterministic noise for the sensor models: SplitMix64 (Steele, Lea, Flood 2014) for the
// bits and Box-Muller for normal deviates, written out (not <random>'s distributions) because
// their output is implementation-defined and would differ between standard libraries; the state
// is two words, so reset() restores it exactly.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace plcrt::dev {

class Noise {
 public:
  explicit Noise(std::uint64_t seed = 1) : seed_(seed), s_(seed) {}
  void reset() { s_ = seed_; }
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in (0, 1).
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  // Standard normal (one Box-Muller draw per call; the second deviate is discarded so the state
  // stays one counter).
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t seed_;
  std::uint64_t s_;
};

}  // namespace plcrt::dev
